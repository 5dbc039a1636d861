// Spec section 3, checked exactly: every segment's length, climb angle and clearance at every
// sample point; every interior node's turning angle; every node's altitude band; the endpoints'
// placement. The comparisons are the same expressions the lattice uses (model/segment.hpp), so
// a lattice edge and the evaluator never disagree.
#include "uavplan/model/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

const char* to_string(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::endpoint: return "endpoint";
    case ConstraintKind::min_segment: return "min_segment";
    case ConstraintKind::max_turn: return "max_turn";
    case ConstraintKind::max_climb: return "max_climb";
    case ConstraintKind::clearance: return "clearance";
    case ConstraintKind::altitude: return "altitude";
    case ConstraintKind::max_dive: return "max_dive";
    case ConstraintKind::no_fly: return "no_fly";
    case ConstraintKind::off_map: return "off_map";
  }
  return "?";
}

namespace {

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

}  // namespace

Evaluation evaluate(const Problem& problem, const Trajectory& nodes,
                    const EvaluateOptions& options) {
  Evaluation ev;
  const Scenario& sc = problem.scenario();
  const Constraints& c = sc.constraints;
  const Terrain& terrain = problem.terrain();
  const Extent extent = terrain.extent();
  const double max_turn = deg_to_rad(c.max_turn_deg);
  const double step = options.sampling_step_km > 0.0 ? options.sampling_step_km : c.sampling_step_km;
  const ClimbLimit climb_limit(c);
  const std::vector<NoFlyCylinder>& cylinders = sc.threats.no_fly_cylinders;
  bool feasible = true;
  auto add = [&](Violation v) {
    feasible = false;
    if (ev.violations.size() < options.max_violations) ev.violations.push_back(std::move(v));
  };

  if (nodes.size() < 2) {
    add({ConstraintKind::endpoint, -1, -1, static_cast<double>(nodes.size()), 2.0,
         "a trajectory needs at least its two endpoints"});
    ev.feasible = false;
    return ev;
  }
  const int count = static_cast<int>(nodes.size());
  const Vec3 s = problem.start(), t = problem.target();
  auto check_endpoint = [&](int i, const Vec3& want, const char* name) {
    const double err = distance(nodes[i], want);
    if (err > options.endpoint_tolerance_km) {
      add({ConstraintKind::endpoint, i, -1, err, options.endpoint_tolerance_km,
           std::string("node ") + std::to_string(i) + " must be " + name + " (" + fmt(want.x) +
               ", " + fmt(want.y) + ", " + fmt(want.z) + "), is " + fmt(err) + " km away"});
    }
  };
  check_endpoint(0, s, "S");
  check_endpoint(count - 1, t, "T");

  bool off_map = false;
  for (int i = 0; i < count; ++i) {
    const Vec3& p = nodes[i];
    ev.min_altitude_km = std::min(ev.min_altitude_km, p.z);
    ev.max_altitude_km = std::max(ev.max_altitude_km, p.z);
    // The boundary rule (model/boundary.hpp): the lattice admits and snaps with the same one.
    if (!within_bounds(p.z, 0.0, c.z_max_km)) {
      add({ConstraintKind::altitude, i, -1, p.z, p.z < 0.0 ? 0.0 : c.z_max_km,
           "node " + std::to_string(i) + " altitude " + fmt(p.z) + " km outside [0, " +
               fmt(c.z_max_km) + "]"});
    }
    if (!within_bounds(p.x, extent.x_min_km, extent.x_max_km) ||
        !within_bounds(p.y, extent.y_min_km, extent.y_max_km)) {
      off_map = true;
      add({ConstraintKind::off_map, i, -1, 0.0, 0.0,
           "node " + std::to_string(i) + " (" + fmt(p.x) + ", " + fmt(p.y) + ") is off the map"});
    }
  }
  // Off-map nodes have no terrain to check against.
  if (off_map) {
    ev.feasible = false;
    return ev;
  }

  std::vector<double> ground;
  double cost = 0.0;
  for (int i = 0; i + 1 < count; ++i) {
    const Vec3& a = nodes[i];
    const Vec3& b = nodes[i + 1];
    const double len = distance(a, b);
    ev.length_km += len;
    ev.min_segment_km = std::min(ev.min_segment_km, len);
    cost += segment_cost(a, b, sc.cost);
    if (len < c.min_segment_km) {
      add({ConstraintKind::min_segment, i, -1, len, c.min_segment_km,
           "segment " + std::to_string(i) + " length " + fmt(len) + " km < L_min " +
               fmt(c.min_segment_km)});
    }
    const double climb = climb_angle_rad(a, b);
    ev.max_climb_deg = std::max(ev.max_climb_deg, rad_to_deg(climb));
    if (!climb_limit.allows(a, b)) {
      if (c.max_dive_deg && b.z < a.z) {
        add({ConstraintKind::max_dive, i, -1, rad_to_deg(climb), *c.max_dive_deg,
             "segment " + std::to_string(i) + " dive " + fmt(rad_to_deg(climb)) + " deg > " +
                 fmt(*c.max_dive_deg)});
      } else {
        add({ConstraintKind::max_climb, i, -1, rad_to_deg(climb), c.max_climb_deg,
             "segment " + std::to_string(i) + " climb/dive " + fmt(rad_to_deg(climb)) +
                 " deg > " + fmt(c.max_climb_deg)});
      }
    }
    // No-fly cylinders: the exact segment-circle interval, not samples (model/segment.hpp).
    for (std::size_t z = 0; z < cylinders.size(); ++z) {
      double t0, t1;
      if (segment_hits_cylinder(a, b, cylinders[z]) &&
          cylinder_interval(a, b, cylinders[z], t0, t1)) {
        add({ConstraintKind::no_fly, i, static_cast<int>(z), t1 - t0, 0.0,
             "segment " + std::to_string(i) + " enters no-fly cylinder " + std::to_string(z) +
                 " over t in [" + fmt(t0) + ", " + fmt(t1) + "]"});
      }
    }
    const int m = sample_intervals(horizontal_distance(a, b), step);
    // A node the boundary rule accepted just outside the map reads the terrain on its edge.
    terrain_profile(terrain, snap_into(a.x, extent.x_min_km, extent.x_max_km),
                    snap_into(a.y, extent.y_min_km, extent.y_max_km),
                    snap_into(b.x, extent.x_min_km, extent.x_max_km),
                    snap_into(b.y, extent.y_min_km, extent.y_max_km), m, ground);
    // The trajectory's endpoints S and T are placed clear by construction (spec section 2) and
    // are checked by the endpoint rule instead.
    const int s_first = i == 0 ? 1 : 0;
    const int s_last = i + 2 == count ? m - 1 : m;
    int worst = -1;
    double worst_margin = std::numeric_limits<double>::infinity();
    for (int k = s_first; k <= s_last; ++k) {
      const double z = sample_altitude(a.z, b.z, k, m);
      const double need = ground[k] + c.clearance_km;
      ev.min_clearance_km = std::min(ev.min_clearance_km, z - ground[k]);
      ++ev.samples_checked;
      if (!(z >= need)) {
        if (worst < 0 || z - need < worst_margin) {
          worst = k;
          worst_margin = z - need;
        }
      }
    }
    if (worst >= 0) {
      add({ConstraintKind::clearance, i, worst, worst_margin + c.clearance_km, c.clearance_km,
           "segment " + std::to_string(i) + " sample " + std::to_string(worst) + "/" +
               std::to_string(m) + " is " + fmt(worst_margin + c.clearance_km) +
               " km above terrain, clearance " + fmt(c.clearance_km) + " km required"});
    }
  }
  for (int i = 1; i + 1 < count; ++i) {
    const double turn = turn_angle_rad(nodes[i - 1], nodes[i], nodes[i + 1]);
    ev.max_turn_deg = std::max(ev.max_turn_deg, rad_to_deg(turn));
    if (turn > max_turn) {
      add({ConstraintKind::max_turn, i, -1, rad_to_deg(turn), c.max_turn_deg,
           "node " + std::to_string(i) + " turn " + fmt(rad_to_deg(turn)) + " deg > " +
               fmt(c.max_turn_deg)});
    }
  }
  ev.raw_cost = cost;
  ev.feasible = feasible;
  ev.cost = feasible ? cost : std::numeric_limits<double>::quiet_NaN();
  if (options.certified) {
    // The whole closed segments, S and T included: placement puts them at or above
    // terrain + clearance, so including them changes nothing for a correctly placed trajectory.
    const TrajectoryCertificate cert =
        certify_trajectory(terrain, nodes, c.clearance_km, options.certify);
    ev.certified_checked = true;
    ev.certified_verdict = cert.verdict;
    ev.certified_min_margin_km = cert.lower_km;
    ev.certified_attained_margin_km = cert.upper_km;
    ev.certified_worst_segment = cert.worst_segment;
    ev.certified_worst_t = cert.worst_t;
    ev.certified_evaluations = cert.evaluations;
    bool sampled_clear = true;
    for (const Violation& v : ev.violations) {
      sampled_clear = sampled_clear && v.kind != ConstraintKind::clearance;
    }
    if (ev.violations.size() >= options.max_violations) sampled_clear = false;  // unknown
    if (sampled_clear && cert.verdict != CertifiedVerdict::clear) {
      ev.certified_note =
          "sampled clearance passes but the certified check says " +
          std::string(to_string(cert.verdict)) + ": segment " +
          std::to_string(cert.worst_segment) + " at t = " + fmt(cert.worst_t) + " is " +
          fmt(cert.upper_km) + " km from terrain + clearance (certified lower bound " +
          fmt(cert.lower_km) + ")";
    } else if (!sampled_clear && cert.verdict == CertifiedVerdict::clear &&
               ev.violations.size() < options.max_violations) {
      ev.certified_note = "sampled clearance fails but the certified check proves it clear";
    }
  }
  return ev;
}

}  // namespace uavplan
