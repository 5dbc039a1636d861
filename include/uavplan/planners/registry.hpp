// The explicit list of planners the command line and the experiments can name. Adding a planner
// means adding one entry in registry.cpp; nothing registers itself.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uavplan/planners/planner.hpp"

namespace uavplan {

struct PlannerEntry {
  std::string name;
  std::string summary;
  // Every option the planner takes, from its option table (empty: none); the only keys make
  // accepts.
  std::vector<OptionInfo> options;
  // Builds the planner from its options as JSON (keys as in the planner's options struct);
  // throws InputError naming the bad option.
  std::function<std::unique_ptr<Planner>(const nlohmann::json& options)> make;
};

const std::vector<PlannerEntry>& planner_registry();
std::unique_ptr<Planner> make_planner(const std::string& name,
                                      const nlohmann::json& options = nlohmann::json::object());

}  // namespace uavplan
