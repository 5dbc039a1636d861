// The one place each per-segment quantity of docs/problem.md section 3 is computed. The evaluator
// and the lattice both call these, so a planner's edge test and the evaluator's re-check agree bit
// for bit.
#pragma once

#include <vector>

#include "uavplan/core/vec3.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/terrain/no_fly.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

// w1 * L^2 + w2 * (z_a + z_b) / 2 (paper eq. 4, one term).
double segment_cost(const Vec3& a, const Vec3& b, const CostWeights& w);

// atan(|dz| / horizontal length), radians.
double climb_angle_rad(const Vec3& a, const Vec3& b);

// The climb/dive rule climb_angle_rad(a, b) <= max, with max the climb limit for a segment that
// rises (or is level) and the dive limit for one that descends; equal limits are the paper's
// single theta_2. allows() decides without atan2 when |dz| is clearly on one side of
// tan(max) * horizontal length (relative margin 1e-9, far above atan2's error), so its verdict is
// always the angle comparison's. Evaluator and lattice both use it.
class ClimbLimit {
 public:
  explicit ClimbLimit(double max_climb_deg) : ClimbLimit(max_climb_deg, max_climb_deg) {}
  ClimbLimit(double max_climb_deg, double max_dive_deg);
  explicit ClimbLimit(const Constraints& c) : ClimbLimit(c.max_climb_deg, c.dive_deg()) {}
  bool allows(const Vec3& a, const Vec3& b) const;
  double max_rad() const { return max_rad_; }
  double max_dive_rad() const { return max_dive_rad_; }

 private:
  double max_rad_;
  double tan_max_;
  double max_dive_rad_;
  double tan_max_dive_;
};

// Horizontal parameter interval [t0, t1] of the segment a -> b (point a + (b - a) t) that lies
// inside the open disc of the cylinder, computed exactly from the segment-circle quadratic (not
// by sampling). False when the segment's horizontal projection does not enter the open disc.
bool cylinder_interval(const Vec3& a, const Vec3& b, const NoFlyCylinder& c, double& t0,
                       double& t1);
// True when the segment enters the cylinder: it crosses the open disc, and over that interval
// its (linear) altitude range overlaps the open band (floor, ceiling). Evaluator and lattice both
// use it, so a lattice edge and the evaluator agree about threats as about terrain.
bool segment_hits_cylinder(const Vec3& a, const Vec3& b, const NoFlyCylinder& c);
// Index of the first cylinder the segment enters, -1 when none.
int first_cylinder_hit(const Vec3& a, const Vec3& b, const std::vector<NoFlyCylinder>& cylinders);

// turn_angle_rad (the turning angle at b) is declared in model/flight.hpp, below this header.

// Most sampling intervals one segment may have: the sample buffers (m + 1 doubles per line)
// stay under 80 MB and every sample index is an int. Problem::build refuses a sampling step
// that would exceed it across the map's diagonal.
constexpr double kMaxSampleIntervals = 1e7;

// Number of sampling intervals m = ceil(horizontal length / step), at least 1. Throws
// InputError naming constraints.sampling_step_km when m would exceed kMaxSampleIntervals (or
// the length is not finite): a count that wrapped would leave one sample per segment and let a
// path through the terrain pass.
int sample_intervals(double horizontal_km, double step_km);

// The clearance samples s = first..last that the sampled rule checks on one segment of a
// trajectory, sampled with m intervals. The trajectory's own endpoints are placed clear by
// construction (docs/problem.md section 2) and governed by the endpoint rule, so S (sample 0 of the
// first segment, from_start) and T (sample m of the last, to_target) are not sampled (docs/model.md
// §3). The lattice's edges, the evaluator, the infeasibility diagnosis and the refinement's
// clearance points all take the range from here; the certified rule covers the whole closed
// segment instead.
struct SampleRange {
  int first;
  int last;
};
inline SampleRange clearance_samples(bool from_start, bool to_target, int m) {
  return {from_start ? 1 : 0, to_target ? m - 1 : m};
}

// Horizontal position of sample s of m on the line a -> b: a + (b - a) * s / m.
inline void sample_xy(double ax, double ay, double bx, double by, int s, int m, double& x,
                      double& y) {
  const double t = static_cast<double>(s) / m;
  x = ax + (bx - ax) * t;
  y = ay + (by - ay) * t;
}

// Terrain height at the m + 1 sample points of the horizontal line a->b (s = 0..m, point
// a + (b - a) * s / m). Written into out (resized).
void terrain_profile(const Terrain& terrain, double ax, double ay, double bx, double by, int m,
                     std::vector<double>& out);

// Altitude of the segment at sample s of m: za + (zb - za) * s / m.
inline double sample_altitude(double za, double zb, int s, int m) {
  return za + (zb - za) * (static_cast<double>(s) / m);
}

}  // namespace uavplan
