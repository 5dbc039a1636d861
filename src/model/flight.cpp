// Corner and leg geometry of the path as flown (model/flight.hpp). Lengths and the turn angle are
// horizontal, as the problem statement's turning angle: the arc of a fixed wing is flown in the
// horizontal plane, its altitude as the altitude rule says.
#include "uavplan/model/flight.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavplan {

const char* to_string(CornerRule rule) {
  switch (rule) {
    case CornerRule::turn_radius:
      return "turn_radius";
    case CornerRule::acceptance_radius:
      return "acceptance_radius";
  }
  return "?";
}

const char* to_string(FlightAltitude altitude) {
  switch (altitude) {
    case FlightAltitude::linear:
      return "linear";
    case FlightAltitude::early:
      return "early";
  }
  return "?";
}

double turn_angle_rad(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double ux = b.x - a.x, uy = b.y - a.y;
  const double vx = c.x - b.x, vy = c.y - b.y;
  return std::abs(std::atan2(ux * vy - uy * vx, ux * vx + uy * vy));
}

double corner_distance_km(const FlightModel& flight, double turn_rad) {
  if (flight.corner == CornerRule::acceptance_radius) return flight.radius_km;
  const double half = 0.5 * std::clamp(turn_rad, 0.0, M_PI);
  if (half >= 0.5 * M_PI - 1e-12) return std::numeric_limits<double>::infinity();
  return flight.radius_km * std::tan(half);
}

namespace {

// The point at horizontal distance d from `from` towards `to` on the segment (its altitude on
// the straight line), clamped to the segment.
Vec3 along(const Vec3& from, const Vec3& to, double d) {
  const double h = horizontal_distance(from, to);
  const double t = h > 0.0 ? std::min(1.0, d / h) : 0.0;
  return {from.x + (to.x - from.x) * t, from.y + (to.y - from.y) * t, from.z + (to.z - from.z) * t};
}

}  // namespace

FlownCorner flown_corner(const FlightModel& flight, const Vec3& prev, const Vec3& cur,
                         const Vec3& next) {
  FlownCorner c;
  c.turn_rad = turn_angle_rad(prev, cur, next);
  c.d_km = corner_distance_km(flight, c.turn_rad);
  c.in_km = horizontal_distance(prev, cur);
  c.out_km = horizontal_distance(cur, next);
  // Clamped to the legs: a corner whose d exceeds a leg is infeasible anyway (the evaluator says
  // so); the clamped points keep the figures finite.
  const double d = std::isfinite(c.d_km) ? c.d_km : std::max(c.in_km, c.out_km);
  c.p_in = along(cur, prev, d);
  c.p_out = along(cur, next, d);
  c.box = {std::min({c.p_in.x, cur.x, c.p_out.x}), std::max({c.p_in.x, cur.x, c.p_out.x}),
           std::min({c.p_in.y, cur.y, c.p_out.y}), std::max({c.p_in.y, cur.y, c.p_out.y})};
  if (flight.altitude == FlightAltitude::linear) {
    c.z_low_km = std::min(c.p_in.z, c.p_out.z);
    c.z_high_km = std::max(c.p_in.z, c.p_out.z);
  } else {
    c.z_low_km = std::min({prev.z, cur.z, next.z});
    c.z_high_km = std::max({prev.z, cur.z, next.z});
  }
  return c;
}

std::vector<FlownCorner> flown_corners(const FlightModel& flight, const Trajectory& nodes) {
  std::vector<FlownCorner> out(nodes.size());
  for (std::size_t i = 1; i + 1 < nodes.size(); ++i) {
    out[i] = flown_corner(flight, nodes[i - 1], nodes[i], nodes[i + 1]);
  }
  return out;
}

bool corner_fits(const std::vector<FlownCorner>& corners, std::size_t i, bool* incoming_short) {
  const FlownCorner& c = corners[i];
  const double before = i > 1 ? corners[i - 1].d_km : 0.0;
  const double after = i + 2 < corners.size() ? corners[i + 1].d_km : 0.0;
  const bool in_ok = c.d_km + before <= c.in_km, out_ok = c.d_km + after <= c.out_km;
  if (incoming_short != nullptr) *incoming_short = !in_ok;
  return in_ok && out_ok;
}

void corner_arc(const FlightModel& flight, const Vec3& prev, const Vec3& cur, const Vec3& next,
                const FlownCorner& c, int n, double* x_km, double* y_km) {
  const double in_x = cur.x - prev.x, in_y = cur.y - prev.y;
  const double out_x = next.x - cur.x, out_y = next.y - cur.y;
  const double len = std::hypot(in_x, in_y);
  // +1 for a left turn (counter-clockwise), -1 for a right turn.
  const double side = in_x * out_y - in_y * out_x >= 0.0 ? 1.0 : -1.0;
  const double r = flight.radius_km;
  // The centre lies R from p_in, square to the incoming leg, inside the turn.
  const double cx = c.p_in.x - side * r * in_y / len, cy = c.p_in.y + side * r * in_x / len;
  const double a0 = std::atan2(c.p_in.y - cy, c.p_in.x - cx);
  for (int k = 0; k <= n; ++k) {
    const double a = a0 + side * c.turn_rad * static_cast<double>(k) / n;
    x_km[k] = cx + r * std::cos(a);
    y_km[k] = cy + r * std::sin(a);
  }
}

void leg_band_near_end(const FlightModel& flight, const Vec3& a, const Vec3& b, double d_km,
                       double& z_low_km, double& z_high_km) {
  if (flight.altitude == FlightAltitude::early) {
    z_low_km = std::min(a.z, b.z);
    z_high_km = std::max(a.z, b.z);
    return;
  }
  const double z = along(b, a, d_km).z;
  z_low_km = std::min(b.z, z);
  z_high_km = std::max(b.z, z);
}

void leg_for_clearance(const FlightModel* flight, const Vec3& a, const Vec3& b, Vec3& lo_a,
                       Vec3& lo_b) {
  lo_a = a;
  lo_b = b;
  if (flight == nullptr || flight->altitude != FlightAltitude::early) return;
  lo_a.z = lo_b.z = std::min(a.z, b.z);
}

void leg_for_ceiling(const FlightModel* flight, const Vec3& a, const Vec3& b, Vec3& hi_a,
                     Vec3& hi_b) {
  hi_a = a;
  hi_b = b;
  if (flight == nullptr || flight->altitude != FlightAltitude::early) return;
  hi_a.z = hi_b.z = std::max(a.z, b.z);
}

Extent square_around(double x_km, double y_km, double d_km) {
  return {x_km - d_km, x_km + d_km, y_km - d_km, y_km + d_km};
}

}  // namespace uavplan
