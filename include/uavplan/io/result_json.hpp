// Result files: a PlanResult with the scenario echoed, every evaluator metric, the nodes, and
// the wall time, as JSON. Also the evaluation as JSON for `uavplan eval --json`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan {

nlohmann::json evaluation_to_json(const Evaluation& e);
// With refined (plan --refine), the trajectory a result reports is the refined one: top-level
// "nodes", "cost", "evaluation" (and "geo.nodes") describe it, "reported_trajectory" is
// "refined", the planner's own path is kept under "lattice_path" ({nodes, cost, evaluation}) and
// "refinement" holds the refinement's figures. Without it they are the planner's and
// "reported_trajectory" is "lattice_path". Every reader (export, plot, eval) takes the top level.
nlohmann::json result_to_json(const Problem& problem, const PlanResult& result,
                              const RefineResult* refined = nullptr);

// The version string written as "uavplan_version" (the CMake project version).
const char* uavplan_version();
// Writes j pretty-printed (indent 2) with a trailing newline; InputError (field = path) when the
// file cannot be written.
void write_json_file(const std::string& path, const nlohmann::json& j);

}  // namespace uavplan
