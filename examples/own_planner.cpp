// Example: a planner of your own, the one docs/adding_a_planner.md walks through (the page shows
// this file verbatim). Greedy descent over the lattice's edge tables: from S, always the cheapest
// edge the turn limit allows into a node from which T can still be reached. A poor planner (a
// turn can still close its way), but it keeps the contract: the shared model's costs, the
// evaluator's re-check, the model's reason when there is no path, a time limit, progress. Exit 0
// when it solves the paper preset, necessarily at or above the exact optimum.
#include <cstdio>
#include <vector>

#include "uavplan/core/timer.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"

namespace {

using namespace uavplan;

// alive[k][v]: some chain of feasible edges leads from node v of plane k to T (turns aside).
std::vector<std::vector<bool>> reaches_target(const Lattice& lat) {
  std::vector<std::vector<bool>> alive(lat.planes());
  alive.back() = {true};
  for (int k = lat.planes() - 2; k >= 0; --k) {
    alive[k].assign(lat.plane_size(k), false);
    for (int v = 0; v < lat.plane_size(k); ++v) {
      for (int d = 0; d < lat.decisions() && !alive[k][v]; ++d) {
        alive[k][v] =
            lat.edge_cost(k, v, d) < Lattice::kInfinity && alive[k + 1][lat.edge_target(k, v, d)];
      }
    }
  }
  return alive;
}

class GreedyPlanner final : public Planner {
 public:
  std::string name() const override { return "greedy"; }
  nlohmann::json options_json() const override { return nlohmann::json::object(); }

  PlanResult plan(const Problem& problem, const PlanRequest& request) const override {
    Stopwatch watch;
    PlanResult result = make_result(*this, request);  // name, options, seed
    const Lattice& lat = problem.lattice();           // the tables every lattice planner shares
    const std::vector<std::vector<bool>> alive = reaches_target(lat);
    int u = 0, prev_row = lat.row(0, 0);  // node 0 of plane 0 is S
    result.cost = 0.0;
    result.nodes = {lat.node(0, 0)};
    for (int k = 0; k + 1 < lat.planes(); ++k) {
      if (watch.seconds() > request.time_limit_s) {
        result.status = PlanStatus::budget_exhausted;
        result.message = "time limit reached at plane " + std::to_string(k);
        result.nodes.clear();  // no trajectory to S..T yet
        return result;
      }
      int best = -1;
      for (int d = 0; d < lat.decisions(); ++d) {
        ++result.evaluations;
        const int next_row = lat.row(k, u) + lat.decision_di(d);
        if (k > 0 && !lat.turn_ok(k, u, prev_row, next_row)) continue;
        if (lat.edge_target(k, u, d) < 0 || !alive[k + 1][lat.edge_target(k, u, d)]) continue;
        if (lat.edge_cost(k, u, d) < (best < 0 ? Lattice::kInfinity : lat.edge_cost(k, u, best))) {
          best = d;
        }
      }
      if (best < 0) {  // a dead end: the model says why, or that a path exists after all
        result.status = PlanStatus::infeasible;
        result.message = diagnose_infeasible(problem);
        result.nodes.clear();
        return result;
      }
      result.cost += lat.edge_cost(k, u, best);  // summed from S, as the evaluator sums
      prev_row = lat.row(k, u);
      u = lat.edge_target(k, u, best);
      result.nodes.push_back(lat.node(k + 1, u));
      if (request.progress) request.progress((k + 1.0) / (lat.planes() - 1), "greedy: plane");
    }
    result.status = PlanStatus::solved;
    result.message = "greedy descent";
    finalize_result(problem, result);  // the evaluator's re-check; downgrades a bad trajectory
    return result;
  }
};

}  // namespace

int main() {
  Scenario scenario = Scenario::paper();
  scenario.lattice.n = 10;
  const Problem problem = Problem::build(scenario);
  const PlanResult greedy = GreedyPlanner().plan(problem, PlanRequest{});
  const PlanResult exact = DpPlanner().plan(problem, PlanRequest{});
  std::printf("greedy %s: cost %.4f (exact optimum %.4f), evaluator: %s\n",
              to_string(greedy.status), greedy.cost, exact.cost,
              greedy.evaluation.feasible ? "feasible" : "infeasible");
  if (greedy.status != PlanStatus::solved) std::printf("  %s\n", greedy.message.c_str());
  const bool ok = greedy.status == PlanStatus::solved && greedy.evaluation.feasible &&
                  greedy.cost >= exact.cost - 1e-9;
  return ok ? 0 : 1;
}
