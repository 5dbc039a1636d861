// Certified clearance: the minimum of z(segment) - terrain - clearance over the whole continuous
// segment, not only at the problem statement's sample points. For a bilinear raster the terrain
// along a straight line is piecewise quadratic between cell-edge crossings, so the minimum is found
// exactly cell by cell; for the analytic terrain (eq. 1-3) a branch and bound subdivides the
// segment with a curvature bound and a Lipschitz bound (docs/refinement.md derives both) until
// every piece is proven above the best point found, within a tolerance. The sampled check stays
// the problem statement's rule (model/evaluator.hpp); this one says whether the dips between
// samples matter.
#pragma once

#include <limits>
#include <vector>

#include "uavplan/core/vec3.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

// Rounding allowance of the certified clearance rule (lattice edges, the evaluator) and of the
// source check, in km (1 micrometre): S and T are raised to a lattice level computed in floating
// point, which can land 1e-16 km under terrain + clearance when the two coincide.
constexpr double kClearanceRoundingKm = 1e-9;

enum class CertifiedVerdict {
  clear,     // proven: margin >= 0 everywhere on the segment(s)
  violated,  // a point with margin < 0 was found
  undecided  // neither within the evaluation budget (the minimum is within tolerance of 0)
};
const char* to_string(CertifiedVerdict verdict);

struct CertifyOptions {
  // The reported lower bound is within this of the true minimum (unless stopped by the budget or
  // by verdict_only).
  double tolerance_km = 1e-9;
  long max_evaluations = 200000;  // terrain evaluations per segment and branch
  bool verdict_only = false;      // stop as soon as the sign of the minimum is settled
  // Throws InputError naming the bad field.
  void validate() const;
};

struct SegmentCertificate {
  // Certified: z - terrain - clearance >= lower_km at every point of the segment.
  double lower_km = std::numeric_limits<double>::infinity();
  // Attained: the margin at parameter t_min (point a + (b - a) t_min); >= the true minimum.
  double upper_km = std::numeric_limits<double>::infinity();
  double t_min = 0.0;
  CertifiedVerdict verdict = CertifiedVerdict::clear;
  long evaluations = 0;  // terrain evaluations spent
};

// Certifies the closed segment a -> b (both ends included) against terrain + clearance.
SegmentCertificate certify_segment(const Terrain& terrain, const Vec3& a, const Vec3& b,
                                   double clearance_km, const CertifyOptions& options = {});

struct TrajectoryCertificate {
  double lower_km = std::numeric_limits<double>::infinity();  // min over segments
  double upper_km = std::numeric_limits<double>::infinity();
  int worst_segment = -1;  // segment holding upper_km
  double worst_t = 0.0;
  CertifiedVerdict verdict = CertifiedVerdict::clear;
  long evaluations = 0;
  std::vector<SegmentCertificate> segments;
};

// Every segment of the trajectory. The verdict is violated if any segment is, else undecided
// if any segment is, else clear.
// With a flight model whose altitude rule is early (model/flight.hpp), each segment is certified
// level at the lower of its end altitudes, as the aircraft may fly it.
TrajectoryCertificate certify_trajectory(const Terrain& terrain, const Trajectory& nodes,
                                         double clearance_km, const CertifyOptions& options = {},
                                         const FlightModel* flight = nullptr);

// The ceiling rule: z - floor <= max_agl_km (+ kClearanceRoundingKm) at every point of the
// segment, the floor given negated (a lower bound of the ground, GeoRaster::negated_floor). It
// is the clearance rule of the mirrored segment (-z) over the negated floor, so the same exact
// check decides it. With max_km, the certificate of the mirrored segment: -lower_km bounds
// z - floor - max_agl_km from above over the whole segment.
SegmentCertificate ceiling_certificate(const Terrain& negated_floor, const Vec3& a, const Vec3& b,
                                       double max_agl_km, bool verdict_only);
bool below_ceiling(const Terrain& negated_floor, const Vec3& a, const Vec3& b, double max_agl_km);

}  // namespace uavplan
