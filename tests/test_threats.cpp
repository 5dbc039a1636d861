// No-fly cylinders and the separate dive limit. The segment-circle test is exact (checked
// against dense sampling); a cylinder placed on the unconstrained DP optimum forces a detour that
// no densely sampled point of the new path enters, and the evaluator flags the old path; a dive
// limit below the climb limit changes the optimum and is reported as max_dive. The command line
// exits 1 with the per-constraint diagnosis for a too-low airspace over real terrain and 2 for
// bad raster files, naming the file.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;
using nlohmann::json;

bool inside(const NoFlyCylinder& c, double x, double y, double z) {
  return std::hypot(x - c.x_km, y - c.y_km) < c.radius_km && z > c.floor_km && z < c.ceiling_km;
}

// Dense sampling: true when some point of a -> b lies inside the cylinder.
bool sampled_hit(const Vec3& a, const Vec3& b, const NoFlyCylinder& c, int samples) {
  for (int s = 0; s <= samples; ++s) {
    const double t = static_cast<double>(s) / samples;
    if (inside(c, a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t, a.z + (b.z - a.z) * t)) return true;
  }
  return false;
}

TEST(Cylinder, ExactTestAgreesWithDenseSampling) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0), zz(0.0, 3.0);
  NoFlyCylinder c;
  c.radius_km = 1.0;
  c.floor_km = 1.0;
  c.ceiling_km = 2.0;
  int hits = 0;
  for (int i = 0; i < 20000; ++i) {
    const Vec3 a{u(rng), u(rng), zz(rng)}, b{u(rng), u(rng), zz(rng)};
    const bool exact = segment_hits_cylinder(a, b, c);
    // Sampling can only miss a hit (a grazing chord), never invent one.
    if (sampled_hit(a, b, c, 4000)) {
      EXPECT_TRUE(exact);
    }
    hits += exact;
  }
  EXPECT_GT(hits, 1000);
  // Tangent and endpoint-on-circle cases do not enter the open disc.
  EXPECT_FALSE(segment_hits_cylinder({-2, 1, 1.5}, {2, 1, 1.5}, c));
  EXPECT_FALSE(segment_hits_cylinder({1, 0, 1.5}, {3, 0, 1.5}, c));
  // Passing above the ceiling or below the floor is allowed; crossing the band is not.
  EXPECT_FALSE(segment_hits_cylinder({-2, 0, 2.5}, {2, 0, 2.5}, c));
  EXPECT_FALSE(segment_hits_cylinder({-2, 0, 0.5}, {2, 0, 0.5}, c));
  EXPECT_TRUE(segment_hits_cylinder({-2, 0, 0.5}, {2, 0, 2.5}, c));
  EXPECT_TRUE(segment_hits_cylinder({0, 0, 1.5}, {0, 0, 1.6}, c));  // vertical, inside
}

TEST(Cylinder, OnTheOptimumForcesADetour) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const Problem free = Problem::build(s);
  const PlanResult r0 = make_planner("dp")->plan(free, PlanRequest{});
  ASSERT_EQ(r0.status, PlanStatus::solved);
  // A 4 km cylinder, unlimited in altitude, on an interior node of the optimum.
  const Vec3 mid = r0.nodes[r0.nodes.size() / 2];
  NoFlyCylinder c;
  c.x_km = mid.x;
  c.y_km = mid.y;
  c.radius_km = 4.0;
  s.threats.no_fly_cylinders = {c};
  const Problem blocked = Problem::build(s);
  const Evaluation old = evaluate(blocked, r0.nodes);
  EXPECT_FALSE(old.feasible);
  bool flagged = false;
  for (const Violation& v : old.violations) flagged = flagged || v.kind == ConstraintKind::no_fly;
  EXPECT_TRUE(flagged);
  const PlanResult r1 = make_planner("dp")->plan(blocked, PlanRequest{});
  ASSERT_EQ(r1.status, PlanStatus::solved) << r1.message;
  EXPECT_TRUE(r1.evaluation.feasible);
  EXPECT_GT(r1.cost(), r0.cost());
  for (std::size_t i = 0; i + 1 < r1.nodes.size(); ++i) {
    EXPECT_FALSE(sampled_hit(r1.nodes[i], r1.nodes[i + 1], c, 20000)) << "segment " << i;
  }
  // DPGA reads the same lattice tables, so it respects the cylinder too.
  const PlanResult r2 = make_planner("dpga")->plan(blocked, PlanRequest{});
  if (r2.status == PlanStatus::solved) {
    for (std::size_t i = 0; i + 1 < r2.nodes.size(); ++i) {
      EXPECT_FALSE(sampled_hit(r2.nodes[i], r2.nodes[i + 1], c, 20000)) << "segment " << i;
    }
  }
}

TEST(DiveLimit, SeparateFromClimbAndReported) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const PlanResult equal = make_planner("dp")->plan(Problem::build(s), PlanRequest{});
  ASSERT_EQ(equal.status, PlanStatus::solved);
  double steepest_dive = 0.0;
  for (std::size_t i = 0; i + 1 < equal.nodes.size(); ++i) {
    const Vec3 &a = equal.nodes[i], &b = equal.nodes[i + 1];
    if (b.z < a.z) steepest_dive = std::max(steepest_dive, rad_to_deg(climb_angle_rad(a, b)));
  }
  ASSERT_GT(steepest_dive, 1.0);
  s.constraints.max_dive_deg = steepest_dive * 0.5;
  const Problem p = Problem::build(s);
  const Evaluation ev = evaluate(p, equal.nodes);
  bool dive = false;
  for (const Violation& v : ev.violations) dive = dive || v.kind == ConstraintKind::max_dive;
  EXPECT_TRUE(dive);
  const PlanResult r = make_planner("dp")->plan(p, PlanRequest{});
  if (r.status == PlanStatus::solved) {
    EXPECT_TRUE(r.evaluation.feasible);
    EXPECT_GE(r.cost(), equal.cost());
  }
  // Equal limits given explicitly are the paper's single theta_2: same optimum.
  s.constraints.max_dive_deg = s.constraints.max_climb_deg;
  const PlanResult same = make_planner("dp")->plan(Problem::build(s), PlanRequest{});
  EXPECT_EQ(same.cost(), equal.cost());
}

int cli(const uavplan_test::TempDir& dir, const std::string& args, std::string& err) {
  const std::string e = dir.file("err.txt");
  const int status =
      std::system((std::string(UAVPLAN_CLI) + " " + args + " >/dev/null 2>" + e).c_str());
  std::ifstream in(e);
  std::stringstream ss;
  ss << in.rdbuf();
  err = ss.str();
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(GeoCli, InfeasibleExitsOneAndBadFilesExitTwo) {
  UAVPLAN_REQUIRE_DATA();
  uavplan_test::TempDir dir("geo_cli");
  // A ceiling of 2850 m AMSL across a 3000 m ridge: some plane lies wholly below the terrain.
  json j = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53, 40.17,
                                  -105.48, 40.17, 2850);
  std::ofstream(dir.file("low.json")) << j.dump();
  std::string err;
  EXPECT_EQ(cli(dir, "plan --quiet --threads 1 --scenario " + dir.file("low.json"), err), 1);
  EXPECT_NE(err.find("no feasible trajectory: plane"), std::string::npos) << err;
  EXPECT_NE(err.find("terrain (below terrain + clearance"), std::string::npos) << err;
  EXPECT_NE(err.find("constraints.z_max_m >= "), std::string::npos) << err;

  const std::string missing = dir.file("missing.hgt");
  j["terrain"]["path"] = missing;
  std::ofstream(dir.file("missing.json")) << j.dump();
  EXPECT_EQ(cli(dir, "plan --quiet --scenario " + dir.file("missing.json"), err), 2);
  EXPECT_NE(err.find(missing), std::string::npos) << err;

  const std::string text = dir.file("notraster.asc");
  uavplan_test::write_text(text, "ncols 3\nthis is not a grid\n");
  j["terrain"]["path"] = text;
  std::ofstream(dir.file("text.json")) << j.dump();
  EXPECT_EQ(cli(dir, "plan --quiet --scenario " + dir.file("text.json"), err), 2);
  EXPECT_NE(err.find(text), std::string::npos) << err;

  // A no-data cell in the region (an ASCII grid, geographic by the no-.prj rule).
  const std::string holes = dir.file("holes.asc");
  uavplan_test::write_text(holes, geo_test::grid_with_one_hole());
  json h = geo_test::geo_scenario(holes, 10.005, 45.02, 10.035, 45.02, 800);
  h["frame"]["corridor_half_width_m"] = 300;
  std::ofstream(dir.file("nodata.json")) << h.dump();
  EXPECT_EQ(cli(dir, "plan --quiet --scenario " + dir.file("nodata.json"), err), 2);
  EXPECT_NE(err.find(holes), std::string::npos) << err;
  EXPECT_NE(err.find("no-data"), std::string::npos) << err;
}

}  // namespace
