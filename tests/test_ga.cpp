// Behaviour of the `ga` planner and the segment GA under it (no timing): every individual the
// operators produce stays on the lattice and feasible (checked through the evaluator on the best
// path and on every per-arrival best path the GA records, over many seeds with crossover and
// mutation always on), elitism never loses the best (history non-increasing, Theorem 1), the
// same seed gives bit-identical results with 1 and 2 threads, the reported cost equals the
// evaluator's, and bad options are rejected with an InputError naming the option. Also the
// seeded streams of core/random.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "planners/detail/segment_ga.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dpga_planner.hpp"
#include "uavplan/planners/ga_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;
using uavplan_test::plan_request;

const Problem& paper() {
  static const Problem p = Problem::build(Scenario::paper(), ProblemOptions{});
  return p;
}

Trajectory to_nodes(const Lattice& lat, int k0, const std::vector<int>& path) {
  Trajectory t;
  for (std::size_t i = 0; i < path.size(); ++i)
    t.push_back(lat.node(k0 + static_cast<int>(i), path[i]));
  return t;
}

TEST(Random, StreamsAreIndependentAndInRange) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t a = 0; a < 4; ++a) {
    for (std::uint64_t b = 0; b < 64; ++b) seen.insert(derive_seed(7, {a, b}));
  }
  EXPECT_EQ(seen.size(), 256u);
  EXPECT_NE(derive_seed(7, {1, 2}), derive_seed(7, {2, 1}));
  EXPECT_EQ(derive_seed(7, {1, 2}), derive_seed(7, {1, 2}));
  Rng rng(42);
  int counts[5] = {0, 0, 0, 0, 0};
  for (int i = 0; i < 5000; ++i) {
    const auto v = rng.below(5);
    ASSERT_LT(v, 5u);
    ++counts[v];
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  for (int c : counts) EXPECT_GT(c, 800);
}

// Whole-trajectory segments with crossover and mutation always applied: every path the GA
// reports (its best and its best per arrival offset) is a feasible lattice path.
TEST(SegmentGa, OperatorsKeepIndividualsOnTheLatticeAndFeasible) {
  const Problem& p = paper();
  const Lattice& lat = p.lattice();
  const int n = lat.planes();
  const detail::ReachMask mask(lat, 0, n - 1, {0}, nullptr);
  detail::GaParams params{{1.0, 1.0, 2, 1}, 16, 12};  // p_c, p_m, tournament, elites; M x N
  detail::Segment seg;
  seg.k1 = n - 1;
  seg.a0 = lat.l_y();
  for (std::uint64_t s = 1; s <= 12; ++s) {
    const auto r = detail::run_segment_ga(lat, seg, mask, nullptr, params, s, 1, true);
    ASSERT_TRUE(r.feasible);
    ASSERT_EQ(static_cast<int>(r.path.size()), n);
    std::vector<std::vector<int>> paths{r.path};
    for (const auto& a : r.arrival_path) {
      if (!a.empty()) paths.push_back(a);
    }
    for (const auto& path : paths) {
      for (int k = 0; k < n; ++k) {
        ASSERT_GE(path[k], 0);
        ASSERT_LT(path[k], lat.plane_size(k));
      }
      const Evaluation e = evaluate(p, to_nodes(lat, 0, path));
      ASSERT_TRUE(e.feasible) << e.violations.front().message;
      EXPECT_NEAR(detail::path_cost(lat, path), e.cost, 1e-9);
    }
    for (double h : r.history) EXPECT_TRUE(std::isfinite(h));  // feasible from generation 0
    EXPECT_EQ(r.evaluations, 16 + 12 * 15);
  }
}

// A stage segment between interior planes with a fixed incoming offset: the paths respect the
// turn at the source, end at the target and can continue to T.
TEST(SegmentGa, StageSegmentRespectsSourceTurnAndTarget) {
  const Problem& p = paper();
  const Lattice& lat = p.lattice();
  const int dy = detail::offset_count(lat);
  const auto reach = detail::reach_to_target(lat);
  // The DP optimum passes (row 6, level 4) on plane 5, entered from row 5, and (11, 8) on plane 10.
  const int u0 = lat.node_at(5, 6, 4);
  const int a0 = lat.l_y() + 1;
  ASSERT_GE(u0, 0);
  ASSERT_TRUE(reach[5][u0 * dy + a0]);
  const int u1 = lat.node_at(10, 11, 8);
  const detail::ReachMask mask(lat, 5, 10, {u1}, reach[10].data());
  ASSERT_TRUE(mask.test(5, u0, a0, 0));
  const detail::Segment seg{5, 10, u0, a0, u1, 0};
  for (std::uint64_t s = 1; s <= 10; ++s) {
    const auto r = detail::run_segment_ga(lat, seg, mask, reach[10].data(),
                                          {{1.0, 1.0, 2, 1}, 12, 8}, s, 1, true);
    ASSERT_TRUE(r.feasible);
    EXPECT_EQ(r.path.front(), u0);
    EXPECT_EQ(r.path.back(), u1);
    const int prev_row = lat.row(5, u0) - (a0 - lat.l_y());
    EXPECT_TRUE(lat.turn_ok(5, u0, prev_row, lat.row(6, r.path[1])));
    const int arrive = lat.row(10, u1) - lat.row(9, r.path[4]) + lat.l_y();
    EXPECT_TRUE(reach[10][u1 * dy + arrive]);
    for (int a = 0; a < dy; ++a) {
      if (r.arrival_cost[a] < Lattice::kInfinity) {
        EXPECT_TRUE(reach[10][u1 * dy + a]);
      }
    }
  }
}

TEST(GaPlanner, FeasibleCostMatchesEvaluatorAndElitismKeepsTheBest) {
  const Problem& p = paper();
  GaOptions o;
  o.population = 30;
  o.generations = 40;
  const GaPlanner ga(o);
  for (std::uint64_t s : {1u, 2u, 3u}) {
    const PlanResult r = ga.plan(p, plan_request(s, 1));
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    ASSERT_TRUE(r.evaluation.feasible);
    EXPECT_NEAR(r.cost(), r.evaluation.cost, 1e-9);
    EXPECT_EQ(r.seed, s);
    ASSERT_EQ(r.history.size(), 41u);
    for (std::size_t g = 1; g < r.history.size(); ++g) EXPECT_LE(r.history[g], r.history[g - 1]);
    EXPECT_EQ(r.history.back(), r.cost());
    EXPECT_EQ(r.evaluations, 30 + 40 * 29);
    // Never below the lattice optimum.
    EXPECT_GE(r.cost(), 235.3961052632 - 1e-9);
  }
}

// Options by composition: the structs are aggregates, so designated initialisers reach the
// operators too, and the JSON keys stay flat.
TEST(GaPlanner, OptionsAreAggregatesWithTheOperatorsAsAMember) {
  const GaOptions o{
      .population = 30, .generations = 5, .operators = {.tournament_size = 2, .elites = 3}};
  o.validate();
  const nlohmann::json j = o.to_json();
  EXPECT_EQ(j.at("population"), 30);
  EXPECT_EQ(j.at("tournament_size"), 2);
  EXPECT_EQ(j.at("elites"), 3);
  EXPECT_FALSE(j.contains("operators"));
  const GaOptions back = GaOptions::from_json(j);
  EXPECT_EQ(back.operators.elites, 3);
  EXPECT_EQ(back.operators.crossover_probability, GaOperatorOptions{}.crossover_probability);
  const DpgaOptions d{.q = 2, .operators = {.mutation_probability = 0.5}};
  EXPECT_EQ(d.to_json().at("mutation_probability"), 0.5);
  EXPECT_EQ(DpgaOptions::from_json(d.to_json()).operators.mutation_probability, 0.5);
  // A rule on an operator names its flat key.
  try {
    (void)GaOptions::from_json({{"elites", 0}});
    ADD_FAILURE() << "elites = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "options.elites");
  }
}

TEST(GaPlanner, SameSeedSameResultWithOneAndTwoThreads) {
  const Problem& p = paper();
  GaOptions o;
  o.population = 1000;  // 1000 x 20 nodes: each generation is scored in parallel
  o.generations = 3;
  const GaPlanner ga(o);
  const PlanResult a = ga.plan(p, plan_request(11, 1));
  const PlanResult b = ga.plan(p, plan_request(11, 2));
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t k = 0; k < a.nodes.size(); ++k) {
    EXPECT_EQ(a.nodes[k].y, b.nodes[k].y);
    EXPECT_EQ(a.nodes[k].z, b.nodes[k].z);
  }
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_EQ(a.history, b.history);
  const PlanResult c = ga.plan(p, plan_request(12, 2));
  EXPECT_EQ(c.seed, 12u);
}

void expect_rejected(const nlohmann::json& options, const std::string& field) {
  try {
    make_planner("ga", options);
    ADD_FAILURE() << "accepted " << options.dump();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(GaPlanner, BadOptionsNameTheOption) {
  expect_rejected({{"population", 1}}, "options.population");
  expect_rejected({{"population", "many"}}, "options.population");
  expect_rejected({{"generations", -1}}, "options.generations");
  expect_rejected({{"crossover_probability", 1.5}}, "options.crossover_probability");
  expect_rejected({{"mutation_probability", -0.1}}, "options.mutation_probability");
  expect_rejected({{"tournament_size", 0}}, "options.tournament_size");
  expect_rejected({{"elites", 0}}, "options.elites");
  expect_rejected({{"popsize", 10}}, "options.popsize");
  const auto ok = make_planner("ga", {{"population", 10}, {"generations", 5}});
  EXPECT_EQ(ok->options_json()["population"], 10);
  EXPECT_EQ(ok->options_json()["mutation_probability"], 1.0);
}

}  // namespace
