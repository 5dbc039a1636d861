// Result files: a PlanResult with the scenario echoed, every evaluator metric, the nodes, and
// the wall time, as JSON. Also the evaluation as JSON for `uavplan eval --json`.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"

namespace uavplan {

nlohmann::json evaluation_to_json(const Evaluation& e);
nlohmann::json result_to_json(const Problem& problem, const PlanResult& result);

// The version string written as "uavplan_version" (the CMake project version).
const char* uavplan_version();
// Writes j pretty-printed (indent 2) with a trailing newline; InputError (field = path) when the
// file cannot be written.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace uavplan
