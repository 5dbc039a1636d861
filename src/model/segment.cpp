// Per-segment quantities of spec section 3; see the header for why they live in one place.
#include <algorithm>
#include <cmath>

#include "uavplan/model/segment.hpp"

namespace uavplan {

double segment_cost(const Vec3& a, const Vec3& b, const CostWeights& w) {
  const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  const double length_sq = dx * dx + dy * dy + dz * dz;
  return w.w1 * length_sq + w.w2 * (0.5 * (a.z + b.z));
}

double climb_angle_rad(const Vec3& a, const Vec3& b) {
  return std::atan2(std::abs(b.z - a.z), horizontal_distance(a, b));
}

ClimbLimit::ClimbLimit(double max_climb_deg)
    : max_rad_(deg_to_rad(max_climb_deg)), tan_max_(std::tan(max_rad_)) {}

bool ClimbLimit::allows(const Vec3& a, const Vec3& b) const {
  if (max_rad_ < 0.5 * kPi) {
    const double dz = std::abs(b.z - a.z);
    const double limit = tan_max_ * horizontal_distance(a, b);
    if (dz < limit * (1.0 - 1e-9)) return true;
    if (dz > limit * (1.0 + 1e-9)) return false;
  }
  return climb_angle_rad(a, b) <= max_rad_;
}

double turn_angle_rad(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ux = b.x - a.x, uy = b.y - a.y;
  const double vx = c.x - b.x, vy = c.y - b.y;
  return std::abs(std::atan2(ux * vy - uy * vx, ux * vx + uy * vy));
}

int sample_intervals(double horizontal_km, double step_km) {
  return std::max(1, static_cast<int>(std::ceil(horizontal_km / step_km)));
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
