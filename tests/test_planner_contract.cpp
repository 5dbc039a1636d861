// The contract every planner of the registry keeps, whatever its algorithm (the shape of OMPL's
// planner test): on the paper preset it solves with a trajectory from S to T that the evaluator
// accepts at the reported cost, never below the exact DP optimum; the same seed gives the same
// result with 1 and 2 threads; a time limit it cannot meet ends in budget_exhausted with a
// reason (and, if it returns a trajectory, a feasible one); a scenario with no feasible path is
// "infeasible" with the model's reason (the DP's), not a crash; an unknown option is an InputError
// naming it; progress is reported in [0, 1], non-decreasing, ending at 1, and changes nothing. A
// new planner added to the registry is tested here without editing this file.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;
using uavplan_test::plan_request;

const Problem& paper_n10() {
  static const Problem p = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    return Problem::build(s);
  }();
  return p;
}

// A 6.5 km wall across the whole map at x = 50: above z_max = 6 there, so no trajectory exists.
const Problem& walled() {
  static const Problem p = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    s.threats.gaussian_peaks.push_back({6.5, 50.0, 50.0, 2.0, 1000.0});
    return Problem::build(s);
  }();
  return p;
}

class PlannerContract : public ::testing::TestWithParam<std::string> {
 protected:
  std::unique_ptr<Planner> planner() const { return make_planner(GetParam()); }
};

TEST_P(PlannerContract, SolvesWithATrajectoryTheEvaluatorAccepts) {
  const Problem& p = paper_n10();
  const double optimum = DpPlanner().plan(p, {}).cost;
  const PlanResult r = planner()->plan(p, plan_request(3, 1));
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_EQ(r.planner, GetParam());
  ASSERT_EQ(static_cast<int>(r.nodes.size()), p.n());
  EXPECT_EQ(r.nodes.front().x, p.start().x);
  EXPECT_EQ(r.nodes.front().y, p.start().y);
  EXPECT_EQ(r.nodes.front().z, p.start().z);
  EXPECT_EQ(r.nodes.back().x, p.target().x);
  EXPECT_EQ(r.nodes.back().y, p.target().y);
  EXPECT_EQ(r.nodes.back().z, p.target().z);
  // Re-checked here, independently of the evaluation the planner attached.
  const Evaluation e = evaluate(p, r.nodes);
  EXPECT_TRUE(e.feasible) << (e.violations.empty() ? "" : e.violations.front().message);
  EXPECT_NEAR(r.cost, e.cost, 1e-9 * e.cost);
  EXPECT_EQ(r.evaluation.cost, e.cost);
  EXPECT_GE(r.cost, optimum - 1e-9);
  EXPECT_GT(r.evaluations, 0);
  EXPECT_EQ(r.seed, 3u);
  EXPECT_FALSE(r.message.empty());
}

TEST_P(PlannerContract, SameSeedSameResultWithOneAndTwoThreads) {
  const PlanResult a = planner()->plan(paper_n10(), plan_request(11, 1));
  const PlanResult b = planner()->plan(paper_n10(), plan_request(11, 2));
  ASSERT_EQ(a.status, PlanStatus::solved);
  ASSERT_EQ(b.status, PlanStatus::solved);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].y, b.nodes[i].y) << i;
    EXPECT_EQ(a.nodes[i].z, b.nodes[i].z) << i;
  }
}

TEST_P(PlannerContract, ReportsProgressWithoutChangingTheResult) {
  PlanRequest r = plan_request(7, 1);
  std::vector<double> fractions;
  r.progress = [&](double f, const std::string& what) {
    fractions.push_back(f);
    EXPECT_FALSE(what.empty());
  };
  const PlanResult with = planner()->plan(paper_n10(), r);
  const PlanResult without = planner()->plan(paper_n10(), plan_request(7, 1));
  ASSERT_FALSE(fractions.empty());
  for (std::size_t i = 0; i < fractions.size(); ++i) {
    EXPECT_GE(fractions[i], 0.0);
    EXPECT_LE(fractions[i], 1.0);
    if (i > 0) {
      EXPECT_GE(fractions[i], fractions[i - 1]);
    }
  }
  EXPECT_EQ(fractions.back(), 1.0);
  EXPECT_EQ(with.cost, without.cost);
  EXPECT_EQ(with.evaluations, without.evaluations);
}

TEST_P(PlannerContract, UnmeetableTimeLimitIsBudgetExhaustedWithAReason) {
  PlanRequest r = plan_request(1, 1);
  r.time_limit_s = 1e-9;  // passes before any planner finishes its first step
  const PlanResult res = planner()->plan(paper_n10(), r);
  EXPECT_EQ(res.status, PlanStatus::budget_exhausted) << res.message;
  EXPECT_NE(res.message.find("time limit"), std::string::npos) << res.message;
  if (!res.nodes.empty()) {
    EXPECT_TRUE(res.evaluation.feasible);
    EXPECT_TRUE(evaluate(paper_n10(), res.nodes).feasible);
  }
}

TEST_P(PlannerContract, NoFeasiblePathIsInfeasibleWithTheModelsReason) {
  const PlanResult r = planner()->plan(walled(), plan_request(1, 1));
  EXPECT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_EQ(r.message.rfind("no feasible trajectory", 0), 0u) << r.message;
  EXPECT_TRUE(r.nodes.empty() || !r.evaluation.feasible);
  // Every planner gives the model's precise reason (model/diagnosis.hpp), the DP's own: the
  // plane the wall closes and what closes it.
  const std::string reason = diagnose_infeasible(walled());
  EXPECT_NE(reason.find("cannot be reached"), std::string::npos) << reason;
  EXPECT_EQ(r.message, reason);
  EXPECT_EQ(DpPlanner().plan(walled(), {}).message, reason);
}

TEST_P(PlannerContract, UnknownOptionIsAnInputErrorNamingIt) {
  try {
    make_planner(GetParam(), {{"no_such_option", 1}});
    FAIL() << "accepted an unknown option";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_option"), std::string::npos) << e.what();
  }
}

std::vector<std::string> registered_names() {
  std::vector<std::string> names;
  for (const PlannerEntry& e : planner_registry()) names.push_back(e.name);
  return names;
}

INSTANTIATE_TEST_SUITE_P(AllRegistered, PlannerContract, ::testing::ValuesIn(registered_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           return info.param;
                         });

}  // namespace
