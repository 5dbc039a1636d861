// The refinement (refine/refine.hpp): its model's analytic gradients (eq. 4 cost, segment
// length, climb/dive, turn, clearance points with their curvature margin) against central
// differences, and the guarantee that matters: from the DP optimum, from a DPGA result and from a
// deliberately poor feasible start (a GA at a tiny budget), the refined trajectory is never more
// expensive and passes the sampled check at the scenario's step and at 0.01 km and the certified
// check. No wall-time asserts; the paper-preset cost bar of issue 6 (<= 218.27) is checked.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"
#include "uavplan/refine/refine_model.hpp"

namespace uavplan {
inline bool operator==(const Vec3& a, const Vec3& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z;
}
}  // namespace uavplan

namespace {

using namespace uavplan;

const Problem& paper() {
  static const Problem p = Problem::build(Scenario::paper(), ProblemOptions{1});
  return p;
}

Trajectory plan_with(const std::string& name, const nlohmann::json& options = {}) {
  const auto planner = make_planner(name, options.is_null() ? nlohmann::json::object() : options);
  PlanRequest request;
  request.seed = 3;
  const PlanResult r = planner->plan(paper(), request);
  EXPECT_TRUE(r.evaluation.feasible) << name << ": " << r.message;
  return r.nodes;
}

const Trajectory& dp_optimum() {
  static const Trajectory t = plan_with("dp");
  return t;
}

// Central differences with step 1e-6: truncation |f'''| h^2 ~ 1e-12, rounding ~ 1e-16 * |f| / h
// ~ 1e-8 for f ~ 100 (the cost). Tolerance 1e-5 absolute + 1e-6 relative covers both.
void check_gradients(const RefineModel& m, const Trajectory& point) {
  std::vector<double> v;
  m.pack(point, v);
  // The model's own view of the point (with move_x off, x stays the model's base x).
  const Trajectory at = m.unpack(v.data());
  const int nv = m.variables(), nc = m.constraints();
  std::vector<double> g(nv), c(nc), jac(static_cast<std::size_t>(nc) * nv);
  m.objective(at, g.data());
  m.constraints(at, c.data(), jac.data());
  const double h = 1e-6;
  int checked = 0;
  for (int j = 0; j < nv; ++j) {
    std::vector<double> vp = v, vm = v;
    vp[j] += h;
    vm[j] -= h;
    const Trajectory tp = m.unpack(vp.data()), tm = m.unpack(vm.data());
    const double fd = (m.objective(tp, nullptr) - m.objective(tm, nullptr)) / (2 * h);
    EXPECT_NEAR(g[j], fd, 1e-5 + 1e-6 * std::abs(fd)) << "objective, variable " << j;
    std::vector<double> cp(nc), cm(nc);
    m.constraints(tp, cp.data(), nullptr);
    m.constraints(tm, cm.data(), nullptr);
    for (int i = 0; i < nc; ++i) {
      const double fdc = (cp[i] - cm[i]) / (2 * h);
      const double an = jac[static_cast<std::size_t>(i) * nv + j];
      ASSERT_NEAR(an, fdc, 1e-5 + 1e-6 * std::abs(fdc)) << "constraint " << i << ", variable " << j;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(RefineModel, GradientsMatchFiniteDifferences) {
  const double curvature = margin_curvature(paper().terrain(), 1.0);
  // At the DP optimum and at a perturbed point (off the lattice, no symmetric cancellation).
  Trajectory off = dp_optimum();
  for (std::size_t k = 1; k + 1 < off.size(); ++k) {
    off[k].y += 0.37 * std::sin(3.0 * k);
    off[k].z += 0.21 * std::cos(2.0 * k);
    off[k].x += 0.3 * std::sin(5.0 * k);
  }
  for (bool move_x : {false, true}) {
    const RefineModel m(paper(), dp_optimum(), move_x, 0.1, curvature);
    check_gradients(m, dp_optimum());
    check_gradients(m, off);
  }
}

void expect_safe_and_not_worse(const Trajectory& start, const RefineResult& r) {
  const Evaluation e0 = evaluate(paper(), start);
  ASSERT_TRUE(e0.feasible);
  EXPECT_TRUE(r.evaluation.feasible) << r.message;
  EXPECT_TRUE(r.fine_sampled_feasible) << r.message;
  EXPECT_EQ(r.certified_verdict, CertifiedVerdict::clear) << r.message;
  EXPECT_GE(r.certified_min_margin_km, 0.0);
  EXPECT_LE(r.refined_cost, e0.cost);
  EXPECT_DOUBLE_EQ(r.start_cost, e0.cost);
  // Independently re-checked: scenario step, 0.01 km, certified.
  EvaluateOptions fine;
  fine.sampling_step_km = 0.01;
  fine.certified = true;
  const Evaluation e1 = evaluate(paper(), r.nodes, fine);
  EXPECT_TRUE(e1.feasible);
  EXPECT_EQ(e1.certified_verdict, CertifiedVerdict::clear);
  EXPECT_EQ(r.nodes.front().x, start.front().x);
  EXPECT_EQ(r.nodes.back().z, start.back().z);
}

TEST(Refine, FromTheDpOptimumMeetsTheIssueBar) {
  const RefineResult r = refine(paper(), dp_optimum());
  expect_safe_and_not_worse(dp_optimum(), r);
  EXPECT_TRUE(r.start_feasible);
  EXPECT_NEAR(r.start_cost, 235.3961052632, 1e-9);
  // Issue 6: at most the best of pagmo2's CMA-ES (218.27), here with certified clearance.
  EXPECT_LE(r.refined_cost, 218.27) << r.message;
  EXPECT_GT(r.improvement, 0.0);
  EXPECT_NEAR(r.improvement_percent, 100.0 * r.improvement / r.start_cost, 1e-12);
}

TEST(Refine, FromADpgaResult) {
  bool registered = false;
  for (const PlannerEntry& p : planner_registry()) registered = registered || p.name == "dpga";
  if (!registered) GTEST_SKIP() << "planner 'dpga' is not registered";
  const Trajectory start = plan_with("dpga", {{"q", 4}});
  expect_safe_and_not_worse(start, refine(paper(), start));
}

TEST(Refine, FromAPoorFeasibleStart) {
  // A GA with 6 individuals and 1 generation: feasible but far from the optimum.
  const Trajectory start = plan_with("ga", {{"population", 6}, {"generations", 1}});
  const double c0 = evaluate(paper(), start).cost;
  EXPECT_GT(c0, 240.0) << "the start is poor";
  const RefineResult r = refine(paper(), start);
  expect_safe_and_not_worse(start, r);
  EXPECT_LT(r.refined_cost, c0);
}

TEST(Refine, WithAlongTrackMovesAndOtherAlgorithms) {
  RefineOptions o;
  o.move_x = true;
  expect_safe_and_not_worse(dp_optimum(), refine(paper(), dp_optimum(), o));
  o.move_x = false;
  o.algorithm = RefineAlgorithm::mma;
  o.max_evaluations = 3;  // MMA's iterations are slow with ~1500 constraints; safety is the point
  o.rounds = 1;
  expect_safe_and_not_worse(dp_optimum(), refine(paper(), dp_optimum(), o));
}

TEST(Refine, AnUncertifiableStartIsNeverReplacedByAWorseOne) {
  // A start the spec rejects (a node below the clearance) is returned as is unless a verified
  // point is found; either way the result says whether it is feasible.
  Trajectory bad = dp_optimum();
  bad[5].z = 0.0;
  const RefineResult r = refine(paper(), bad);
  EXPECT_FALSE(r.start_feasible);
  if (r.evaluation.feasible) {
    EXPECT_EQ(r.certified_verdict, CertifiedVerdict::clear);
    EXPECT_TRUE(r.fine_sampled_feasible);
  } else {
    EXPECT_EQ(r.nodes, bad);
  }
}

TEST(RefineOptions, ValidateNamesTheBadField) {
  auto field_of = [](RefineOptions o) {
    try {
      o.validate();
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string();
  };
  RefineOptions o;
  EXPECT_EQ(field_of(o), "");
  o.max_evaluations = 0;
  EXPECT_EQ(field_of(o), "refine.max_evaluations");
  o = {};
  o.sample_step_km = -1;
  EXPECT_EQ(field_of(o), "refine.sample_step_km");
  o = {};
  o.rounds = 0;
  EXPECT_EQ(field_of(o), "refine.rounds");
  o = {};
  o.time_limit_s = 0;
  EXPECT_EQ(field_of(o), "refine.time_limit_s");
  EXPECT_THROW(refine(paper(), Trajectory{{0, 0, 0}, {1, 1, 1}}), InputError);
}

}  // namespace
