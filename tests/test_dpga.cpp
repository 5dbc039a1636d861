// Behaviour of the `dpga` planner (no timing): q = n - 1 is the exact DP (cost to 1e-9), q = 1
// is the GA (same seed and budget give the same trajectory, cost and evaluations), the result is
// feasible with the evaluator's cost and never below the DP optimum, the stage history and the
// details are filled, both screening rules run, same seed gives bit-identical results with 1
// and 2 threads, eq. 18's budget split, and bad options are rejected naming the option.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/dpga_planner.hpp"
#include "uavplan/planners/ga_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;
using uavplan_test::plan_request;

const Problem& paper(int n) {
  static const Problem p20 = Problem::build(Scenario::paper(), ProblemOptions{});
  static const Problem p10 = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    return Problem::build(s, ProblemOptions{});
  }();
  return n == 10 ? p10 : p20;
}

double dp_cost(const Problem& p) { return DpPlanner().plan(p, {}).cost(); }

TEST(Dpga, QEqualsNMinusOneIsTheExactDp) {
  for (int n : {20, 10}) {
    const Problem& p = paper(n);
    DpgaOptions o;
    o.q = n - 1;
    for (Screening rule : {Screening::bound, Screening::pareto}) {
      o.screening = rule;
      const PlanResult r = DpgaPlanner(o).plan(p, plan_request(3, 1));
      ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
      EXPECT_NEAR(r.cost(), dp_cost(p), 1e-9) << "n = " << n << ", " << to_string(rule);
      EXPECT_EQ(r.details["ga_runs"], 0);
      EXPECT_EQ(r.history.size(), static_cast<std::size_t>(n - 1));
    }
  }
}

TEST(Dpga, QEqualsOneIsTheGa) {
  const Problem& p = paper(20);
  GaOptions g;
  g.population = 40;
  g.generations = 30;
  DpgaOptions d;
  d.q = 1;
  d.equal_effort = true;  // eq. 18 with q = 1: M1 = M, N1 = N
  d.population = 40;
  d.generations = 30;
  EXPECT_EQ(d.stage_ga_size(p.lattice()).population, 40);
  EXPECT_EQ(d.stage_ga_size(p.lattice()).generations, 30);
  for (std::uint64_t s : {1u, 5u}) {
    for (int threads : {1, 2}) {
      const PlanResult a = GaPlanner(g).plan(p, plan_request(s, threads));
      const PlanResult b = DpgaPlanner(d).plan(p, plan_request(s, threads));
      ASSERT_EQ(a.status, PlanStatus::solved);
      ASSERT_EQ(b.status, PlanStatus::solved);
      EXPECT_EQ(a.cost(), b.cost());
      EXPECT_EQ(a.evaluations, b.evaluations);
      ASSERT_EQ(a.nodes.size(), b.nodes.size());
      for (std::size_t k = 0; k < a.nodes.size(); ++k) {
        EXPECT_EQ(a.nodes[k].y, b.nodes[k].y);
        EXPECT_EQ(a.nodes[k].z, b.nodes[k].z);
      }
      ASSERT_EQ(b.history.size(), 1u);
      EXPECT_EQ(b.history[0], a.history.back());
    }
  }
}

DpgaOptions small_q4() {
  DpgaOptions o;
  o.q = 4;
  o.stage_population = 20;
  o.stage_generations = 6;
  return o;
}

TEST(Dpga, FeasibleNeverBelowOptimumWithStageHistory) {
  const Problem& p = paper(20);
  const double opt = dp_cost(p);
  for (Screening rule : {Screening::bound, Screening::pareto}) {
    DpgaOptions o = small_q4();
    o.screening = rule;
    for (std::uint64_t s : {1u, 2u}) {
      const PlanResult r = DpgaPlanner(o).plan(p, plan_request(s, 1));
      ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
      ASSERT_TRUE(r.evaluation.feasible);
      EXPECT_NEAR(r.cost(), r.evaluation.cost, 1e-9);
      EXPECT_GE(r.cost(), opt - 1e-9);
      ASSERT_EQ(r.history.size(), 4u);
      EXPECT_NEAR(r.history.back(), r.cost(), 1e-9);
      EXPECT_EQ(r.details["boundaries"], nlohmann::json({0, 5, 10, 15, 19}));
      EXPECT_GT(r.details["ga_runs"].get<long>(), 0);
      EXPECT_EQ(r.details["stages"].size(), 4u);
      EXPECT_EQ(r.seed, s);
    }
  }
}

TEST(Dpga, SameSeedSameResultWithOneAndTwoThreads) {
  const Problem& p = paper(20);
  const DpgaPlanner planner(small_q4());
  const PlanResult a = planner.plan(p, plan_request(9, 1));
  const PlanResult b = planner.plan(p, plan_request(9, 2));
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_EQ(a.history, b.history);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.details.dump(), b.details.dump());
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t k = 0; k < a.nodes.size(); ++k) {
    EXPECT_EQ(a.nodes[k].y, b.nodes[k].y);
    EXPECT_EQ(a.nodes[k].z, b.nodes[k].z);
  }
}

TEST(Dpga, EqualEffortSplitsTheGaBudgetByEq18) {
  DpgaOptions o;
  o.equal_effort = true;
  o.q = 4;
  o.population = 100;
  o.generations = 200;
  EXPECT_EQ(o.stage_ga_size(paper(20).lattice()).population, 25);
  EXPECT_EQ(o.stage_ga_size(paper(20).lattice()).generations, 50);  // 25 * 50 = 100 * 200 / 16
  const auto planner = make_planner("dpga", {{"q", 4}, {"equal_effort", true}});
  const PlanResult r = planner->plan(paper(20), plan_request(1, 1));
  EXPECT_EQ(r.options["stage_population"], 25);  // the options as used
  EXPECT_EQ(r.options["stage_generations"], 50);
}

// The stage GA is sized from the lattice unless given: 60 x 15 on the paper preset with q = 4
// (p = 5 edges per stage, 25 decisions per node), smaller on n = 10 (p = 2, 81 decisions);
// given values win, "auto" is the rule, and the result's options carry the sizes used.
TEST(Dpga, StageGaSizedFromTheLatticeUnlessGiven) {
  const DpgaOptions o;
  EXPECT_EQ(o.stage_ga_size(paper(20).lattice()).population, 60);
  EXPECT_EQ(o.stage_ga_size(paper(20).lattice()).generations, 15);
  EXPECT_EQ(o.stage_ga_size(paper(10).lattice()).population, 54);  // 60 sqrt(0.81)
  EXPECT_EQ(o.stage_ga_size(paper(10).lattice()).generations, 14);
  const auto given =
      make_planner("dpga", {{"stage_population", 30}, {"stage_generations", "auto"}});
  const PlanResult r = given->plan(paper(20), plan_request(1, 1));
  EXPECT_EQ(given->options_json()["stage_generations"], "auto");
  EXPECT_EQ(r.options["stage_population"], 30);
  EXPECT_EQ(r.options["stage_generations"], 15);
  EXPECT_EQ(r.details["stage_population"], 30);
}

// One source of truth per option: the registry lists exactly the keys and defaults that
// to_json writes, and from_json reads every listed key back to the same options.
TEST(PlannerOptions, RegistryListIsWhatToJsonWritesAndFromJsonReads) {
  for (const PlannerEntry& e : planner_registry()) {
    nlohmann::json defaults = nlohmann::json::object();
    for (const OptionInfo& o : e.options) {
      EXPECT_FALSE(o.help.empty()) << e.name << "." << o.name;
      defaults[o.name] = o.default_value;
    }
    EXPECT_EQ(e.make(nlohmann::json::object())->options_json(), defaults) << e.name;
    EXPECT_EQ(e.make(defaults)->options_json(), defaults) << e.name;
  }
}

void expect_rejected(const nlohmann::json& options, const std::string& field) {
  try {
    make_planner("dpga", options);
    ADD_FAILURE() << "accepted " << options.dump();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
  }
}

TEST(Dpga, BadOptionsNameTheOption) {
  expect_rejected({{"q", 0}}, "options.q");
  expect_rejected({{"q", 2.5}}, "options.q");
  expect_rejected({{"screening", "greedy"}}, "options.screening");
  expect_rejected({{"screening", 1}}, "options.screening");
  expect_rejected({{"stage_generations", "many"}}, "options.stage_generations");
  expect_rejected({{"tournament_size", 61}, {"stage_population", 60}}, "options.tournament_size");
  expect_rejected({{"equal_effort", "yes"}}, "options.equal_effort");
  expect_rejected({{"max_states", 0}}, "options.max_states");
  expect_rejected({{"max_targets", 0}}, "options.max_targets");
  expect_rejected({{"stage_population", 1}}, "options.stage_population");
  expect_rejected({{"stages", 3}}, "options.stages");
  // q larger than the lattice allows is known only at plan time.
  const auto planner = make_planner("dpga", {{"q", 25}});
  try {
    planner->plan(paper(20), {});
    ADD_FAILURE() << "q = 25 accepted on n = 20";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "options.q");
  }
}

// A lattice with more than 1024 decisions per node (n = 5, lambda 4: l_y = l_z = 19, 39 x 39)
// is planned like any other: the GA operators' candidate lists follow the lattice's size.
TEST(Dpga, MoreThan1024DecisionsPerNodeSolve) {
  Scenario s = Scenario::paper();
  s.lattice.n = 5;
  s.lattice.lambda_y = 4.0;
  s.lattice.lambda_z = 4.0;
  const Problem p = Problem::build(s);
  ASSERT_GT(p.lattice().decisions(), 1024);
  const double optimum = DpPlanner().plan(p, {}).cost();
  for (const char* algo : {"ga", "dpga"}) {
    const auto planner =
        std::string(algo) == "dpga" ? make_planner(algo, {{"q", 2}}) : make_planner(algo);
    const PlanResult r = planner->plan(p, plan_request(1, 2));
    ASSERT_EQ(r.status, PlanStatus::solved) << algo << ": " << r.message;
    EXPECT_TRUE(r.evaluation.feasible) << algo;
    EXPECT_GE(r.cost(), optimum - 1e-9) << algo;
  }
}

}  // namespace
