// Example: the paper's scenario planned by every registered planner, each result re-checked by
// the evaluator. docs/library.md shows this file verbatim; the consumer test builds it against an
// installed uavplan with find_package(uavplan). Exit 0 when every planner solved.
#include <cstdio>

#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"

int main() {
  using namespace uavplan;
  Scenario scenario = Scenario::paper();  // Tables 1 and 3 of the paper
  scenario.lattice.n = 10;                // planes from S to T, both included
  const Problem problem = Problem::build(scenario);
  PlanRequest request;
  request.seed = 1;  // same seed, same result, whatever request.threads is
  int unsolved = 0;
  for (const PlannerEntry& entry : planner_registry()) {
    const PlanResult r = make_planner(entry.name)->plan(problem, request);
    std::printf("%-6s %-16s cost %9.4f  evaluator: %s\n", entry.name.c_str(), to_string(r.status),
                r.evaluation.cost, r.evaluation.feasible ? "feasible" : "infeasible");
    if (r.status != PlanStatus::solved || !r.evaluation.feasible) ++unsolved;
  }
  return unsolved == 0 ? 0 : 1;
}
