// Example: a planner of your own, the one docs/adding_a_planner.md walks through (the page shows
// this file verbatim). Greedy descent over the lattice's edge tables: from S, always the cheapest
// edge the turn limit allows into a node from which T can still be reached. A poor planner (a
// turn can still close its way), but it keeps the contract: it registers under a name, so
// make_planner, the runner and the contract checks reach it like a built-in one; it writes only
// its search (solve), and Planner::plan times it, re-checks it with the evaluator and reports the
// evaluator's cost. Exit 0 when it solves the paper preset at or above the exact optimum and
// passes every contract check.
#include <cstdio>
#include <vector>

#include "uavplan/experiment/runner.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/contract.hpp"
#include "uavplan/planners/registry.hpp"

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

 protected:
  // Only the search: plan() has checked the request and stamps name, options, seed and time.
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override {
    PlanStep result;
    const Lattice& lat = problem.lattice();  // the tables every lattice planner shares
    const std::vector<std::vector<bool>> alive = reaches_target(lat);
    int u = 0, prev_row = lat.row(0, 0);  // node 0 of plane 0 is S
    result.nodes = {lat.node(0, 0)};
    for (int k = 0; k + 1 < lat.planes(); ++k) {
      if (deadline.passed()) {  // the time limit, or the caller's cancel()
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
      prev_row = lat.row(k, u);
      u = lat.edge_target(k, u, best);
      result.nodes.push_back(lat.node(k + 1, u));
      if (request.progress) request.progress((k + 1.0) / (lat.planes() - 1), "greedy: plane");
    }
    result.status = PlanStatus::solved;
    result.message = "greedy descent";
    return result;  // plan() re-checks it with the evaluator and reports the evaluator's cost
  }
};

// Registered at start-up: from here on "greedy" is a planner name like "dp".
const PlannerRegistration kGreedy{{"greedy",
                                   "greedy descent over the edge tables",
                                   {},
                                   [](const nlohmann::json&) -> std::unique_ptr<Planner> {
                                     return std::make_unique<GreedyPlanner>();
                                   }}};

}  // namespace

int main() {
  Scenario scenario = Scenario::paper();
  scenario.lattice.n = 10;
  const auto problem = std::make_shared<const Problem>(Problem::build(scenario));
  PlanRunner runner;  // as the experiments and the benchmarks run a registry planner
  const RunRecord greedy =
      runner.run({problem, "n=10", {"greedy", nlohmann::json::object(), "greedy"}}, 1);
  const RunRecord exact = runner.run({problem, "n=10", {"dp", nlohmann::json::object(), "DP"}}, 1);
  std::printf("greedy %s: cost %.4f (exact optimum %.4f), evaluator: %s\n",
              to_string(greedy.result.status), greedy.result.cost(), exact.result.cost(),
              greedy.result.evaluation.feasible ? "feasible" : "infeasible");
  const std::vector<std::string> broken = check_planner_contract("greedy");
  for (const std::string& b : broken) std::printf("  contract: %s\n", b.c_str());
  const bool ok = greedy.solved() && greedy.cost() >= exact.cost() - 1e-9 && broken.empty();
  return ok ? 0 : 1;
}
