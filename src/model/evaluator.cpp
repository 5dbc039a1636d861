// Docs/problem.md section 3, checked exactly: every segment's length, climb angle and clearance at
// every sample point; every interior node's turning angle; every node's altitude band; the
// endpoints' placement. The comparisons are the same expressions the lattice uses
// (model/segment.hpp), so a lattice edge and the evaluator never disagree.
#include "uavplan/model/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

const char* to_string(ConstraintKind kind) {
  switch (kind) {
    case ConstraintKind::endpoint:
      return "endpoint";
    case ConstraintKind::min_segment:
      return "min_segment";
    case ConstraintKind::max_turn:
      return "max_turn";
    case ConstraintKind::max_climb:
      return "max_climb";
    case ConstraintKind::clearance:
      return "clearance";
    case ConstraintKind::altitude:
      return "altitude";
    case ConstraintKind::max_dive:
      return "max_dive";
    case ConstraintKind::no_fly:
      return "no_fly";
    case ConstraintKind::off_map:
      return "off_map";
    case ConstraintKind::source_clearance:
      return "source_clearance";
    case ConstraintKind::over_void:
      return "over_void";
    case ConstraintKind::max_agl:
      return "max_agl";
    case ConstraintKind::corner:
      return "corner";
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

// The user's statement about the ground in voids, as a report states it ("" without one).
std::string void_statement(const Scenario& sc) {
  if (!sc.geo) return "";
  const GeoRasterOptions& r = sc.geo->raster;
  if (r.void_ground_max_m) {
    return "terrain.void_ground_max_m = " + fmt(*r.void_ground_max_m) + " m";
  }
  if (r.void_rim_allowance_m) {
    return "terrain.void_rim_allowance_m = " + fmt(*r.void_rim_allowance_m) + " m";
  }
  return "";
}

// What the source check has seen so far over voids: the first leg over unknown ground and the
// void there, the largest void met.
struct VoidTally {
  int unknown_leg = -1;
  std::int32_t unknown_id = -1;
  long unknown_legs = 0;
  std::int32_t largest = -1;
};

// The excess clearance over real cells (the price of the guarantee): median and largest of
// z - ground - clearance over the samples (NaN without one).
void excess_figures(std::vector<double>& excess, Evaluation& ev) {
  if (excess.empty()) return;
  const auto mid = excess.begin() + static_cast<std::ptrdiff_t>(excess.size() / 2);
  std::nth_element(excess.begin(), mid, excess.end());
  double median = *mid;
  if (excess.size() % 2 == 0) median = 0.5 * (median + *std::max_element(excess.begin(), mid));
  ev.source_excess_median_km = median;
  ev.source_excess_max_km = *std::max_element(excess.begin(), excess.end());
}

// The path as flown, for the source check: with a turn radius, each leg between the tangent
// points of its corners and each corner along its arc (FlownCorner, corner_arc); otherwise (no
// flight model; an acceptance radius, whose path may be anywhere within its radius of the corner;
// or a corner too sharp for its legs, a corner violation already) the legs through the waypoints.
struct FlownLegs {
  bool arcs = false;
  std::vector<FlownCorner> corners;  // per node; interior nodes only
};

FlownLegs flown_legs(const FlightModel* flight, const Trajectory& nodes) {
  FlownLegs out;
  if (flight == nullptr || flight->corner != CornerRule::turn_radius || nodes.size() < 3) {
    return out;
  }
  out.corners = flown_corners(*flight, nodes);
  for (std::size_t i = 1; i + 1 < nodes.size(); ++i) {
    if (!corner_fits(out.corners, i)) return {};
  }
  out.arcs = true;
  return out;
}

// The source check's samples so far: what the aircraft's path has met over the source DEM.
struct SourceWitness {
  const SourceRaster& src;
  const Terrain* overlay;  // eq. 3's Gaussian peaks, or null
  double clearance_km;
  Evaluation& ev;
  std::vector<double> xs, ys, zs, lo, hi;
  std::vector<std::int32_t> ids;
  std::vector<double> excess;
  int worst_sample = -1, worst_m = 1;
  VoidTally voids;
  bool leg_void = false, leg_unknown = false;

  void resize(int m) {
    for (std::vector<double>* v : {&xs, &ys, &lo, &hi}) v->resize(static_cast<std::size_t>(m) + 1);
  }
  // The m + 1 samples in xs, ys with their altitudes for clearance (lo) and ceiling (hi), on leg
  // i (corner: the node whose arc, ending leg i, they lie on; -1 on the leg itself).
  void check(int m, int i, int corner) {
    zs.resize(xs.size());
    ids.resize(xs.size());
    src.sample(m + 1, xs.data(), ys.data(), zs.data(), ids.data());
    for (int k = 0; k <= m; ++k) {
      const double ground = overlay ? std::max(zs[k], overlay->height_km(xs[k], ys[k])) : zs[k];
      const double above = lo[k] - ground;
      ++ev.source_samples;
      if (ids[k] >= 0) {
        ++ev.void_samples;
        leg_void = true;
        ev.void_min_clearance_km = std::min(ev.void_min_clearance_km, above);
        if (src.void_unknown(ids[k]) && !leg_unknown) {
          leg_unknown = true;
          if (voids.unknown_leg < 0) voids.unknown_leg = i, voids.unknown_id = ids[k];
        }
        if (voids.largest < 0 || src.void_cells(ids[k]) > src.void_cells(voids.largest)) {
          voids.largest = ids[k];
        }
        continue;
      }
      ev.source_max_agl_km = std::max(ev.source_max_agl_km, hi[k] - ground);
      excess.push_back(above - clearance_km);
      if (above < ev.source_min_clearance_km) {
        ev.source_min_clearance_km = above;
        ev.source_worst_segment = i;
        ev.source_worst_corner = corner;
        ev.source_worst_t = corner >= 0 ? 1.0 : static_cast<double>(k) / m;
        worst_sample = k;
        worst_m = m;
      }
    }
  }
  // Every leg (between its tangent points with arcs) and every arc, step_km apart at most.
  void walk(const Trajectory& nodes, const FlightModel* flight, double step_km);
};

void SourceWitness::walk(const Trajectory& nodes, const FlightModel* flight, double step_km) {
  const FlownLegs flown = flown_legs(flight, nodes);
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    // The altitudes the aircraft may fly: the lower ends for clearance, the higher for the
    // ceiling (the same as the segment's without an early altitude rule).
    Vec3 a, b, ha, hb;
    leg_for_clearance(flight, nodes[i], nodes[i + 1], a, b);
    leg_for_ceiling(flight, nodes[i], nodes[i + 1], ha, hb);
    // The part of the leg flown: from the tangent point of the corner at node i to that of the
    // corner at node i + 1 (the whole leg without arcs), as fractions of the leg.
    const double len = horizontal_distance(a, b);
    const bool arc_in = flown.arcs && i > 0, arc_out = flown.arcs && i + 2 < nodes.size();
    const double t0 = arc_in && len > 0.0 ? flown.corners[i].d_km / len : 0.0;
    const double t1 = arc_out && len > 0.0 ? 1.0 - flown.corners[i + 1].d_km / len : 1.0;
    const int m = sample_intervals(len * (t1 - t0), step_km);
    resize(m);
    for (int k = 0; k <= m; ++k) {
      const double t = t0 + (t1 - t0) * static_cast<double>(k) / m;
      xs[k] = a.x + (b.x - a.x) * t, ys[k] = a.y + (b.y - a.y) * t;
      lo[k] = a.z + (b.z - a.z) * t, hi[k] = ha.z + (hb.z - ha.z) * t;
    }
    leg_void = leg_unknown = false;
    check(m, static_cast<int>(i), -1);
    if (arc_out && flown.corners[i + 1].d_km > 0.0) {
      // The arc that ends this leg, at the corner's lowest (clearance) and highest altitude.
      const FlownCorner& fc = flown.corners[i + 1];
      const int n = sample_intervals(flight->radius_km * fc.turn_rad, step_km);
      resize(n);
      corner_arc(*flight, nodes[i], nodes[i + 1], nodes[i + 2], fc, n, xs.data(), ys.data());
      std::fill(lo.begin(), lo.end(), fc.z_low_km);
      std::fill(hi.begin(), hi.end(), fc.z_high_km);
      check(n, static_cast<int>(i), static_cast<int>(i) + 1);
    }
    ev.void_legs += leg_void ? 1 : 0;
    voids.unknown_legs += leg_unknown ? 1 : 0;
  }
}

// The source check: every leg sampled every step against the source raster itself (the ground the
// aircraft flies over), eq. 3's Gaussian peaks added as the model adds them, along the path as
// flown (FlownLegs). It never relies on the planning grid, so it is an independent witness of the
// envelope's guarantee. Samples whose bilinear support touches a void are counted apart: their
// ground is the user's statement (or unknown, which makes the leg infeasible), not the DEM's.
template <typename Add>
void source_check(const Problem& problem, const Trajectory& nodes, const EvaluateOptions& options,
                  Evaluation& ev, Add&& add) {
  const Scenario& sc = problem.scenario();
  const Constraints& c = sc.constraints;
  const SourceRaster& src = *problem.source_raster();
  // Eq. 3's overlay (the Gaussian peaks) stands on the source DEM as on the planning grid.
  const std::shared_ptr<const Terrain> overlay = problem.terrain().max_of().overlay;
  const double step = options.source_step_km > 0.0 ? options.source_step_km
                      : sc.geo                     ? sc.geo->source_step_m * 1e-3
                                                   : c.sampling_step_km;
  ev.source_checked = true;
  ev.source_step_km = step;
  ev.void_statement = void_statement(sc);
  if (sc.geo) ev.dem_error_km = sc.geo->dem_error_m * 1e-3;
  SourceWitness w{src, overlay.get(), c.clearance_km, ev, {}, {}, {}, {}, {}, {}, {}};
  w.walk(nodes, c.flight ? &*c.flight : nullptr, step);
  std::vector<double>& excess = w.excess;
  const VoidTally& voids = w.voids;
  const int worst_sample = w.worst_sample, worst_m = w.worst_m;
  excess_figures(excess, ev);
  if (voids.largest >= 0) {
    ev.largest_void_cells = src.void_cells(voids.largest);
    ev.largest_void_m2 = static_cast<double>(ev.largest_void_cells) * src.cell_area_m2();
  }
  if (ev.source_min_clearance_km < c.clearance_km - kClearanceRoundingKm) {
    add({ConstraintKind::source_clearance, ev.source_worst_segment, worst_sample,
         ev.source_min_clearance_km, c.clearance_km,
         (ev.source_worst_corner >= 0
              ? "the arc at node " + std::to_string(ev.source_worst_corner) + " (after segment " +
                    std::to_string(ev.source_worst_segment) + ") sample "
              : "segment " + std::to_string(ev.source_worst_segment) + " sample ") +
             std::to_string(worst_sample) + "/" + std::to_string(worst_m) + " is " +
             fmt(ev.source_min_clearance_km * 1e3) + " m above the source DEM (" + src.source() +
             "), clearance " + fmt(c.clearance_km * 1e3) + " m required"});
  }
  // Over a stated void the planning grid bounds the stated ground, so clearance over it is the
  // same guarantee; checked here as well, against the statement.
  if (ev.void_min_clearance_km < c.clearance_km - kClearanceRoundingKm && voids.unknown_legs == 0) {
    add({ConstraintKind::source_clearance, -1, -1, ev.void_min_clearance_km, c.clearance_km,
         fmt(ev.void_min_clearance_km * 1e3) + " m above the ground stated for no-data voids (" +
             ev.void_statement + "), clearance " + fmt(c.clearance_km * 1e3) + " m required"});
  }
  if (c.max_agl_km && ev.source_max_agl_km > *c.max_agl_km + kClearanceRoundingKm) {
    add({ConstraintKind::max_agl, -1, -1, ev.source_max_agl_km, *c.max_agl_km,
         "a sample of the source check is " + fmt(ev.source_max_agl_km * 1e3) +
             " m above the source DEM, over the ceiling of " + fmt(*c.max_agl_km * 1e3) +
             " m (constraints.max_agl_m less constraints.dem_error_m)"});
  }
  if (voids.unknown_legs > 0) {
    add({ConstraintKind::over_void, voids.unknown_leg, -1, static_cast<double>(voids.unknown_legs),
         0.0,
         std::to_string(voids.unknown_legs) + " legs (first: segment " +
             std::to_string(voids.unknown_leg) + ") fly over " +
             src.void_info(voids.unknown_id).describe(voids.unknown_id) + " of " + src.source() +
             ", whose ground is unknown; state an upper bound of it with "
             "terrain.void_ground_max_m or terrain.void_rim_allowance_m, or keep the corridor "
             "clear of it"});
  }
}

// The ceiling above ground over the whole of every segment, against the lower envelope of the
// source (a void's ground has none, so a segment over one is never proven below the ceiling).
template <typename Add>
void check_ceiling(const Problem& problem, const Trajectory& nodes, Evaluation& ev, Add&& add) {
  const double max_agl = *problem.scenario().constraints.max_agl_km;
  ev.ceiling_checked = true;
  ev.max_agl_km = max_agl;
  ev.ceiling_certified = true;
  const std::optional<FlightModel>& flight = problem.scenario().constraints.flight;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    Vec3 a, b;  // the segment at the highest altitudes the aircraft may fly it
    leg_for_ceiling(flight ? &*flight : nullptr, nodes[i], nodes[i + 1], a, b);
    if (below_ceiling(*problem.negated_floor(), a, b, max_agl)) continue;
    // The full certificate, for the message: where the segment comes closest to breaking it.
    const SegmentCertificate cert =
        ceiling_certificate(*problem.negated_floor(), a, b, max_agl, false);
    ev.ceiling_certified = false;
    add({ConstraintKind::max_agl, static_cast<int>(i), -1, max_agl - cert.upper_km, max_agl,
         "segment " + std::to_string(i) + " is not proven below the ceiling of " +
             fmt(max_agl * 1e3) +
             " m above ground (constraints.max_agl_m less constraints.dem_error_m) over its "
             "whole length: near t = " +
             fmt(cert.t_min) + " it reaches up to " + fmt((max_agl - cert.upper_km) * 1e3) +
             " m above the lower envelope of the source (or crosses a no-data void, whose "
             "ground has no lower bound)"});
  }
}

// One evaluation in progress: the verdict being filled and the rule for adding a violation (kept
// up to options.max_violations; any violation makes the trajectory infeasible).
struct EvaluationRun {
  const Problem& problem;
  const Trajectory& nodes;
  const EvaluateOptions& options;
  const Constraints& c;
  Evaluation ev;
  bool feasible = true;
  std::vector<bool> sampled_bad;  // per segment: the sampled clearance check failed

  void add(Violation v) {
    feasible = false;
    if (ev.violations.size() < options.max_violations) ev.violations.push_back(std::move(v));
  }
  int count() const { return static_cast<int>(nodes.size()); }
};

// Endpoints at S and T, every node in the altitude band and on the map. Returns false when a
// node is off the map (no terrain to check against).
bool check_nodes(EvaluationRun& run, const Extent& extent) {
  const Trajectory& nodes = run.nodes;
  const Constraints& c = run.c;
  auto check_endpoint = [&](int i, const Vec3& want, const char* name) {
    const double err = distance(nodes[i], want);
    if (err > run.options.endpoint_tolerance_km) {
      run.add({ConstraintKind::endpoint, i, -1, err, run.options.endpoint_tolerance_km,
               std::string("node ") + std::to_string(i) + " must be " + name + " (" + fmt(want.x) +
                   ", " + fmt(want.y) + ", " + fmt(want.z) + "), is " + fmt(err) + " km away"});
    }
  };
  check_endpoint(0, run.problem.start(), "S");
  check_endpoint(run.count() - 1, run.problem.target(), "T");
  bool off_map = false;
  for (int i = 0; i < run.count(); ++i) {
    const Vec3& p = nodes[i];
    run.ev.min_altitude_km = std::min(run.ev.min_altitude_km, p.z);
    run.ev.max_altitude_km = std::max(run.ev.max_altitude_km, p.z);
    // The boundary rule (model/boundary.hpp): the lattice admits and snaps with the same one.
    if (!within_bounds(p.z, 0.0, c.z_max_km)) {
      run.add({ConstraintKind::altitude, i, -1, p.z, p.z < 0.0 ? 0.0 : c.z_max_km,
               "node " + std::to_string(i) + " altitude " + fmt(p.z) + " km outside [0, " +
                   fmt(c.z_max_km) + "]"});
    }
    if (!within_bounds(p.x, extent.x_min_km, extent.x_max_km) ||
        !within_bounds(p.y, extent.y_min_km, extent.y_max_km)) {
      off_map = true;
      run.add(
          {ConstraintKind::off_map, i, -1, 0.0, 0.0,
           "node " + std::to_string(i) + " (" + fmt(p.x) + ", " + fmt(p.y) + ") is off the map"});
    }
  }
  return !off_map;
}

// Segment i's length, climb or dive, no-fly cylinders (the exact segment-circle interval, not
// samples: model/segment.hpp) and the problem statement's sampled clearance; returns its eq. 4
// cost.
double check_segment(EvaluationRun& run, int i, const Extent& extent, double step,
                     const ClimbLimit& climb_limit, std::vector<double>& ground) {
  const Scenario& sc = run.problem.scenario();
  const Constraints& c = run.c;
  const Vec3& a = run.nodes[i];
  const Vec3& b = run.nodes[i + 1];
  const double len = distance(a, b);
  run.ev.length_km += len;
  run.ev.min_segment_km = std::min(run.ev.min_segment_km, len);
  if (len < c.min_segment_km) {
    run.add({ConstraintKind::min_segment, i, -1, len, c.min_segment_km,
             "segment " + std::to_string(i) + " length " + fmt(len) + " km < L_min " +
                 fmt(c.min_segment_km)});
  }
  const double climb = climb_angle_rad(a, b);
  run.ev.max_climb_deg = std::max(run.ev.max_climb_deg, rad_to_deg(climb));
  if (!climb_limit.allows(a, b)) {
    if (c.max_dive_deg && b.z < a.z) {
      run.add({ConstraintKind::max_dive, i, -1, rad_to_deg(climb), *c.max_dive_deg,
               "segment " + std::to_string(i) + " dive " + fmt(rad_to_deg(climb)) + " deg > " +
                   fmt(*c.max_dive_deg)});
    } else {
      run.add({ConstraintKind::max_climb, i, -1, rad_to_deg(climb), c.max_climb_deg,
               "segment " + std::to_string(i) + " climb/dive " + fmt(rad_to_deg(climb)) +
                   " deg > " + fmt(c.max_climb_deg)});
    }
  }
  const std::vector<NoFlyCylinder>& cylinders = sc.threats.no_fly_cylinders;
  for (std::size_t z = 0; z < cylinders.size(); ++z) {
    double t0, t1;
    if (segment_hits_cylinder(a, b, cylinders[z]) &&
        cylinder_interval(a, b, cylinders[z], t0, t1)) {
      run.add({ConstraintKind::no_fly, i, static_cast<int>(z), t1 - t0, 0.0,
               "segment " + std::to_string(i) + " enters no-fly cylinder " + std::to_string(z) +
                   " over t in [" + fmt(t0) + ", " + fmt(t1) + "]"});
    }
  }
  const int m = sample_intervals(horizontal_distance(a, b), step);
  Vec3 lo_a, lo_b;  // the altitudes clearance is judged at (model/flight.hpp)
  leg_for_clearance(c.flight ? &*c.flight : nullptr, a, b, lo_a, lo_b);
  // A node the boundary rule accepted just outside the map reads the terrain on its edge.
  terrain_profile(run.problem.terrain(), snap_into(a.x, extent.x_min_km, extent.x_max_km),
                  snap_into(a.y, extent.y_min_km, extent.y_max_km),
                  snap_into(b.x, extent.x_min_km, extent.x_max_km),
                  snap_into(b.y, extent.y_min_km, extent.y_max_km), m, ground);
  const SampleRange samples = clearance_samples(i == 0, i + 2 == run.count(), m);
  int worst = -1;
  double worst_margin = std::numeric_limits<double>::infinity();
  for (int k = samples.first; k <= samples.last; ++k) {
    const double z = sample_altitude(lo_a.z, lo_b.z, k, m);
    const double need = ground[k] + c.clearance_km;
    run.ev.min_clearance_km = std::min(run.ev.min_clearance_km, z - ground[k]);
    ++run.ev.samples_checked;
    if (run.options.keep_samples) {
      ClearanceSample cs{i, k, 0.0, 0.0, z, ground[k]};
      sample_xy(a.x, a.y, b.x, b.y, k, m, cs.x_km, cs.y_km);
      run.ev.samples.push_back(cs);
    }
    if (!(z >= need) && (worst < 0 || z - need < worst_margin)) {
      worst = k;
      worst_margin = z - need;
    }
  }
  if (worst >= 0) {
    run.sampled_bad[static_cast<std::size_t>(i)] = true;
    run.add({ConstraintKind::clearance, i, worst, worst_margin + c.clearance_km, c.clearance_km,
             "segment " + std::to_string(i) + " sample " + std::to_string(worst) + "/" +
                 std::to_string(m) + " is " + fmt(worst_margin + c.clearance_km) +
                 " km above terrain, clearance " + fmt(c.clearance_km) + " km required"});
  }
  return segment_cost(a, b, sc.cost);
}

void check_turns(EvaluationRun& run) {
  const double max_turn = deg_to_rad(run.c.max_turn_deg);
  for (int i = 1; i + 1 < run.count(); ++i) {
    const double turn = turn_angle_rad(run.nodes[i - 1], run.nodes[i], run.nodes[i + 1]);
    run.ev.max_turn_deg = std::max(run.ev.max_turn_deg, rad_to_deg(turn));
    if (turn > max_turn) {
      run.add({ConstraintKind::max_turn, i, -1, rad_to_deg(turn), run.c.max_turn_deg,
               "node " + std::to_string(i) + " turn " + fmt(rad_to_deg(turn)) + " deg > " +
                   fmt(run.c.max_turn_deg)});
    }
  }
}

// What the corner rule assumes, in one sentence for reports.
std::string flight_assumption(const FlightModel& f) {
  const std::string r = fmt(f.radius_km * 1e3) + " m";
  std::string out = f.corner == CornerRule::turn_radius
                        ? "fixed wing: tangent arcs of radius " + r +
                              " at each interior waypoint, d = R tan(turn / 2) before and after it"
                        : "multirotor: the next waypoint taken within the acceptance radius " + r +
                              "; the path stays within it of the corner";
  out += f.altitude == FlightAltitude::linear
             ? "; altitude linear along each leg"
             : "; altitude anywhere between a leg's end altitudes (clearance at the lower)";
  return out;
}

// Corner i as flown: its d fits its legs with its neighbours' (d_{i-1} + d_i and d_i + d_{i+1}
// at most the horizontal leg lengths), and its lowest altitude clears the highest ground of the
// box of the triangle (p_in, corner, p_out) on the planning grid (an upper envelope of the source
// DEM), and its highest stays under the ceiling over the lowest ground there.
void check_corners(EvaluationRun& run, const FlightModel& f) {
  Evaluation& ev = run.ev;
  ev.flight_checked = true;
  ev.flight_assumption = flight_assumption(f);
  const int n = run.count();
  const std::vector<FlownCorner> corners = flown_corners(f, run.nodes);
  for (int i = 1; i + 1 < n; ++i) {
    const FlownCorner& cn = corners[i];
    ++ev.corners_checked;
    ev.corner_max_distance_km = std::max(ev.corner_max_distance_km, cn.d_km);
    bool in = false;
    if (!corner_fits(corners, static_cast<std::size_t>(i), &in)) {
      const double before = i > 1 ? corners[i - 1].d_km : 0.0;
      const double after = i + 2 < n ? corners[i + 1].d_km : 0.0;
      run.add({ConstraintKind::corner, i, -1, cn.d_km * 1e3, (in ? cn.in_km : cn.out_km) * 1e3,
               "corner at node " + std::to_string(i) + " (turn " + fmt(rad_to_deg(cn.turn_rad)) +
                   " deg) needs d = " + fmt(cn.d_km * 1e3) + " m with radius " +
                   fmt(f.radius_km * 1e3) + " m, but its " + (in ? "incoming" : "outgoing") +
                   " leg is " + fmt((in ? cn.in_km : cn.out_km) * 1e3) + " m long" +
                   ((in ? before : after) > 0.0 ? " and the neighbouring corner takes " +
                                                      fmt((in ? before : after) * 1e3) + " m of it"
                                                : "") +
                   ": the radius cannot fly this turn within the leg"});
      continue;
    }
    const double ground = run.problem.terrain().max_height_in(cn.box);
    const double margin = cn.z_low_km - ground - run.c.clearance_km;
    if (margin < ev.corner_min_margin_km) {
      ev.corner_min_margin_km = margin;
      ev.corner_worst = i;
    }
    if (!(margin >= -kClearanceRoundingKm)) {
      run.add({ConstraintKind::corner, i, -1, (cn.z_low_km - ground) * 1e3,
               run.c.clearance_km * 1e3,
               "corner at node " + std::to_string(i) + " as flown (d = " + fmt(cn.d_km * 1e3) +
                   " m) may pass at " + fmt(cn.z_low_km * 1e3) + " m, " +
                   fmt((cn.z_low_km - ground) * 1e3) +
                   " m above the highest ground near it (planning grid), clearance " +
                   fmt(run.c.clearance_km * 1e3) + " m required"});
    }
    if (run.c.max_agl_km && run.problem.negated_floor() != nullptr) {
      const double floor = -run.problem.negated_floor()->max_height_in(cn.box);
      if (!(cn.z_high_km - floor <= *run.c.max_agl_km + kClearanceRoundingKm)) {
        run.add({ConstraintKind::corner, i, -1, (cn.z_high_km - floor) * 1e3,
                 *run.c.max_agl_km * 1e3,
                 "corner at node " + std::to_string(i) + " as flown may rise to " +
                     fmt((cn.z_high_km - floor) * 1e3) +
                     " m above the lowest ground near it, over the ceiling of " +
                     fmt(*run.c.max_agl_km * 1e3) + " m"});
      }
    }
  }
}

// The certified rule as the verdict: every segment the sampled check passed must be proven clear.
void apply_certified_rule(EvaluationRun& run, const TrajectoryCertificate& cert) {
  const Constraints& c = run.c;
  run.ev.certified_rule = true;
  for (int i = 0; i + 1 < run.count(); ++i) {
    const SegmentCertificate& sc_i = cert.segments[static_cast<std::size_t>(i)];
    if (sc_i.verdict == CertifiedVerdict::clear || run.sampled_bad[static_cast<std::size_t>(i)]) {
      continue;  // a sampled violation already names this segment
    }
    const double above = sc_i.upper_km + c.clearance_km - kClearanceRoundingKm;
    run.add({ConstraintKind::clearance, i, -1, above, c.clearance_km,
             "segment " + std::to_string(i) + " is " + fmt(above) + " km above terrain at t = " +
                 fmt(sc_i.t_min) + " (certified check: " + to_string(sc_i.verdict) +
                 "), clearance " + fmt(c.clearance_km) + " km required along the whole segment"});
  }
}

// The certificate's figures in the evaluation, and a note where it and the sampled check
// disagree (only when the sampled rule is the verdict).
void report_certificate(EvaluationRun& run, TrajectoryCertificate cert) {
  Evaluation& ev = run.ev;
  const EvaluateOptions& options = run.options;
  if (run.c.certified_clearance) {
    // The certificate's margins are reported against the clearance itself.
    cert.lower_km -= kClearanceRoundingKm;
    cert.upper_km -= kClearanceRoundingKm;
  }
  ev.certified_checked = true;
  ev.certified_verdict = cert.verdict;
  ev.certified_min_margin_km = cert.lower_km;
  ev.certified_attained_margin_km = cert.upper_km;
  ev.certified_worst_segment = cert.worst_segment;
  ev.certified_worst_t = cert.worst_t;
  ev.certified_evaluations = cert.evaluations;
  // With the certified rule the verdict already is the certified one: nothing to disagree with.
  if (run.c.certified_clearance) return;
  bool sampled_clear = true;
  for (const Violation& v : ev.violations) {
    sampled_clear = sampled_clear && v.kind != ConstraintKind::clearance;
  }
  if (ev.violations.size() >= options.max_violations) sampled_clear = false;  // unknown
  if (sampled_clear && cert.verdict != CertifiedVerdict::clear) {
    ev.certified_note =
        "sampled clearance passes but the certified check says " +
        std::string(to_string(cert.verdict)) + ": segment " + std::to_string(cert.worst_segment) +
        " at t = " + fmt(cert.worst_t) + " is " + fmt(cert.upper_km) +
        " km from terrain + clearance (certified lower bound " + fmt(cert.lower_km) + ")";
  } else if (!sampled_clear && cert.verdict == CertifiedVerdict::clear &&
             ev.violations.size() < options.max_violations) {
    ev.certified_note = "sampled clearance fails but the certified check proves it clear";
  }
}

}  // namespace

Evaluation evaluate(const Problem& problem, const Trajectory& nodes,
                    const EvaluateOptions& options) {
  const Constraints& c = problem.scenario().constraints;
  EvaluationRun run{problem, nodes, options, c, {}, true, {}};
  if (nodes.size() < 2) {
    run.add({ConstraintKind::endpoint, -1, -1, static_cast<double>(nodes.size()), 2.0,
             "a trajectory needs at least its two endpoints"});
    run.ev.feasible = false;
    return run.ev;
  }
  const Extent extent = problem.terrain().extent();
  if (!check_nodes(run, extent)) {
    run.ev.feasible = false;
    return run.ev;
  }
  const double step =
      options.sampling_step_km > 0.0 ? options.sampling_step_km : c.sampling_step_km;
  const ClimbLimit climb_limit(c);
  std::vector<double> ground;
  run.sampled_bad.assign(nodes.size(), false);
  double cost = 0.0;
  for (int i = 0; i + 1 < run.count(); ++i) {
    cost += check_segment(run, i, extent, step, climb_limit, ground);
  }
  check_turns(run);
  if (c.flight) check_corners(run, *c.flight);
  // The certified rule: the whole closed segments, S and T included (placement puts them at or
  // above terrain + clearance, up to kClearanceRoundingKm), proven clear over the terrain.
  std::optional<TrajectoryCertificate> cert;
  if (options.certified || c.certified_clearance) {
    CertifyOptions certify = options.certify;
    if (!options.certified) certify.verdict_only = true;
    const double need =
        c.certified_clearance ? c.clearance_km - kClearanceRoundingKm : c.clearance_km;
    cert = certify_trajectory(problem.terrain(), nodes, need, certify,
                              c.flight ? &*c.flight : nullptr);
  }
  if (c.certified_clearance) apply_certified_rule(run, *cert);
  if (c.max_agl_km && problem.negated_floor() != nullptr) {
    check_ceiling(problem, nodes, run.ev, [&](Violation v) { run.add(std::move(v)); });
  }
  if (options.source_check && problem.source_raster() != nullptr) {
    source_check(problem, nodes, options, run.ev, [&](Violation v) { run.add(std::move(v)); });
  }
  run.ev.raw_cost = cost;
  run.ev.feasible = run.feasible;
  run.ev.cost = run.feasible ? cost : std::numeric_limits<double>::quiet_NaN();
  if (options.certified) report_certificate(run, std::move(*cert));
  return run.ev;
}

}  // namespace uavplan
