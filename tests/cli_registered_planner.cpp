// Linked with the command line's objects into a second `uavplan` (ctest cli_registered_planner):
// a planner a program registers at start-up is then a value of --algo and a line of `planners`,
// with no edit to the CLI. It is the DP under another name, so the test can compare its cost.
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;

class DpAgain final : public Planner {
 public:
  std::string name() const override { return "dp_again"; }
  nlohmann::json options_json() const override { return nlohmann::json::object(); }

 protected:
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline&) const override {
    return as_step(DpPlanner().plan(problem, request));  // options: this planner's (none)
  }
};

const PlannerRegistration kDpAgain{{"dp_again",
                                    "the DP, registered by the program",
                                    {},
                                    [](const nlohmann::json&) -> std::unique_ptr<Planner> {
                                      return std::make_unique<DpAgain>();
                                    }}};

}  // namespace
