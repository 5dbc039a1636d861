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
