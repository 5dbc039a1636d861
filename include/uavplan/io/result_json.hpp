// Result files: a PlanResult with the scenario echoed, every evaluator metric, the nodes, and
// the wall time, as JSON. Also the evaluation as JSON for `uavplan eval --json`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan {

nlohmann::json evaluation_to_json(const Evaluation& e);
// `uavplan eval --json`: the evaluation plus what was judged ("input": path, format, notes), so
// that a script re-checking a mission sees a skipped take-off item too.
nlohmann::json evaluation_file_json(const Evaluation& e, const std::string& path,
                                    const std::string& format,
                                    const std::vector<std::string>& notes);
// With refined (plan --refine), the trajectory a result reports is the refined one: top-level
// "nodes", "cost", "evaluation" (and "geo.nodes") describe it, "reported_trajectory" is
// "refined", the planner's own path is kept under "lattice_path" ({nodes, cost, evaluation}) and
// "refinement" holds the refinement's figures. Without it they are the planner's and
// "reported_trajectory" is "lattice_path". Every reader (export, plot, eval) takes the top level.
nlohmann::json result_to_json(const Problem& problem, const PlanResult& result,
                              const RefineResult* refined = nullptr);

// The version string written as "uavplan_version" (the CMake project version).
const char* uavplan_version();
// Writes j pretty-printed (indent 2) with a trailing newline, atomically (io/atomic_file.hpp):
// InputError when the file's directory is missing or not writable, IoError when a write fails.
void write_json_file(const std::string& path, const nlohmann::json& j);

// Result files read back by `export` and `plot` (and any reader of plan --out): checks every
// field they use (types, finite numbers, the scenario as a scenario file, nodes [x, y, z] within
// the box of S and T widened by max(|ST|, 10 km) and at altitudes in [-12, 100] km, geo nodes at
// most 1 km below the ground); InputError naming the field (source: field) otherwise.
void validate_result_json(const nlohmann::json& result, const std::string& source);
// Reads path (a regular file, bounded size, duplicate keys refused) and validates it.
nlohmann::json read_result_file(const std::string& path);

}  // namespace uavplan
