// The one rule for "on the boundary". A lattice coordinate i * h is computed in floating point,
// so a corridor half-width that is a multiple of h_y, or a z_max that is a multiple of h_z, can
// put the last row or level one ulp outside the band it was admitted to. Every place that admits
// a multiple of a step into a closed interval (lattice rows and levels, endpoint placement) and
// every place that checks a point against such an interval (the evaluator's altitude band and
// map extent) uses the functions below, so the lattice never produces a node the evaluator
// rejects, and a node the evaluator accepts within the tolerance is judged on the bound.
#pragma once

#include <algorithm>
#include <cmath>

namespace uavplan {

// 1e-9 km = 1 micrometre: far above the rounding of i * h (2e-12 km at 1e4 km), far below any
// distance that matters to an aircraft.
inline constexpr double kBoundaryToleranceKm = 1e-9;

// Smallest i with i * step >= lo_km, and largest i with i * step <= hi_km, each up to the
// tolerance (a multiple within it of the bound counts as on the bound).
// In double, so that a count can be checked against the int range before it is cast.
inline double first_multiple(double lo_km, double step_km) {
  return std::ceil((lo_km - kBoundaryToleranceKm) / step_km);
}
inline double last_multiple(double hi_km, double step_km) {
  return std::floor((hi_km + kBoundaryToleranceKm) / step_km);
}
// The same as ints; only for bounds whose counts Problem::build has checked.
inline int first_multiple_index(double lo_km, double step_km) {
  return static_cast<int>(first_multiple(lo_km, step_km));
}
inline int last_multiple_index(double hi_km, double step_km) {
  return static_cast<int>(last_multiple(hi_km, step_km));
}

// Whether v lies in [lo_km, hi_km] up to the tolerance.
inline bool within_bounds(double v, double lo_km, double hi_km) {
  return v >= lo_km - kBoundaryToleranceKm && v <= hi_km + kBoundaryToleranceKm;
}

// v moved onto [lo_km, hi_km] when the tolerance admitted it just outside (unchanged otherwise).
// Lattice nodes and placed endpoints are snapped, so they lie in the band exactly.
inline double snap_into(double v, double lo_km, double hi_km) {
  return within_bounds(v, lo_km, hi_km) ? std::clamp(v, lo_km, hi_km) : v;
}

}  // namespace uavplan
