// The exact planner that scales: best-first (A*) search over the DP's states (node, incoming row
// offset), guided by an admissible, consistent lower bound on the cost-to-go, deciding each edge
// only when the search relaxes it (EdgeChecker, the lattice tables' own check, one line of
// terrain samples per source column and row offset, memoised). It returns the DP's optimum
// without building the edge tables, so the problem can be built without them.
#pragma once

#include <cstddef>

#include "uavplan/planners/planner.hpp"

namespace uavplan {

struct AstarOptions {
  void validate() const {}
  nlohmann::json to_json() const { return nlohmann::json::object(); }
  // No options: any key is refused, naming it.
  static AstarOptions from_json(const nlohmann::json& j) {
    reject_unknown_options(j, "astar", {});
    return {};
  }
};

class AstarPlanner final : public Planner {
 public:
  explicit AstarPlanner(AstarOptions options = {}) : options_(options) { options_.validate(); }
  std::string name() const override { return "astar"; }
  nlohmann::json options_json() const override { return options_.to_json(); }
  PlannerNeeds needs() const override { return {.lattice_tables = false}; }

 protected:
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override;

 private:
  AstarOptions options_;
};

// What plan() allocates, in bytes, on a lattice of n planes, `rows` rows and `levels` levels with
// row limit l_y when the search reaches every state: each state's cost, back-pointer and closed
// flag and one open-list entry, each line's lowest-clear-level memo and the cost-to-go bound.
// The search allocates only the columns it reaches, so this is the figure to compare with a
// memory limit before planning; the open list can exceed one entry per state when costs improve
// several times, which the figure does not cover.
std::size_t astar_memory_bytes(int n, long rows, long levels, int l_y);

}  // namespace uavplan
