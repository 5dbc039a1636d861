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
  // Called now and then on long runs with a fraction done in [0, 1]; may be empty.
  std::function<void(double fraction, const std::string& what)> progress;
};

struct PlanResult {
  std::string planner;
  nlohmann::json options;  // the planner's options as used
  PlanStatus status = PlanStatus::infeasible;
  std::string message;  // reason when not solved; summary otherwise
  Trajectory nodes;
  Evaluation evaluation;                                   // the evaluator's verdict on nodes
  double cost = std::numeric_limits<double>::quiet_NaN();  // the planner's own figure
  std::uint64_t seed = 0;
  long evaluations = 0;  // edge/cost evaluations or individuals scored, planner-defined
  double wall_seconds = 0.0;
  std::vector<double> history;  // best cost per generation (stochastic planners)
  nlohmann::json details;       // planner-specific figures
};

// One option of a planner as the registry lists it: its JSON key (also `--opt KEY=VALUE`), its
// default ("auto" when the planner derives it from the problem), its rule and what it does.
struct OptionInfo {
  std::string name;
  nlohmann::json default_value;
  std::string rule;
  std::string help;
};

class Planner {
 public:
  virtual ~Planner() = default;
  virtual std::string name() const = 0;
  virtual nlohmann::json options_json() const = 0;
  virtual PlanResult plan(const Problem& problem, const PlanRequest& request) const = 0;
  // Whether plan() reads the lattice's edge tables (Problem::lattice()); a planner that decides
  // edges on demand returns false, and the problem can then be built without them.
  virtual bool needs_lattice_tables() const { return true; }
};

// Shared head of every plan(): a result carrying the planner's name, its options as used and the
// request's seed.
PlanResult make_result(const Planner& planner, const PlanRequest& request);

// Shared tail of every plan(): runs the evaluator on result.nodes, and downgrades a "solved"
// result whose trajectory the evaluator rejects (which would be a planner bug) to infeasible
// with the evaluator's first violation as the message.
void finalize_result(const Problem& problem, PlanResult& result);

}  // namespace uavplan
