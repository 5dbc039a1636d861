// The planner contract's non-virtual entry point (check, time, solve, re-check, one cost) and the
// status names.
#include "uavplan/planners/planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

const char* to_string(PlanStatus status) {
  switch (status) {
    case PlanStatus::solved:
      return "solved";
    case PlanStatus::infeasible:
      return "infeasible";
    case PlanStatus::budget_exhausted:
      return "budget_exhausted";
  }
  return "?";
}

namespace {

void check_request(const PlanRequest& request) {
  if (request.threads > kMaxThreads) {
    throw InputError("threads", std::to_string(request.threads),
                     "must be at most " + std::to_string(kMaxThreads));
  }
  check_thread_stacks(request.threads, "threads");
  if (!(request.time_limit_s >= 0.0)) {
    throw InputError("time_limit_s", format_number(request.time_limit_s),
                     "must be >= 0 (infinity for none)");
  }
}

}  // namespace

PlanResult Planner::plan(const Problem& problem, const PlanRequest& request) const {
  check_request(request);
  request.cancel.throw_if_cancelled(name());
  const Deadline deadline(request.time_limit_s, request.cancel);
  PlanStep step = solve(problem, request, deadline);
  PlanResult result;
  result.wall_seconds = deadline.elapsed_s();
  // A cancelled step returns as if its time limit had passed; the caller asked for no result.
  request.cancel.throw_if_cancelled(name());
  result.planner = name();
  result.options = step.options.is_null() ? options_json() : std::move(step.options);
  result.status = step.status;
  result.message = std::move(step.message);
  result.nodes = std::move(step.nodes);
  result.seed = request.seed;
  result.evaluations = step.evaluations;
  result.history = std::move(step.history);
  result.details = std::move(step.details);
  finalize_result(problem, result, step.own_cost);
  return result;
}

PlanStep as_step(const PlanResult& result) {
  PlanStep step;
  step.status = result.status;
  step.message = result.message;
  step.nodes = result.nodes;
  step.own_cost = result.cost();
  step.evaluations = result.evaluations;
  step.history = result.history;
  step.details = result.details;
  return step;
}

void reject_unknown_options(const nlohmann::json& options, const std::string& planner,
                            const std::vector<OptionInfo>& allowed) {
  if (!options.is_object()) {
    throw InputError("options", options.dump(), "planner options must be a JSON object");
  }
  std::string list;
  for (const OptionInfo& a : allowed) list += (list.empty() ? "" : ", ") + a.name;
  for (auto it = options.begin(); it != options.end(); ++it) {
    // Named, not a structured binding: clang 14 (the sanitizer build) cannot capture one.
    const std::string& key = it.key();
    const nlohmann::json& value = it.value();
    const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                [&](const OptionInfo& a) { return a.name == key; });
    if (!ok) {
      throw InputError("options." + key, value.dump(),
                       "not an option of planner '" + planner + "'" +
                           (list.empty() ? " (it has none)" : "; allowed: " + list));
    }
  }
}

void finalize_result(const Problem& problem, PlanResult& result, double own_cost) {
  result.evaluation = Evaluation{};
  if (result.nodes.empty()) return;
  result.evaluation = evaluate(problem, result.nodes);
  const Evaluation& ev = result.evaluation;
  if (result.status == PlanStatus::solved && !ev.feasible && !ev.certified_rule &&
      !ev.violations.empty() && ev.violations.front().kind == ConstraintKind::source_clearance) {
    // Not a bug: the problem statement's sampled rule judges clearance at the samples only, and the
    // source check found the DEM higher between them.
    result.status = PlanStatus::infeasible;
    result.message =
        "the lattice optimum passes the sampled clearance rule "
        "(constraints.clearance_check \"sampled\") but dips below the clearance over "
        "the source DEM: " +
        ev.violations.front().message + "; the certified rule (the default) plans clear of it";
    return;
  }
  if (result.status == PlanStatus::solved && !result.evaluation.feasible) {
    result.status = PlanStatus::infeasible;
    result.message =
        "internal error: planner returned a trajectory the evaluator rejects: " +
        (result.evaluation.violations.empty() ? std::string("?")
                                              : result.evaluation.violations.front().message);
  }
  if (result.status == PlanStatus::solved && std::isfinite(own_cost) &&
      std::abs(own_cost - result.evaluation.cost) > 1e-9 * std::max(1.0, std::abs(own_cost))) {
    result.message += " (warning: planner cost " + std::to_string(own_cost) +
                      " differs from evaluator cost " + std::to_string(result.evaluation.cost) +
                      ")";
  }
}

}  // namespace uavplan
