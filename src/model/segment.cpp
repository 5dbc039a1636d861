// Per-segment quantities of docs/problem.md section 3; see the header for why they live in one
// place.
#include "uavplan/model/segment.hpp"

#include <algorithm>
#include <cmath>

#include "uavplan/core/error.hpp"

namespace uavplan {

double segment_cost(const Vec3& a, const Vec3& b, const CostWeights& w) {
  const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  const double length_sq = dx * dx + dy * dy + dz * dz;
  return w.w1 * length_sq + w.w2 * (0.5 * (a.z + b.z));
}

double climb_angle_rad(const Vec3& a, const Vec3& b) {
  return std::atan2(std::abs(b.z - a.z), horizontal_distance(a, b));
}

ClimbLimit::ClimbLimit(double max_climb_deg, double max_dive_deg)
    : max_rad_(deg_to_rad(max_climb_deg)),
      tan_max_(std::tan(max_rad_)),
      max_dive_rad_(deg_to_rad(max_dive_deg)),
      tan_max_dive_(std::tan(max_dive_rad_)) {}

bool ClimbLimit::allows(const Vec3& a, const Vec3& b) const {
  // A level segment is a (zero) climb.
  const bool dive = b.z < a.z;
  const double max_rad = dive ? max_dive_rad_ : max_rad_;
  if (max_rad < 0.5 * kPi) {
    const double dz = std::abs(b.z - a.z);
    const double limit = (dive ? tan_max_dive_ : tan_max_) * horizontal_distance(a, b);
    if (dz < limit * (1.0 - 1e-9)) return true;
    if (dz > limit * (1.0 + 1e-9)) return false;
  }
  return climb_angle_rad(a, b) <= max_rad;
}

bool cylinder_interval(const Vec3& a, const Vec3& b, const NoFlyCylinder& c, double& t0,
                       double& t1) {
  // |f + t d|^2 < r^2 with f = a - centre, d = b - a (horizontal): A t^2 + 2 B t + C < 0.
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double fx = a.x - c.x_km, fy = a.y - c.y_km;
  const double A = dx * dx + dy * dy;
  const double B = fx * dx + fy * dy;
  const double C = fx * fx + fy * fy - c.radius_km * c.radius_km;
  if (A == 0.0) {  // vertical segment: inside or not, all along
    if (!(C < 0.0)) return false;
    t0 = 0.0;
    t1 = 1.0;
    return true;
  }
  const double disc = B * B - A * C;
  if (!(disc > 0.0)) return false;  // misses or only touches the circle
  const double root = std::sqrt(disc);
  // The numerically stable pair of roots (no cancellation between -B and root).
  const double q = B >= 0.0 ? -(B + root) : -(B - root);
  double r0 = q / A, r1 = q != 0.0 ? C / q : -r0;
  if (r0 > r1) std::swap(r0, r1);
  t0 = std::max(0.0, r0);
  t1 = std::min(1.0, r1);
  return t0 < t1;
}

bool segment_hits_cylinder(const Vec3& a, const Vec3& b, const NoFlyCylinder& c) {
  double t0, t1;
  if (!cylinder_interval(a, b, c, t0, t1)) return false;
  // The altitude is linear in t, so over [t0, t1] it spans the values at the two ends.
  const double z0 = a.z + (b.z - a.z) * t0, z1 = a.z + (b.z - a.z) * t1;
  return std::min(z0, z1) < c.ceiling_km && std::max(z0, z1) > c.floor_km;
}

int first_cylinder_hit(const Vec3& a, const Vec3& b, const std::vector<NoFlyCylinder>& cylinders) {
  for (std::size_t i = 0; i < cylinders.size(); ++i) {
    if (segment_hits_cylinder(a, b, cylinders[i])) return static_cast<int>(i);
  }
  return -1;
}

int sample_intervals(double horizontal_km, double step_km) {
  const double m = std::ceil(horizontal_km / step_km);
  if (!(m <= kMaxSampleIntervals)) {
    throw InputError("constraints.sampling_step_km", format_number(step_km),
                     "a segment of " + format_number(horizontal_km) + " km would need " +
                         format_number(m) + " sampling intervals; at most " +
                         std::to_string(static_cast<long>(kMaxSampleIntervals)) +
                         " per segment: use a larger step");
  }
  return std::max(1, static_cast<int>(m));
}

void terrain_profile(const Terrain& terrain, double ax, double ay, double bx, double by, int m,
                     std::vector<double>& out) {
  out.resize(static_cast<std::size_t>(m) + 1);
  double x, y;
  for (int s = 0; s <= m; ++s) {
    sample_xy(ax, ay, bx, by, s, m, x, y);
    out[s] = terrain.height_km(x, y);
  }
}

}  // namespace uavplan
