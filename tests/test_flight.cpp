// The path as flown (vehicle.flight, docs/real-terrain.md "The path as flown"): the corner
// geometry (d = R tan(turn / 2), a multirotor's acceptance radius), a turn the radius cannot fly
// within its legs refused naming the corner, the key rules of the section, and over every DEM of
// the data folder the flown path of a fixed wing (tangent arcs of R = v^2 / (g tan(bank)),
// altitude by the "early" rule) checked independently: the arcs built here from their centres and
// tangent points, the whole path sampled every 1 m, the ground read with GDAL itself (bilinear,
// geo_test_util.hpp), lon/lat from the result's frame rebuilt with OGR.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/mission_import.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using geo_test::Case;
using geo_test::IndependentDem;
using geo_test::IndependentFrame;
using geo_test::LonLatAlt;
using nlohmann::json;
using namespace uavplan;

constexpr double kDeg = M_PI / 180.0;

// 20 m/s at 30 deg of bank: R = v^2 / (g tan(bank)), computed here, not by uavplan.
const double kSpeed = 20.0, kBank = 30.0;
const double kRadiusM = kSpeed * kSpeed / (9.80665 * std::tan(kBank * kDeg));

json fixed_wing(const std::string& altitude) {
  return {{"type", "fixed_wing"},
          {"cruise_speed_mps", kSpeed},
          {"takeoff", false},
          {"flight", {{"bank_deg", kBank}, {"altitude", altitude}}}};
}

// ---- Corner geometry. ----

TEST(FlightGeometry, CornerDistanceIsRTanHalfTurnOrTheAcceptanceRadius) {
  FlightModel fw{CornerRule::turn_radius, 0.0706, FlightAltitude::linear};
  EXPECT_NEAR(corner_distance_km(fw, 60 * kDeg), 0.0706 * std::tan(30 * kDeg), 1e-15);
  EXPECT_EQ(corner_distance_km(fw, 0.0), 0.0);
  EXPECT_TRUE(std::isinf(corner_distance_km(fw, M_PI)));
  FlightModel mr{CornerRule::acceptance_radius, 0.005, FlightAltitude::linear};
  EXPECT_EQ(corner_distance_km(mr, 0.0), 0.005);
  EXPECT_EQ(corner_distance_km(mr, 1.0), 0.005);
}

TEST(FlightGeometry, CornerPointsBoxAndAltitudes) {
  // A right-angle turn at the origin: in along +x, out along +y; d = R tan(45 deg) = R.
  FlightModel f{CornerRule::turn_radius, 0.1, FlightAltitude::linear};
  const Vec3 prev{-1.0, 0.0, 1.0}, cur{0.0, 0.0, 2.0}, next{0.0, 1.0, 4.0};
  const FlownCorner c = flown_corner(f, prev, cur, next);
  EXPECT_NEAR(c.turn_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(c.d_km, 0.1, 1e-12);
  EXPECT_NEAR(c.p_in.x, -0.1, 1e-12);
  EXPECT_NEAR(c.p_out.y, 0.1, 1e-12);
  EXPECT_NEAR(c.box.x_min_km, -0.1, 1e-12);
  EXPECT_NEAR(c.box.y_max_km, 0.1, 1e-12);
  // Linear: the altitudes of p_in (2 - 0.1) and p_out (2 + 0.2).
  EXPECT_NEAR(c.z_low_km, 1.9, 1e-12);
  EXPECT_NEAR(c.z_high_km, 2.2, 1e-12);
  f.altitude = FlightAltitude::early;  // the three waypoints' altitudes
  const FlownCorner e = flown_corner(f, prev, cur, next);
  EXPECT_EQ(e.z_low_km, 1.0);
  EXPECT_EQ(e.z_high_km, 4.0);
}

// ---- Scenario keys. ----

json boulder_with(const json& vehicle) {
  json j = geo_test::case_scenario(geo_test::kCases[4]);
  j["vehicle"] = vehicle;
  return j;
}

void expect_refused(const json& vehicle, const std::string& field) {
  try {
    Problem::build(scenario_from_json(boulder_with(vehicle)), {.build_lattice = false});
    ADD_FAILURE() << "accepted: " << vehicle.dump();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(FlightKeys, BadFlightSectionsAreRefusedNamingTheField) {
  UAVPLAN_REQUIRE_DATA();
  json v = fixed_wing("early");
  v["flight"]["radius"] = 5;
  expect_refused(v, "vehicle.flight.radius");
  v = fixed_wing("sometimes");
  expect_refused(v, "vehicle.flight.altitude");
  v = fixed_wing("linear");
  v["flight"]["acceptance_radius_m"] = 5;
  expect_refused(v, "vehicle.flight.acceptance_radius_m");
  v = fixed_wing("linear");
  v["flight"]["turn_radius_m"] = 50;  // and bank_deg: one of the two
  expect_refused(v, "vehicle.flight");
  v = fixed_wing("linear");
  v["flight"]["bank_deg"] = 90;
  expect_refused(v, "vehicle.flight.bank_deg");
  json m = {{"type", "multirotor"},
            {"cruise_speed_mps", 8},
            {"takeoff", false},
            {"flight", {{"altitude", "linear"}}}};
  expect_refused(m, "vehicle.flight.acceptance_radius_m");
  m["flight"]["bank_deg"] = 20;
  expect_refused(m, "vehicle.flight.bank_deg");
}

TEST(FlightKeys, BankGivesTheTurnRadius) {
  UAVPLAN_REQUIRE_DATA();
  const Problem p = Problem::build(scenario_from_json(boulder_with(fixed_wing("early"))),
                                   {.build_lattice = false});
  ASSERT_TRUE(p.scenario().constraints.flight.has_value());
  EXPECT_NEAR(p.scenario().constraints.flight->radius_km * 1e3, kRadiusM, 1e-9);
  EXPECT_NEAR(kRadiusM, 70.65, 0.01);  // the "R = 70.6 m"
  EXPECT_EQ(p.scenario().constraints.flight->altitude, FlightAltitude::early);
}

// ---- A turn the radius cannot fly within its legs. ----

TEST(FlightCorners, TooSharpForItsLegsIsInfeasibleNamingTheCorner) {
  UAVPLAN_REQUIRE_DATA();
  json v = fixed_wing("linear");
  v["flight"].erase("bank_deg");
  v["flight"]["turn_radius_m"] = 20000;  // d = 20 km tan(turn / 2): longer than any leg here
  const Problem p = Problem::build(scenario_from_json(boulder_with(v)), {.build_lattice = false});
  const Vec3 s = p.start(), t = p.target();
  const Vec3 mid{0.5 * (s.x + t.x), 0.5 * (s.y + t.y) + 0.4, std::max(s.z, t.z) + 0.3};
  const Evaluation e = evaluate(p, {s, mid, t});
  EXPECT_FALSE(e.feasible);
  EXPECT_TRUE(e.flight_checked);
  bool named = false;
  for (const Violation& viol : e.violations) {
    if (viol.kind != ConstraintKind::corner) continue;
    named = true;
    EXPECT_EQ(viol.index, 1);
    EXPECT_NE(viol.message.find("corner at node 1"), std::string::npos) << viol.message;
    EXPECT_NE(viol.message.find("radius 20000 m"), std::string::npos) << viol.message;
    EXPECT_NE(viol.message.find("cannot fly this turn"), std::string::npos) << viol.message;
  }
  EXPECT_TRUE(named);
  EXPECT_STREQ(to_string(ConstraintKind::corner), "corner");
  // The lattice takes no such corner either: whatever the planner returns, the evaluator accepts.
  const Problem lattice = Problem::build(scenario_from_json(boulder_with(v)));
  const PlanResult r = make_planner("astar")->plan(lattice, PlanRequest{});
  if (r.status == PlanStatus::solved) {
    EXPECT_TRUE(r.evaluation.feasible);
  }
}

// The lattice's conservative corner figures: per row, the largest d of a turn it allows there,
// never more than R tan(theta_1 / 2) and never more than half a leg.
TEST(FlightCorners, LatticeCornerDistancesBoundEveryAllowedTurn) {
  UAVPLAN_REQUIRE_DATA();
  const Problem p = Problem::build(scenario_from_json(boulder_with(fixed_wing("linear"))));
  const Lattice& lat = p.lattice_geometry();
  const double theta = p.scenario().constraints.max_turn_deg * kDeg;
  double largest = 0.0;
  for (int k = 1; k + 1 < lat.planes(); ++k) {
    for (int row = lat.row_min(); row <= lat.row_max(); ++row) {
      const double d = lat.corner_distance_km(k, row);
      EXPECT_LE(d, kRadiusM * 1e-3 * std::tan(0.5 * theta) + 1e-12);
      largest = std::max(largest, d);
    }
  }
  EXPECT_GT(largest, 0.0);
  EXPECT_EQ(lat.corner_distance_km(0, lat.row(0, 0)), 0.0);
}

// ---- The independent check of the flown path. ----

struct FlownCheck {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  long samples = 0, below = 0;
  int corners = 0;
};

// A point of the path in local east/north metres around a waypoint, back to lon/lat (the inverse
// of geo_test::east_north_m's radii at the waypoint's latitude).
LonLatAlt offset(const LonLatAlt& o, double e, double n) {
  const double ra = 6378137.0, e2 = 6.69437999014e-3;
  const double phi = o.lat * kDeg, s2 = std::sin(phi) * std::sin(phi);
  const double m = ra * (1 - e2) / std::pow(1 - e2 * s2, 1.5), nn = ra / std::sqrt(1 - e2 * s2);
  return {o.lon + e / (nn * std::cos(phi)) / kDeg, o.lat + n / m / kDeg, o.alt};
}

// The flown path of waypoints wp: legs shortened by the corner distances d_i = R tan(turn / 2),
// joined by circular arcs of radius R tangent to both legs (centre R from the incoming leg's
// tangent point, on the inside of the turn). Every 1 m horizontally the ground is read and the
// altitude taken as documented for "early": on a leg the lower of its end altitudes, on an arc the
// lowest of the corner's three waypoints.
FlownCheck check_flown(const std::vector<LonLatAlt>& wp, double radius_m, double clearance_m,
                       const IndependentDem& dem) {
  FlownCheck out;
  const std::size_t n = wp.size();
  std::vector<double> d(n, 0.0);
  auto sample = [&](const LonLatAlt& p, double alt) {
    const double ground = dem.ground_m(p.lon, p.lat);
    if (std::isnan(ground)) return;
    ++out.samples;
    out.min_clearance_m = std::min(out.min_clearance_m, alt - ground);
    if (alt - ground < clearance_m - 1e-3) ++out.below;
  };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    double e1, n1, e2, n2;  // incoming leg (prev -> cur) and outgoing (cur -> next), metres
    geo_test::east_north_m(wp[i - 1], wp[i], e1, n1);
    geo_test::east_north_m(wp[i], wp[i + 1], e2, n2);
    const double l1 = std::hypot(e1, n1), l2 = std::hypot(e2, n2);
    const double ux = e1 / l1, uy = n1 / l1, vx = e2 / l2, vy = n2 / l2;
    const double cross = ux * vy - uy * vx, dot = ux * vx + uy * vy;
    const double turn = std::atan2(std::abs(cross), dot);
    d[i] = radius_m * std::tan(0.5 * turn);
    if (turn < 1e-9) continue;
    ++out.corners;
    // Tangent points and centre, relative to the corner waypoint.
    const double pin_e = -ux * d[i], pin_n = -uy * d[i];
    const double side = cross > 0 ? 1.0 : -1.0;  // left turn: centre to the left of the leg
    const double ce = pin_e - side * uy * radius_m, cn = pin_n + side * ux * radius_m;
    const double a0 = std::atan2(pin_n - cn, pin_e - ce);
    const double arc_m = radius_m * turn;
    const int steps = std::max(1, static_cast<int>(std::ceil(arc_m)));
    const double alt = std::min({wp[i - 1].alt, wp[i].alt, wp[i + 1].alt});
    for (int k = 0; k <= steps; ++k) {
      const double a = a0 + side * turn * k / steps;
      sample(offset(wp[i], ce + radius_m * std::cos(a), cn + radius_m * std::sin(a)), alt);
    }
  }
  for (std::size_t i = 0; i + 1 < n; ++i) {
    double e, nn;
    geo_test::east_north_m(wp[i], wp[i + 1], e, nn);
    const double len = std::hypot(e, nn);
    const double from = d[i], to = len - d[i + 1];
    EXPECT_LE(from, to + 1e-6) << "leg " << i << ": the arcs overlap";
    const double alt = std::min(wp[i].alt, wp[i + 1].alt);
    const int steps = std::max(1, static_cast<int>(std::ceil((to - from) / 1.0)));
    for (int k = 0; k <= steps; ++k) {
      const double s = from + (to - from) * k / steps;
      sample(offset(wp[i], e * s / len, nn * s / len), alt);
    }
  }
  return out;
}

std::vector<LonLatAlt> waypoints(const Problem& problem, const PlanResult& r) {
  const json result = result_to_json(problem, r);
  const IndependentFrame frame(result["geo"]["frame"]);
  std::vector<LonLatAlt> wp;
  for (const Vec3& p : r.nodes) {
    LonLatAlt q;
    frame.to_lonlat(p.x, p.y, q.lon, q.lat);
    q.alt = p.z * 1e3;
    wp.push_back(q);
  }
  return wp;
}

// A plan of the scenario, its waypoints and the flown check with the fixed wing's radius.
FlownCheck plan_and_fly(const json& j, const IndependentDem& dem, PlanResult& r) {
  const Problem problem = Problem::build(scenario_from_json(j));
  r = make_planner("astar")->plan(problem, PlanRequest{});
  EXPECT_EQ(r.status, PlanStatus::solved) << r.message;
  if (r.status != PlanStatus::solved) return {};
  return check_flown(waypoints(problem, r), kRadiusM, j["constraints"]["clearance_m"].get<double>(),
                     dem);
}

class FlownPath : public ::testing::TestWithParam<Case> {};

// The "done when" of the flight model: planned with it (the default planner), the path as the
// fixed wing flies it clears the source DEM everywhere.
TEST_P(FlownPath, FixedWingArcsClearTheSourceDem) {
  UAVPLAN_REQUIRE_DATA();
  const Case& c = GetParam();
  json j = geo_test::case_scenario(c);
  const double clearance_m = j["constraints"]["clearance_m"].get<double>();
  const IndependentDem dem(geo_test::data_file(c.file));
  j["vehicle"] = fixed_wing("early");
  const Problem problem = Problem::build(scenario_from_json(j));
  const PlanResult r = make_planner("astar")->plan(problem, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  const FlownCheck f = check_flown(waypoints(problem, r), kRadiusM, clearance_m, dem);
  ASSERT_TRUE(r.evaluation.feasible);
  EXPECT_TRUE(r.evaluation.flight_checked);
  EXPECT_EQ(r.evaluation.corners_checked, static_cast<long>(r.nodes.size()) - 2);
  EXPECT_GT(f.samples, 100);
  EXPECT_EQ(f.below, 0) << c.label << ": flown min clearance " << f.min_clearance_m << " m";
  EXPECT_GE(f.min_clearance_m, clearance_m - 1e-3) << c.label;
  // The evaluator's source check follows the same flown path (arcs included), so its lowest
  // sample is the reader's, up to their sampling steps.
  EXPECT_NEAR(r.evaluation.source_min_clearance_km * 1e3, f.min_clearance_m, 0.05) << c.label;
  // The mission carries each interior corner's d = R tan(turn / 2) (rounded down to the cm) as
  // waypoint param 2, and eval of it, with the model, passes.
  uavplan_test::TempDir dir("flight_fw");
  for (const auto& [format, read_as, ext] :
       {std::tuple{MissionFormat::qgc, TrackFormat::qgc, "m.plan"},
        std::tuple{MissionFormat::wpl, TrackFormat::wpl, "m.waypoints"}}) {
    const std::string file = dir.file(ext);
    export_mission(result_to_json(problem, r), "result.json", format, file, {});
    const Evaluation back =
        evaluate(problem, mission_to_local(problem, read_mission(file, read_as)));
    EXPECT_TRUE(back.feasible) << c.label << " " << ext;
  }
  json qgc;
  std::ifstream(dir.file("m.plan")) >> qgc;
  const std::vector<LonLatAlt> wp = waypoints(problem, r);
  std::size_t i = 0;
  for (const json& item : qgc["mission"]["items"]) {
    if (item["command"] != 16) continue;
    double want = 0.0;
    if (i > 0 && i + 1 < wp.size()) {
      double e1, n1, e2, n2;
      geo_test::east_north_m(wp[i - 1], wp[i], e1, n1);
      geo_test::east_north_m(wp[i], wp[i + 1], e2, n2);
      const double turn = std::atan2(std::abs(e1 * n2 - n1 * e2), e1 * e2 + n1 * n2);
      want = kRadiusM * std::tan(0.5 * turn);
    }
    EXPECT_NEAR(item["params"][1].get<double>(), want, 0.011) << c.label << " waypoint " << i;
    EXPECT_LE(item["params"][1].get<double>(), want + 1e-3) << c.label << " waypoint " << i;
    ++i;
  }
  EXPECT_EQ(i, wp.size());
  std::cout << c.label << " with vehicle.flight: flown min clearance " << f.min_clearance_m
            << " m over " << f.samples << " samples, " << f.corners << " corners\n";
}

// The same check can fail: the Boulder plan made without the flight model, flown by the same
// fixed wing with the same altitude rule, goes below clearance (measured: -2.2 m at worst, i.e.
// below the ground itself, where a climbing leg is flown at its lower end altitude).
TEST(FlownPathCheck, FlagsThePlanMadeWithoutTheFlightModel) {
  UAVPLAN_REQUIRE_DATA();
  const Case& c = geo_test::kCases[4];
  const IndependentDem dem(geo_test::data_file(c.file));
  PlanResult r;
  const FlownCheck f = plan_and_fly(geo_test::case_scenario(c), dem, r);
  ASSERT_EQ(r.status, PlanStatus::solved);
  ASSERT_TRUE(r.evaluation.feasible);  // the polyline itself is clear
  EXPECT_GT(f.corners, 0);
  EXPECT_GT(f.below, 0) << "flown min clearance " << f.min_clearance_m << " m";
}

// Every lattice planner enforces the corner rule through the same turn and edge checks: DP and A*
// find the same optimum, and no planner returns a trajectory the evaluator rejects.
TEST(FlightCorners, EveryLatticePlannerReturnsCertifiedCorners) {
  UAVPLAN_REQUIRE_DATA();
  const Problem p = Problem::build(scenario_from_json(boulder_with(fixed_wing("linear"))));
  PlanRequest req;
  req.seed = 3;
  const PlanResult astar = make_planner("astar")->plan(p, req);
  const PlanResult dp = make_planner("dp")->plan(p, req);
  ASSERT_EQ(astar.status, PlanStatus::solved) << astar.message;
  ASSERT_EQ(dp.status, PlanStatus::solved) << dp.message;
  EXPECT_NEAR(astar.evaluation.cost, dp.evaluation.cost, 1e-9);
  for (const char* name : {"astar", "dp", "ga", "dpga"}) {
    json options = json::object();
    if (std::string(name) == "dpga") options["q"] = std::min(4, p.n() - 1);
    const PlanResult r = make_planner(name, options)->plan(p, req);
    if (r.status != PlanStatus::solved) continue;  // GA may miss; it must not return bad corners
    EXPECT_TRUE(r.evaluation.feasible) << name;
    EXPECT_TRUE(evaluate(p, r.nodes).feasible) << name;
    EXPECT_EQ(r.evaluation.corners_checked, static_cast<long>(r.nodes.size()) - 2) << name;
  }
}

// ---- A multirotor's acceptance radius. ----

// Boulder with a multirotor that takes each waypoint within 5 m: the planned corners are judged,
// the QGC plan carries the radius as MAV_CMD_NAV_WAYPOINT param 2, eval of it passes, a larger
// radius in the file is refused naming the waypoint, and an independent check of every corner's
// disk (1 m grid, radius 5 m, at the corner's lowest altitude: linear, min(z(p_in), z(p_out)))
// finds the ground at least the clearance below.
TEST(FlightMultirotor, AcceptanceRadiusCornersAreCertifiedAndExported) {
  UAVPLAN_REQUIRE_DATA();
  const Case& c = geo_test::kCases[4];
  json j = geo_test::case_scenario(c);
  const double clearance_m = j["constraints"]["clearance_m"].get<double>();
  j["vehicle"] = {{"type", "multirotor"},
                  {"cruise_speed_mps", 8},
                  {"takeoff", false},
                  {"flight", {{"acceptance_radius_m", 5}, {"altitude", "linear"}}}};
  const Problem problem = Problem::build(scenario_from_json(j));
  const PlanResult r = make_planner("astar")->plan(problem, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  ASSERT_TRUE(r.evaluation.feasible);
  EXPECT_EQ(r.evaluation.corners_checked, static_cast<long>(r.nodes.size()) - 2);
  EXPECT_NEAR(r.evaluation.corner_max_distance_km, 0.005, 1e-12);
  EXPECT_NE(r.evaluation.flight_assumption.find("acceptance radius 5 m"), std::string::npos);

  uavplan_test::TempDir dir("flight_mr");
  const std::string plan = dir.file("m.plan");
  export_mission(result_to_json(problem, r), "result.json", MissionFormat::qgc, plan, {});
  json qgc;
  std::ifstream(plan) >> qgc;
  int waypoints_with_radius = 0;
  for (const json& item : qgc["mission"]["items"]) {
    if (item["command"] == 16) {
      EXPECT_EQ(item["params"][1].get<double>(), 5.0);
      ++waypoints_with_radius;
    }
  }
  EXPECT_EQ(waypoints_with_radius, static_cast<int>(r.nodes.size()));
  const Evaluation back =
      evaluate(problem, mission_to_local(problem, read_mission(plan, TrackFormat::qgc)));
  EXPECT_TRUE(back.feasible);
  EXPECT_TRUE(back.flight_checked);
  // A radius larger than the model's: the autopilot would leave the leg before the certified
  // corner.
  for (json& item : qgc["mission"]["items"]) {
    if (item["command"] == 16) item["params"][1] = 6.0;
  }
  const std::string wider = dir.file("wider.plan");
  std::ofstream(wider) << qgc.dump(1);
  try {
    mission_to_local(problem, read_mission(wider, TrackFormat::qgc));
    ADD_FAILURE() << "a 6 m acceptance radius was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), wider);
    EXPECT_NE(e.value().find("param 2 (acceptance radius) 6"), std::string::npos) << e.what();
    EXPECT_NE(e.rule().find("exceeds the corner distance 5 m"), std::string::npos) << e.what();
  }

  const IndependentDem dem(geo_test::data_file(c.file));
  const std::vector<LonLatAlt> wp = waypoints(problem, r);
  double worst = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i + 1 < wp.size(); ++i) {
    double e1, n1, e2, n2;
    geo_test::east_north_m(wp[i - 1], wp[i], e1, n1);
    geo_test::east_north_m(wp[i], wp[i + 1], e2, n2);
    const double z_in = wp[i].alt + (wp[i - 1].alt - wp[i].alt) * 5.0 / std::hypot(e1, n1);
    const double z_out = wp[i].alt + (wp[i + 1].alt - wp[i].alt) * 5.0 / std::hypot(e2, n2);
    const double alt = std::min(z_in, z_out);
    for (int dx = -5; dx <= 5; ++dx) {
      for (int dy = -5; dy <= 5; ++dy) {
        if (dx * dx + dy * dy > 25) continue;
        const LonLatAlt p = offset(wp[i], dx, dy);
        const double ground = dem.ground_m(p.lon, p.lat);
        if (std::isnan(ground)) continue;
        worst = std::min(worst, alt - ground);
      }
    }
  }
  EXPECT_GE(worst, clearance_m - 1e-3);
}

INSTANTIATE_TEST_SUITE_P(RealData, FlownPath, ::testing::ValuesIn(geo_test::kCases),
                         [](const auto& info) { return std::string(info.param.label); });

}  // namespace
