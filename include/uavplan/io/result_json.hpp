// Result files: a PlanResult with the scenario echoed, every evaluator metric, the nodes, and
// the wall time, as JSON. Also the evaluation as JSON for `uavplan eval --json`.
#pragma once

#include <nlohmann/json.hpp>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"

namespace uavplan {

nlohmann::json evaluation_to_json(const Evaluation& e);
nlohmann::json result_to_json(const Problem& problem, const PlanResult& result);

}  // namespace uavplan
