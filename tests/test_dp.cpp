// Proves that the DP planner is exact over the lattice of docs/problem.md section 4: on tiny
// lattices its cost equals the minimum, over every node sequence the perturbation limits allow, of
// the evaluator's cost. The enumeration below is built from the scenario's numbers alone (plane x,
// rows i * h_y inside the extent, levels j * h_z in [0, z_max], l = max(1, round(lambda dx /
// h_x)), nearest row/level for S and T), never from the Lattice tables, and one configuration
// is chosen so that the turning limit changes the optimum. Also: the DP result re-checks
// feasible at the cost it reports, the paper preset solves at n = 20 and n = 10, an impossible
// scenario is reported infeasible with a reason, and the tables do not depend on the threads.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/planners/astar_planner.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct BruteResult {
  double cost = kInf;
  Trajectory best;
  long paths = 0;
  long feasible = 0;
};

// Every lattice path, from the problem statement's description of the lattice, each judged by
// evaluate().
BruteResult brute_force(const Problem& problem) {
  const Scenario& s = problem.scenario();
  const LatticeSpec& L = s.lattice;
  const Vec3 S = problem.start();
  const Vec3 T = problem.target();
  const int n = L.n ? *L.n : static_cast<int>(std::lround((T.x - S.x) / L.h_x_km)) + 1;
  EXPECT_EQ(problem.n(), n);
  const double dx = (T.x - S.x) / (n - 1);
  const int ly = std::max(1, static_cast<int>(std::lround(L.lambda_y * dx / L.h_x_km)));
  const int lz = std::max(1, static_cast<int>(std::lround(L.lambda_z * dx / L.h_x_km)));
  EXPECT_EQ(problem.l_y(), ly);
  EXPECT_EQ(problem.l_z(), lz);
  const Extent ext = problem.terrain().extent();
  const int row_lo = static_cast<int>(std::ceil(ext.y_min_km / L.h_y_km - 1e-9));
  const int row_hi = static_cast<int>(std::floor(ext.y_max_km / L.h_y_km + 1e-9));
  const int lev_hi = static_cast<int>(std::floor(s.constraints.z_max_km / L.h_z_km + 1e-9));
  const int row_s = static_cast<int>(std::lround(S.y / L.h_y_km));
  const int lev_s = static_cast<int>(std::lround(S.z / L.h_z_km));
  const int row_t = static_cast<int>(std::lround(T.y / L.h_y_km));
  const int lev_t = static_cast<int>(std::lround(T.z / L.h_z_km));

  BruteResult out;
  Trajectory path(n);
  path[0] = S;
  path[n - 1] = T;
  EvaluateOptions opts;
  opts.max_violations = 1;
  std::function<void(int, int, int)> rec = [&](int k, int row, int lev) {
    if (k == n - 1) {
      if (std::abs(row_t - row) > ly || std::abs(lev_t - lev) > lz) return;
      ++out.paths;
      const Evaluation e = evaluate(problem, path, opts);
      if (!e.feasible) return;
      ++out.feasible;
      if (e.cost < out.cost) {
        out.cost = e.cost;
        out.best = path;
      }
      return;
    }
    const double x = S.x + k * dx;
    for (int i = std::max(row_lo, row - ly); i <= std::min(row_hi, row + ly); ++i) {
      for (int j = std::max(0, lev - lz); j <= std::min(lev_hi, lev + lz); ++j) {
        path[k] = Vec3{x, i * L.h_y_km, j * L.h_z_km};
        rec(k + 1, i, j);
      }
    }
  };
  rec(1, row_s, lev_s);
  return out;
}

PlanResult run_dp(const Problem& problem) { return DpPlanner{}.plan(problem, PlanRequest{}); }

struct TinyCase {
  std::string name;
  SineTerrainParams sine;
  std::vector<GaussianPeak> peaks;
  Endpoint start, target;
  std::optional<int> n;
  double h_y, h_z, lambda_y, lambda_z;
  double max_turn, max_climb;
  CostWeights w;
};

// gtest prints a failing parameter with this instead of its bytes.
void PrintTo(const TinyCase& c, std::ostream* os) {
  *os << c.name << " (turn " << c.max_turn << ")";
}

const SineTerrainParams kFlat{0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0};  // z1 = 0
const SineTerrainParams kPaper = SineTerrainParams::paper();
const SineTerrainParams kOther{1.0, 0.5, 0.3, 0.7, 0.4, 0.2, 0.6};

Scenario tiny_scenario(const TinyCase& c) {
  Scenario s = Scenario::paper();
  s.name = c.name;
  s.terrain.kind = TerrainKind::sine;
  s.terrain.sine = c.sine;
  s.terrain.extent = Extent{0.0, 20.0, 0.0, 20.0};
  s.threats.gaussian_peaks = c.peaks;
  s.start = c.start;
  s.target = c.target;
  s.lattice.n = c.n;
  s.lattice.h_x_km = 5.0;
  s.lattice.h_y_km = c.h_y;
  s.lattice.h_z_km = c.h_z;
  s.lattice.lambda_y = c.lambda_y;
  s.lattice.lambda_z = c.lambda_z;
  s.constraints = Constraints{5.0, c.max_turn, c.max_climb, 0.2, 4.0, 0.05};
  s.cost = c.w;
  return s;
}

// A 10 km peak, 2 km wide, on the straight line from S to T: the path must go around it.
TinyCase tall_peak(double max_turn) {
  return {"tall_peak",
          kFlat,
          {{10.0, 10.0, 10.0, 2.0, 2.0}},
          {0.0, 10.0, 0.0},
          {20.0, 10.0, 0.0},
          std::nullopt,
          2.5,
          1.0,
          2.0,
          2.0,
          max_turn,
          50.0,
          {0.2, 0.8}};
}

std::vector<TinyCase> tiny_cases() {
  return {
      tall_peak(179.9),
      tall_peak(30.0),
      {"flat_no_peaks",
       kFlat,
       {},
       {0.0, 10.0, 0.0},
       {20.0, 10.0, 0.0},
       std::nullopt,
       5.0,
       1.0,
       2.0,
       2.0,
       50.0,
       50.0,
       {0.2, 0.8}},
      {"ridge_across",
       kFlat,
       {{2.0, 10.0, 10.0, 2.0, 30.0}},
       {0.0, 10.0, 0.0},
       {20.0, 10.0, 0.0},
       std::nullopt,
       5.0,
       1.0,
       2.0,
       2.0,
       50.0,
       25.0,
       {0.2, 0.8}},
      // Off-grid S and T (nearest row / level for the limits, true coordinates in the cost);
      // n = round(18.5 / 5) + 1 = 5, dx = 4.625 < L_min, so no segment may stay level.
      {"paper_sine_off_grid_n5",
       kPaper,
       {{2.0, 9.0, 8.0, 3.0, 2.0}},
       {0.7, 3.3, 0.0},
       {19.2, 16.1, 0.3},
       std::nullopt,
       2.5,
       1.0,
       2.0,
       2.0,
       50.0,
       50.0,
       {0.2, 0.8}},
      // n = 4 given: dx = 6.17, l_y = round(1.23) = 1, l_z = round(2.47) = 2.
      {"paper_sine_n4_ly1",
       kPaper,
       {{2.0, 9.0, 8.0, 3.0, 2.0}},
       {0.7, 3.3, 0.0},
       {19.2, 11.1, 0.3},
       4,
       5.0,
       1.0,
       1.0,
       2.0,
       50.0,
       50.0,
       {0.2, 0.8}},
      {"paper_sine_n4_free_turn",
       kPaper,
       {{2.5, 10.0, 12.0, 3.0, 3.0}},
       {0.7, 3.3, 0.0},
       {19.2, 16.1, 0.3},
       4,
       5.0,
       1.0,
       2.0,
       2.0,
       179.9,
       50.0,
       {0.5, 0.5}},
      // Other terrain parameters, two peaks, h_z = 0.5, l_y = 2, l_z = 3, start agl 0.5.
      {"other_sine_two_peaks",
       kOther,
       {{2.5, 8.0, 12.0, 3.0, 4.0}, {1.5, 14.0, 6.0, 2.0, 2.0}},
       {1.0, 9.0, 0.5},
       {18.0, 12.0, 0.0},
       4,
       5.0,
       0.5,
       1.5,
       3.0,
       50.0,
       40.0,
       {0.2, 0.8}},
      {"other_sine_climb20",
       kOther,
       {{2.5, 8.0, 12.0, 3.0, 4.0}, {1.5, 14.0, 6.0, 2.0, 2.0}},
       {1.0, 9.0, 0.5},
       {18.0, 12.0, 0.0},
       4,
       5.0,
       0.5,
       1.5,
       3.0,
       50.0,
       20.0,
       {0.3, 0.7}},
  };
}

class DpMatchesBruteForce : public ::testing::TestWithParam<TinyCase> {};

TEST_P(DpMatchesBruteForce, SameOptimumCost) {
  const Problem problem = Problem::build(tiny_scenario(GetParam()));
  const BruteResult brute = brute_force(problem);
  ASSERT_GT(brute.paths, 0);
  ASSERT_GT(brute.feasible, 0) << "test configuration has no feasible path";
  const PlanResult r = run_dp(problem);
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.cost(), brute.cost, 1e-9)
      << brute.paths << " paths, " << brute.feasible << " feasible";
  // The DP path is a lattice path: plane x, a row, a level.
  ASSERT_EQ(static_cast<int>(r.nodes.size()), problem.n());
  const LatticeSpec& L = problem.scenario().lattice;
  for (int k = 1; k + 1 < problem.n(); ++k) {
    EXPECT_NEAR(r.nodes[k].x, problem.plane_x(k), 1e-9) << k;
    const double i = r.nodes[k].y / L.h_y_km, j = r.nodes[k].z / L.h_z_km;
    EXPECT_NEAR(i, std::round(i), 1e-9) << k;
    EXPECT_NEAR(j, std::round(j), 1e-9) << k;
  }
  const Evaluation e = evaluate(problem, r.nodes);
  EXPECT_TRUE(e.feasible);
  EXPECT_NEAR(e.cost, brute.cost, 1e-9);
}

// The best-first planner, on a problem built without edge tables, reaches the same optimum.
TEST_P(DpMatchesBruteForce, AstarSameOptimumCost) {
  ProblemOptions lazy;
  lazy.lattice_tables = false;
  const Problem problem = Problem::build(tiny_scenario(GetParam()), lazy);
  const BruteResult brute = brute_force(problem);
  ASSERT_GT(brute.feasible, 0) << "test configuration has no feasible path";
  const PlanResult r = AstarPlanner().plan(problem, {});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.cost(), brute.cost, 1e-9);
  const Evaluation e = evaluate(problem, r.nodes);
  EXPECT_TRUE(e.feasible);
  EXPECT_NEAR(e.cost, brute.cost, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Tiny, DpMatchesBruteForce, ::testing::ValuesIn(tiny_cases()),
                         [](const auto& info) {
                           return info.param.name + "_turn" +
                                  std::to_string(static_cast<int>(info.param.max_turn));
                         });

TEST(DpTurnConstraint, BindsInTheTallPeakCase) {
  // Proves the tall-peak pair above tests the turning limit: the unconstrained optimum swerves
  // by more than 30 degrees, so the 30-degree optimum is strictly dearer.
  const Problem free_turn = Problem::build(tiny_scenario(tall_peak(179.9)));
  const Problem tight_turn = Problem::build(tiny_scenario(tall_peak(30.0)));
  const BruteResult a = brute_force(free_turn);
  const BruteResult b = brute_force(tight_turn);
  ASSERT_LT(a.cost, kInf);
  ASSERT_LT(b.cost, kInf);
  EXPECT_GT(b.cost, a.cost + 1e-6);
  EXPECT_GT(evaluate(free_turn, a.best).max_turn_deg, 30.0);
  const PlanResult ra = run_dp(free_turn);
  const PlanResult rb = run_dp(tight_turn);
  EXPECT_NEAR(ra.cost(), a.cost, 1e-9);
  EXPECT_NEAR(rb.cost(), b.cost, 1e-9);
  EXPECT_LE(rb.evaluation.max_turn_deg, 30.0 + 1e-9);
}

TEST(DpRaster, RasterTerrainMatchesBruteForce) {
  // Terrain from a file: 5 x 5 cells of 5 km, centres at 0, 5, .., 20, a hill in the middle.
  uavplan_test::TempDir dir("dp_raster");
  const std::string path = dir.file("hill.asc");
  uavplan_test::write_text(path,
                           "ncols 5\nnrows 5\nxllcorner -2.5\nyllcorner -2.5\ncellsize 5\n"
                           "NODATA_value -9999\n"
                           "0.2 0.4 0.6 0.4 0.2\n"
                           "0.4 1.5 2.0 1.2 0.4\n"
                           "0.6 2.2 3.5 2.1 0.6\n"
                           "0.4 1.1 1.8 1.0 0.4\n"
                           "0.2 0.3 0.5 0.3 0.2\n");
  Scenario s = tiny_scenario({"raster_hill",
                              kFlat,
                              {},
                              {0.0, 10.0, 0.0},
                              {20.0, 10.0, 0.0},
                              std::nullopt,
                              5.0,
                              1.0,
                              2.0,
                              2.0,
                              50.0,
                              50.0,
                              {0.2, 0.8}});
  s.terrain.kind = TerrainKind::raster;
  s.terrain.raster_path = path;
  s.terrain.raster = RasterOptions{1.0, 1.0};
  const Problem problem = Problem::build(s);
  const BruteResult brute = brute_force(problem);
  ASSERT_GT(brute.feasible, 0);
  const PlanResult r = run_dp(problem);
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.cost(), brute.cost, 1e-9);
}

// ---------------------------------------------------------------------------------------------

void expect_consistent(const Problem& problem, const PlanResult& r) {
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_EQ(r.planner, "dp");
  ASSERT_EQ(static_cast<int>(r.nodes.size()), problem.n());
  const Evaluation e = evaluate(problem, r.nodes);
  ASSERT_TRUE(e.feasible);
  EXPECT_TRUE(r.evaluation.feasible);
  EXPECT_NEAR(e.cost, r.cost(), 1e-9);
  EXPECT_NEAR(r.evaluation.cost, r.cost(), 1e-9);
  EXPECT_NEAR(r.nodes.front().z, problem.start().z, 1e-12);
  EXPECT_NEAR(r.nodes.back().z, problem.target().z, 1e-12);
}

const Problem& paper_problem() {
  static const Problem p = Problem::build(Scenario::paper());
  return p;
}

TEST(DpPaper, N20SolvesFeasibly) {
  const Problem& p = paper_problem();
  ASSERT_EQ(p.n(), 20);
  const PlanResult r = run_dp(p);
  expect_consistent(p, r);
  EXPECT_LE(r.evaluation.max_turn_deg, 50.0 + 1e-9);
  EXPECT_LE(r.evaluation.max_climb_deg, 50.0 + 1e-9);
  EXPECT_GE(r.evaluation.min_clearance_km, 0.2 - 1e-9);
}

TEST(DpPaper, N10SolvesFeasibly) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const Problem p = Problem::build(s);
  ASSERT_EQ(p.l_y(), 4);
  const PlanResult r = run_dp(p);
  expect_consistent(p, r);
}

TEST(DpPaper, RegistryBuildsTheSamePlanner) {
  const auto planner = make_planner("dp");
  ASSERT_NE(planner, nullptr);
  EXPECT_EQ(planner->name(), "dp");
  const PlanResult a = planner->plan(paper_problem(), PlanRequest{});
  const PlanResult b = run_dp(paper_problem());
  EXPECT_EQ(a.cost(), b.cost());
}

TEST(DpPaper, LatticeTablesDoNotDependOnThreads) {
  const Problem& p1 = paper_problem();
  const Problem p2 = Problem::build(Scenario::paper(), ProblemOptions{2});
  const Lattice& a = p1.lattice();
  const Lattice& b = p2.lattice();
  ASSERT_EQ(a.planes(), b.planes());
  ASSERT_EQ(a.decisions(), b.decisions());
  EXPECT_EQ(a.stats().nodes, b.stats().nodes);
  EXPECT_EQ(a.stats().feasible_edges, b.stats().feasible_edges);
  long mismatches = 0;
  for (int k = 0; k < a.planes(); ++k) {
    ASSERT_EQ(a.plane_size(k), b.plane_size(k)) << k;
    for (int u = 0; u < a.plane_size(k); ++u) {
      if (a.row(k, u) != b.row(k, u) || a.level(k, u) != b.level(k, u)) ++mismatches;
      if (a.node_clear(k, u) != b.node_clear(k, u)) ++mismatches;
      if (k + 1 == a.planes()) continue;
      for (int d = 0; d < a.decisions(); ++d) {
        if (a.edge_target(k, u, d) != b.edge_target(k, u, d)) ++mismatches;
        if (a.edge_status(k, u, d) != b.edge_status(k, u, d)) ++mismatches;
        const double ca = a.edge_cost(k, u, d), cb = b.edge_cost(k, u, d);
        if (!(ca == cb || (std::isinf(ca) && std::isinf(cb)))) ++mismatches;
      }
    }
  }
  EXPECT_EQ(mismatches, 0);
  const PlanResult r1 = run_dp(p1);
  const PlanResult r2 = run_dp(p2);
  ASSERT_EQ(r1.status, PlanStatus::solved);
  ASSERT_EQ(r2.status, PlanStatus::solved);
  EXPECT_EQ(r1.cost(), r2.cost());
  ASSERT_EQ(r1.nodes.size(), r2.nodes.size());
  for (std::size_t i = 0; i < r1.nodes.size(); ++i) {
    EXPECT_EQ(r1.nodes[i].x, r2.nodes[i].x) << i;
    EXPECT_EQ(r1.nodes[i].y, r2.nodes[i].y) << i;
    EXPECT_EQ(r1.nodes[i].z, r2.nodes[i].z) << i;
  }
}

// ---------------------------------------------------------------------------------------------

void expect_infeasible(const Problem& problem) {
  EXPECT_EQ(brute_force(problem).feasible, 0) << "test configuration has a feasible path";
  const PlanResult r = run_dp(problem);
  EXPECT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_FALSE(r.message.empty());
  const bool says_why = r.message.rfind("no feasible trajectory", 0) == 0 ||
                        r.message.find("plane") != std::string::npos;
  EXPECT_TRUE(says_why) << r.message;
  EXPECT_TRUE(std::isnan(r.cost()) || r.nodes.empty() || !r.evaluation.feasible);
  // The best-first planner explores every reachable state before giving up, so it gives the
  // DP's report word for word.
  ProblemOptions lazy;
  lazy.lattice_tables = false;
  const PlanResult a = AstarPlanner().plan(Problem::build(problem.scenario(), lazy), PlanRequest{});
  EXPECT_EQ(a.status, PlanStatus::infeasible);
  EXPECT_EQ(a.message, r.message);
}

TEST(DpInfeasible, RidgeAboveTheAirspace) {
  // A 3.9 km ridge across the whole map at x = 10: with 0.2 clearance no node of plane 2 fits
  // under z_max = 4.
  const Problem p = Problem::build(tiny_scenario({"wall",
                                                  kFlat,
                                                  {{3.9, 10.0, 10.0, 2.0, 1000.0}},
                                                  {0.0, 10.0, 0.0},
                                                  {20.0, 10.0, 0.0},
                                                  std::nullopt,
                                                  5.0,
                                                  1.0,
                                                  2.0,
                                                  2.0,
                                                  50.0,
                                                  50.0,
                                                  {0.2, 0.8}}));
  expect_infeasible(p);
}

TEST(DpInfeasible, ClimbTooSteepForTheRidge) {
  // A 2 km ridge at x = 10 must be cleared at 2.2 or more, starting from 1.0: 21.8 deg at the
  // least, with 5 deg allowed.
  const Problem p = Problem::build(tiny_scenario({"steep",
                                                  kFlat,
                                                  {{2.0, 10.0, 10.0, 2.0, 1000.0}},
                                                  {0.0, 10.0, 0.0},
                                                  {20.0, 10.0, 0.0},
                                                  std::nullopt,
                                                  5.0,
                                                  1.0,
                                                  2.0,
                                                  2.0,
                                                  50.0,
                                                  5.0,
                                                  {0.2, 0.8}}));
  expect_infeasible(p);
}

TEST(DpInfeasible, TargetOutOfReachOfTheMovesSaysSo) {
  // n = 10 with lambda_y = 0.1 gives l_y = 1: 9 one-row moves cannot span S's row 1 to T's 20.
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  s.lattice.lambda_y = 0.1;
  for (bool prune : {true, false}) {
    ProblemOptions o;
    o.prune_unreachable = prune;
    const Problem p = Problem::build(s, o);
    ASSERT_EQ(p.l_y(), 1);
    const PlanResult r = run_dp(p);
    EXPECT_EQ(r.status, PlanStatus::infeasible);
    EXPECT_NE(r.message.find("T cannot be reached from S within the perturbation limits"),
              std::string::npos)
        << r.message;
    EXPECT_NE(r.message.find("span 9 rows"), std::string::npos) << r.message;
    EXPECT_NE(r.message.find("19 rows"), std::string::npos) << r.message;
  }
}

}  // namespace
