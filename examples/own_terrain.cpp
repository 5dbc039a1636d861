// Example: planning over a terrain of your own. Any subclass of uavplan::Terrain (height, extent,
// a slope bound) goes into Problem::build in place of the scenario's terrain; here a valley
// between two ridges, written in closed form, which also declares a curvature bound so that the
// clearance can be certified along every whole segment, not only at the samples, and its
// gradient so that the refinement can move the nodes off the lattice. Two planners plan over it
// under the certified rule, the evaluator re-checks each trajectory, and the DP's is refined.
// Exit 0 when both solved and the refined trajectory is feasible and certified clear.
#include <cmath>
#include <cstdio>
#include <memory>

#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace {

// z = base + H (1 - exp(-d^2 / (2 w^2))) with d = y - c(x): ground rising to H either side of a
// valley whose floor c(x) = 50 + A sin(x / L) winds across the map. Lengths and heights in km.
class WindingValley final : public uavplan::Terrain {
 public:
  double height_km(double x, double y) const override {
    const double d = y - (50.0 + kAmp * std::sin(x / kLen));
    return kBase + kHigh * (1.0 - std::exp(-d * d / (2.0 * kWidth * kWidth)));
  }
  uavplan::Extent extent() const override { return {0.0, 100.0, 0.0, 100.0}; }
  // |dz/dd| <= H e^(-1/2) / w and |grad d| <= sqrt(1 + (A / L)^2): a Lipschitz constant, which
  // lets the lattice skip clearance samples that are provably clear (+inf would be correct too).
  double slope_bound() const override {
    return kHigh * std::exp(-0.5) / kWidth * std::sqrt(1.0 + (kAmp / kLen) * (kAmp / kLen));
  }
  // Along a horizontal line z'' = phi''(d) d'^2 + phi'(d) d'' with phi(d) = H (1 - e^(-d^2 / (2
  // w^2))): |phi''| <= H / w^2, |phi'| <= H e^(-1/2) / w, d'^2 <= 1 + (A / L)^2, |d''| <= A / L^2.
  // The certified clearance check uses it to prove whole segments clear (model/certified.hpp).
  double curvature_bound(double) const override {
    return kHigh / (kWidth * kWidth) * (1.0 + (kAmp / kLen) * (kAmp / kLen)) +
           kHigh * std::exp(-0.5) / kWidth * kAmp / (kLen * kLen);
  }
  // dz/dy = phi'(d), dz/dx = -phi'(d) c'(x): what the refinement's NLopt model differentiates.
  std::optional<uavplan::Gradient> gradient(double x, double y) const override {
    const double d = y - (50.0 + kAmp * std::sin(x / kLen));
    const double dphi = kHigh * d / (kWidth * kWidth) * std::exp(-d * d / (2.0 * kWidth * kWidth));
    return uavplan::Gradient{-dphi * kAmp / kLen * std::cos(x / kLen), dphi};
  }
  std::string describe() const override { return "winding valley (examples/own_terrain.cpp)"; }

 private:
  static constexpr double kBase = 0.3, kHigh = 5.0, kWidth = 6.0, kAmp = 10.0, kLen = 12.0;
};

}  // namespace

int main() {
  using namespace uavplan;
  Scenario scenario = Scenario::paper();  // the paper's constraints and cost weights
  scenario.name = "own terrain";
  scenario.threats = {};  // else the paper's Gaussian peaks are folded in over the valley
  scenario.start = {2.0, 50.0, 0.0};
  scenario.target = {98.0, 50.0, 0.0};
  scenario.lattice.n = 13;
  scenario.lattice.h_y_km = 2.5;  // rows 2.5 km apart, so the valley can be followed
  // Every segment proven clear over its whole length (with the curvature bound above), not only
  // at the problem statement's samples.
  scenario.constraints.certified_clearance = true;
  const Problem problem = Problem::build(scenario, std::make_shared<WindingValley>());
  std::printf("terrain  %s\n", problem.terrain().describe().c_str());

  int unsolved = 0;
  Trajectory dp_nodes;
  for (const char* name : {"dp", "dpga"}) {
    const PlanResult r = make_planner(name)->plan(problem, PlanRequest{});
    if (dp_nodes.empty()) dp_nodes = r.nodes;
    std::printf("%-5s %s, cost %.4f, min clearance %.3f km, evaluator (certified rule: %s): %s\n",
                name, to_string(r.status), r.evaluation.cost, r.evaluation.min_clearance_km,
                r.evaluation.certified_rule ? "on" : "off",
                r.evaluation.feasible ? "feasible" : "infeasible");
    for (const Vec3& p : r.nodes) std::printf("  (%5.1f, %5.1f, %4.1f)", p.x, p.y, p.z);
    std::printf("\n");
    if (r.status != PlanStatus::solved || !r.evaluation.feasible) ++unsolved;
  }
  if (unsolved > 0) return 1;
  // Off the lattice: the margin between its clearance points comes from the curvature bound.
  const RefineResult refined = refine(problem, dp_nodes, RefineOptions{});
  std::printf("refine %.4f -> %.4f, certified %s\n", refined.start_cost, refined.refined_cost,
              to_string(refined.certified_verdict));
  const bool ok =
      refined.evaluation.feasible && refined.certified_verdict == CertifiedVerdict::clear;
  return ok ? 0 : 1;
}
