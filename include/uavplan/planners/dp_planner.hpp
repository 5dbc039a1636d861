// The exact planner: dynamic programming over the lattice (paper eq. 7-8), with the state
// extended by the incoming row so that the turning angle, which couples three nodes, is enforced
// exactly (docs/problem.md section 4). Its optimum is the reference for every other planner.
#pragma once

#include "uavplan/planners/planner.hpp"

namespace uavplan {

struct DpOptions {
  void validate() const {}
  nlohmann::json to_json() const { return nlohmann::json::object(); }
  // No options: any key is refused, naming it.
  static DpOptions from_json(const nlohmann::json& j) {
    reject_unknown_options(j, "dp", {});
    return {};
  }
};

class DpPlanner final : public Planner {
 public:
  explicit DpPlanner(DpOptions options = {}) : options_(options) { options_.validate(); }
  std::string name() const override { return "dp"; }
  nlohmann::json options_json() const override { return options_.to_json(); }
  PlannerNeeds needs() const override { return {}; }

 protected:
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override;

 private:
  DpOptions options_;
};

}  // namespace uavplan
