// The best-first planner (astar) against the full DP, which reads the complete edge tables: the
// same optimum to 1e-9 and, where the optimum is unique, the same trajectory, on the paper preset
// at n = 10 and 20, on the scaling study's sweep (a) at r = 2 and 4, on two real elevation
// models, with a binding turn limit, with no-fly cylinders, a separate dive limit, certified
// edges and without pruning; a problem built without edge tables gives the same result; and an
// impossible scenario is "no feasible trajectory" with the DP's own report. (The tiny
// brute-force configurations are in test_dp.cpp, run through both planners.)
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "geo_test_util.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/astar_planner.hpp"
#include "uavplan/planners/dp_planner.hpp"

namespace {

using namespace uavplan;

ProblemOptions without_tables() {
  ProblemOptions o;
  o.lattice_tables = false;
  return o;
}

// Runs both planners; astar on a problem built without edge tables (as `plan` does) and, when
// `also_tabled`, on the DP's own problem too.
void expect_same_optimum(const Scenario& s, ProblemOptions tabled = {}, bool also_tabled = true) {
  const Problem with = Problem::build(s, tabled);
  ProblemOptions lazy_options = tabled;
  lazy_options.lattice_tables = false;
  const Problem lazy = Problem::build(s, lazy_options);
  const PlanResult dp = DpPlanner().plan(with, {});
  const PlanResult a = AstarPlanner().plan(lazy, {});
  ASSERT_EQ(dp.status, PlanStatus::solved) << dp.message;
  ASSERT_EQ(a.status, PlanStatus::solved) << a.message;
  EXPECT_NEAR(a.cost(), dp.cost(), 1e-9);
  EXPECT_TRUE(a.evaluation.feasible);
  EXPECT_NEAR(a.evaluation.cost, dp.evaluation.cost, 1e-9);
  ASSERT_EQ(a.nodes.size(), dp.nodes.size());
  // Up to ties: a different trajectory must cost the same (checked above) and be feasible.
  bool same = true;
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    same = same && a.nodes[i].y == dp.nodes[i].y && a.nodes[i].z == dp.nodes[i].z;
  }
  if (!same) {
    EXPECT_TRUE(evaluate(lazy, a.nodes).feasible);
  }
  // It decided fewer edges than the table holds, and no more terrain samples than the table
  // build took.
  const long checks = a.details.at("edge_checks").get<long>();
  EXPECT_GT(checks, 0);
  EXPECT_LT(checks, with.lattice().stats().edges);
  EXPECT_EQ(a.details.at("candidate_edges").get<long>(), with.lattice().stats().edges);
  EXPECT_LE(a.details.at("terrain_samples").get<long>(), with.lattice().stats().terrain_samples);
  if (also_tabled) {
    const PlanResult b = AstarPlanner().plan(with, {});
    EXPECT_EQ(b.cost(), a.cost());
    EXPECT_EQ(b.evaluations, a.evaluations);
  }
}

Scenario paper_n(int n) {
  Scenario s = Scenario::paper();
  s.lattice.n = n;
  return s;
}

TEST(Astar, PaperPresetN20) { expect_same_optimum(Scenario::paper()); }
TEST(Astar, PaperPresetN10) { expect_same_optimum(paper_n(10)); }

TEST(Astar, ScalingSweepAR2) { expect_same_optimum(scaling_scenario(Scenario::paper(), "a", 2)); }

TEST(Astar, ScalingSweepAR4) {
  expect_same_optimum(scaling_scenario(Scenario::paper(), "a", 4), {}, false);
}

TEST(Astar, BindingTurnLimit) {
  // 30 deg instead of 50: the DP optimum rises (460.04 -> 472.54), so the limit binds.
  Scenario s = paper_n(10);
  s.constraints.max_turn_deg = 30.0;
  const double free_cost = DpPlanner().plan(Problem::build(paper_n(10)), {}).cost();
  const double tight_cost = DpPlanner().plan(Problem::build(s), {}).cost();
  ASSERT_GT(tight_cost, free_cost + 1e-6);
  expect_same_optimum(s);
}

TEST(Astar, CylindersDiveLimitCertifiedEdgesNoPruning) {
  Scenario s = paper_n(10);
  s.threats.no_fly_cylinders.push_back({45.0, 45.0, 8.0, 0.0, 10.0});
  s.constraints.max_dive_deg = 10.0;
  expect_same_optimum(s);
  ProblemOptions certified;
  certified.certified_edges = true;
  expect_same_optimum(s, certified);
  ProblemOptions unpruned;
  unpruned.prune_unreachable = false;
  expect_same_optimum(s, unpruned);
}

TEST(Astar, ImpossibleScenarioGivesTheDpReport) {
  // A 6.5 km wall across the map at x = 50, above z_max = 6.
  Scenario s = paper_n(10);
  s.threats.gaussian_peaks.push_back({6.5, 50.0, 50.0, 2.0, 1000.0});
  const PlanResult dp = DpPlanner().plan(Problem::build(s), {});
  const PlanResult a = AstarPlanner().plan(Problem::build(s, without_tables()), {});
  EXPECT_EQ(a.status, PlanStatus::infeasible);
  EXPECT_TRUE(a.nodes.empty());
  EXPECT_EQ(a.message.rfind("no feasible trajectory", 0), 0u) << a.message;
  EXPECT_EQ(a.message, dp.message);
}

TEST(Astar, TargetOutOfReachOfTheMovesSaysSo) {
  Scenario s = paper_n(10);
  s.lattice.lambda_y = 0.1;
  const PlanResult a = AstarPlanner().plan(Problem::build(s, without_tables()), {});
  EXPECT_EQ(a.status, PlanStatus::infeasible);
  EXPECT_NE(a.message.find("T cannot be reached from S within the perturbation limits"),
            std::string::npos)
      << a.message;
}

TEST(Astar, DpRefusesAProblemWithoutTables) {
  const Problem p = Problem::build(paper_n(10), without_tables());
  EXPECT_THROW(DpPlanner().plan(p, {}), std::logic_error);
  // The stats say so, and still give the candidate edges.
  EXPECT_FALSE(p.lattice_geometry().stats().tables);
  EXPECT_EQ(p.lattice_geometry().stats().edges,
            Problem::build(paper_n(10)).lattice().stats().edges);
  EXPECT_EQ(p.lattice_geometry().stats().feasible_edges, 0);
  EXPECT_FALSE(AstarPlanner().needs_lattice_tables());
  EXPECT_TRUE(DpPlanner().needs_lattice_tables());
}

TEST(Astar, MemoryEstimateCoversTheStatesOfTheLattice) {
  const Problem p = Problem::build(paper_n(20), without_tables());
  const Lattice& lat = p.lattice_geometry();
  const std::size_t bytes =
      astar_memory_bytes(p.n(), lat.row_max() - lat.row_min() + 1, lat.level_max() + 1, lat.l_y());
  const PlanResult a = AstarPlanner().plan(p, {});
  // Per allocated state at least its cost (8 bytes).
  EXPECT_GE(bytes, static_cast<std::size_t>(a.details.at("states_allocated").get<long>()) * 8);
  EXPECT_GE(bytes, static_cast<std::size_t>(a.details.at("states").get<long>()) * 8);
}

// constraints.certified_clearance (the default of geo scenarios) certifies the edges A* relaxes
// exactly as it certifies the DP's tables: the lattice's flag, set by Problem::build.
TEST(Astar, CertifiedClearanceFromTheScenario) {
  Scenario s = paper_n(10);
  s.constraints.certified_clearance = true;
  EXPECT_TRUE(Problem::build(s, without_tables()).lattice_geometry().certified_edges());
  expect_same_optimum(s);
}

// The estimate is checked against the memory limit before the search allocates anything, as
// the DP's tables are (core/budget.hpp).
TEST(Astar, RefusesPastTheMemoryLimitBeforeAllocating) {
  const Problem p = Problem::build(paper_n(20), without_tables());
  PlanRequest request;
  request.max_memory_bytes = 1024;
  try {
    AstarPlanner().plan(p, request);
    ADD_FAILURE() << "planned within 1 KiB";
  } catch (const MemoryLimitError& e) {
    EXPECT_NE(std::string(e.what()).find("astar"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("needs about"), std::string::npos) << e.what();
  }
  request.max_memory_bytes = 0;  // the default limit
  EXPECT_EQ(AstarPlanner().plan(p, request).status, PlanStatus::solved);
}

using geo_test::data_file;

constexpr double kTightTurnDeg = 20.0;

Scenario geo(const std::string& file, double lon_s, double lat_s, double lon_t, double lat_t,
             double z_max_m, const char* nodata, double max_turn_deg = 50.0) {
  geo_test::json j = geo_test::geo_scenario(data_file(file), lon_s, lat_s, lon_t, lat_t, z_max_m);
  j["terrain"]["nodata"] = nodata;
  j["constraints"]["max_turn_deg"] = max_turn_deg;
  return scenario_from_json(j);
}

TEST(AstarGeo, BoulderEsriAscii) {
  UAVPLAN_REQUIRE_DATA();
  expect_same_optimum(geo("srtmgl3_boulder_co.asc", -105.53, 40.12, -105.49, 40.15, 3800, "error"));
}

TEST(AstarGeo, KauaiSrtmWithABindingTurnLimit) {
  UAVPLAN_REQUIRE_DATA();
  const Scenario s = geo("N22W160.hgt", -159.62, 22.03, -159.58, 22.06, 2300, "unknown");
  expect_same_optimum(s);
  const Scenario tight =
      geo("N22W160.hgt", -159.62, 22.03, -159.58, 22.06, 2300, "unknown", kTightTurnDeg);
  const double free_cost = DpPlanner().plan(Problem::build(s), {}).cost();
  const double tight_cost = DpPlanner().plan(Problem::build(tight), {}).cost();
  ASSERT_GT(tight_cost, free_cost + 1e-9) << "the turn limit does not bind";
  expect_same_optimum(tight);
}

}  // namespace
