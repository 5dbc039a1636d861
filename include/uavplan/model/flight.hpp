// The path as flown (docs/real-terrain.md, "The path as flown"): an autopilot does not fly the
// polyline through its waypoints. At an interior waypoint it leaves the incoming leg a distance
// d before the corner and joins the outgoing leg d after it (a fixed wing on a tangent arc of its
// turn radius, d = R tan(phi / 2); a multirotor once inside its acceptance radius, d = radius),
// and between the two it stays within d of the corner. Its altitude along a leg either follows
// the straight line (linear) or may reach the next waypoint's altitude anywhere along the leg
// (early: any monotone profile between the two end altitudes). The corner and leg rules below are
// what the evaluator judges and what the lattice enforces (conservatively) on its edges and turns.
#pragma once

#include <vector>

#include "uavplan/core/vec3.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

enum class CornerRule { turn_radius, acceptance_radius };
enum class FlightAltitude { linear, early };

struct FlightModel {
  CornerRule corner = CornerRule::turn_radius;
  double radius_km = 0.0;  // the turn radius R, or the acceptance radius
  FlightAltitude altitude = FlightAltitude::linear;
};

const char* to_string(CornerRule rule);
const char* to_string(FlightAltitude altitude);

// Angle between the horizontal projections of a->b and b->c, radians in [0, pi]: the problem
// statement's turning angle at b, and the turn a corner as flown makes.
double turn_angle_rad(const Vec3& a, const Vec3& b, const Vec3& c);

// Horizontal distance d from the corner at which the flown path leaves the incoming leg and joins
// the outgoing one, for a horizontal turn angle turn_rad in [0, pi]: R tan(turn / 2) on a tangent
// arc (+inf for a reversal), the acceptance radius for a multirotor.
double corner_distance_km(const FlightModel& flight, double turn_rad);

// The corner at `cur` between legs prev -> cur and cur -> next, as flown.
struct FlownCorner {
  double turn_rad = 0.0;
  double d_km = 0.0;
  Vec3 p_in, p_out;  // where the path leaves leg prev -> cur and joins cur -> next
  // Bounding box of the triangle (p_in, cur, p_out), which holds the flown path between p_in
  // and p_out (a tangent arc, a straight cut).
  Extent box;
  // The lowest and highest altitude the aircraft may have between p_in and p_out: linear, the
  // altitudes of p_in and p_out on their legs; early, the three waypoints' altitudes.
  double z_low_km = 0.0, z_high_km = 0.0;
  // Horizontal lengths of the two legs.
  double in_km = 0.0, out_km = 0.0;
};

FlownCorner flown_corner(const FlightModel& flight, const Vec3& prev, const Vec3& cur,
                         const Vec3& next);

// The corner of every interior node of a trajectory (index = node; the two ends stay default).
std::vector<FlownCorner> flown_corners(const FlightModel& flight, const Trajectory& nodes);

// Whether the corner at interior node i fits its legs with its neighbours': d_{i-1} + d_i at most
// the incoming leg and d_i + d_{i+1} at most the outgoing (an infinite d never fits). When it
// does not, *incoming_short (if given) says whether the incoming leg is the one too short.
bool corner_fits(const std::vector<FlownCorner>& corners, std::size_t i,
                 bool* incoming_short = nullptr);

// The horizontal path a fixed wing flies through the corner c at `cur` (a turn-radius model): the
// circular arc of radius R tangent to the incoming leg at c.p_in and to the outgoing leg at
// c.p_out, turning by c.turn_rad towards the side the legs turn. Writes n + 1 points (n >= 1)
// equally spaced along it from p_in to p_out into x_km, y_km.
void corner_arc(const FlightModel& flight, const Vec3& prev, const Vec3& cur, const Vec3& next,
                const FlownCorner& c, int n, double* x_km, double* y_km);

// The altitude range the aircraft may fly at within horizontal distance d_km of end b of the leg
// a -> b (the part a corner at b replaces): linear, between b.z and the line's altitude d_km
// before b; early, between the two end altitudes. The lattice's conservative corner rule.
void leg_band_near_end(const FlightModel& flight, const Vec3& a, const Vec3& b, double d_km,
                       double& z_low_km, double& z_high_km);

// The leg a -> b as clearance must judge it: itself (linear), or level at the lower end altitude
// (early; for the ceiling, level at the higher). Returns the two ends.
void leg_for_clearance(const FlightModel* flight, const Vec3& a, const Vec3& b, Vec3& lo_a,
                       Vec3& lo_b);
void leg_for_ceiling(const FlightModel* flight, const Vec3& a, const Vec3& b, Vec3& hi_a,
                     Vec3& hi_b);

// The square around (x, y) of half-width d.
Extent square_around(double x_km, double y_km, double d_km);

}  // namespace uavplan
