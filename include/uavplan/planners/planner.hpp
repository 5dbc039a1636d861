// The planner contract (after OMPL's planner / problem split): a planner is a stateless object
// configured by its options; plan() takes the shared Problem and a per-call PlanRequest (seed,
// threads, limits) and returns a PlanResult whose trajectory has been re-checked by the
// evaluator.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uavplan/core/cancel.hpp"
#include "uavplan/model/evaluator.hpp"

namespace uavplan {

class Problem;

enum class PlanStatus { solved, infeasible, budget_exhausted };
const char* to_string(PlanStatus status);

struct PlanRequest {
  std::uint64_t seed = 1;  // every stochastic planner draws only from engines seeded by this
  int threads = 1;         // results must not depend on it
  double time_limit_s = std::numeric_limits<double>::infinity();
  // Memory limit in bytes for the planner's own tables and populations (core/budget.hpp); 0 =
  // the default, half of the physical memory. Past it plan() throws MemoryLimitError before
  // allocating.
  std::uint64_t max_memory_bytes = 0;
  // Called now and then on long runs with a fraction done in [0, 1]; empty by default.
  std::function<void(double fraction, const std::string& what)> progress = {};
  // Trip it from any thread to stop the plan: plan() then throws CancelledError within the
  // planner's bounded step (core/cancel.hpp). Copies share the flag.
  CancelToken cancel = {};
};

struct PlanResult {
  std::string planner;
  nlohmann::json options;  // the planner's options as used
  PlanStatus status = PlanStatus::infeasible;
  std::string message;  // reason when not solved; summary otherwise
  Trajectory nodes;
  Evaluation evaluation;  // the evaluator's verdict on nodes (default: none, cost NaN)
  std::uint64_t seed = 0;
  long evaluations = 0;  // edge/cost evaluations or individuals scored, planner-defined
  double wall_seconds = 0.0;
  std::vector<double> history;  // best cost per generation (stochastic planners)
  nlohmann::json details;       // planner-specific figures
  // The one cost: the evaluator's eq. 4 on nodes (NaN without a feasible trajectory). Not a
  // member of its own, so nothing can report another.
  double cost() const { return evaluation.cost; }
};

// What a planner's own search returns (Planner::solve); plan() stamps, times and re-checks it
// into a PlanResult. own_cost is the planner's own eq. 4 sum over nodes (from the model's tables,
// in path order; NaN if it keeps none): plan() compares it with the evaluator's and notes a
// disagreement in the message, and reports only the evaluator's.
struct PlanStep {
  PlanStatus status = PlanStatus::infeasible;
  std::string message;
  Trajectory nodes;
  double own_cost = std::numeric_limits<double>::quiet_NaN();
  long evaluations = 0;
  std::vector<double> history;
  nlohmann::json details;
  nlohmann::json options;  // the options as used, when they differ from options_json() (DPGA)
};

// A finished result as a step, for a planner whose search delegates to another planner's plan():
// status, message, nodes, the evaluator's cost as own_cost, evaluations, history, details.
PlanStep as_step(const PlanResult& result);

// One option of a planner as the registry lists it: its JSON key (also `--opt KEY=VALUE`), its
// default ("auto" when the planner derives it from the problem), its rule and what it does.
struct OptionInfo {
  std::string name;
  nlohmann::json default_value;
  std::string rule;
  std::string help;
};

// What a planner needs from the problem and the request, declared once as a value (the runner,
// the CLI and the bindings read it instead of asking the planner's type).
struct PlannerNeeds {
  bool lattice_tables = true;  // reads Problem::lattice()'s edge tables (false: decides on demand)
  bool seed = false;           // draws random numbers (from PlanRequest::seed only)
  bool threads = false;        // uses PlanRequest::threads (its results still do not depend on it)
};

// The contract as a template method (after pagmo's algorithm wrapper): plan() is not virtual. It
// checks the request, starts the deadline (time limit + cancel token), calls the planner's own
// solve(), and then, whatever the planner did, stamps the name, options and seed, times it,
// re-checks the trajectory with the evaluator (finalize_result) and reports the evaluator's cost.
// A planner implements solve() only.
class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual nlohmann::json options_json() const = 0;
  virtual PlannerNeeds needs() const { return {}; }
  // Throws InputError for a bad request (threads out of range, a negative or NaN time limit),
  // CancelledError when request.cancel is tripped before or during the step, and whatever the
  // step throws (InputError, MemoryLimitError).
  PlanResult plan(const Problem& problem, const PlanRequest& request) const;
  bool needs_lattice_tables() const { return needs().lattice_tables; }

 protected:
  // The planner's own search. Returns status, message, nodes (S..T, or empty), its own cost of
  // them, evaluations, history and details (and options, if the ones used differ from
  // options_json(), as DPGA's resolved stage sizes). Polls deadline.passed() between bounded
  // steps: on it, returns budget_exhausted with "time limit" in the message and the best
  // feasible trajectory so far (or none). Sums costs from the model's tables, in path order.
  virtual PlanStep solve(const Problem& problem, const PlanRequest& request,
                         const Deadline& deadline) const = 0;
};

// Throws InputError("options.<key>", value, "not an option of planner '<planner>'; allowed: ...")
// for the first key of `options` not in `allowed` (or "(it has none)"), and InputError("options")
// when options is not a JSON object. Every from_json and the registry call it, so a misspelt
// key is never silently ignored.
void reject_unknown_options(const nlohmann::json& options, const std::string& planner,
                            const std::vector<OptionInfo>& allowed);

// The evaluator's re-check that plan() runs on every result: evaluates result.nodes into
// result.evaluation and downgrades a "solved" result whose trajectory the evaluator rejects
// (which would be a planner bug) to infeasible with the evaluator's first violation as the
// message; a finite own_cost (the step's own sum) that differs from the evaluator's is noted in
// the message. Public for the tests that judge a hand-made result the way plan() does.
void finalize_result(const Problem& problem, PlanResult& result,
                     double own_cost = std::numeric_limits<double>::quiet_NaN());

}  // namespace uavplan
