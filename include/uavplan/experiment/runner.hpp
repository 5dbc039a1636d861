// One seeded planner run as the experiments and the benchmarks make it: a planner from the
// registry (made once per name and options, then reused), a request with the caller's seed,
// threads and memory limit, and the record of what came out (the planner's result with the
// evaluator's re-check, the lattice build it shared, and later its gap to the DP optimum). The
// experiments (experiment.hpp) and bench/seed_sweep.cpp run their planners through this, so a
// figure in a report and one from the benchmark come from the same code.
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"

namespace uavplan {

// A planner configuration: registry name, options as passed to make_planner (only the keys
// set), and the label tables and legends show, e.g. "DPGA q=4 (eq. 18)".
struct RunConfig {
  std::string planner;
  nlohmann::json options = nlohmann::json::object();
  std::string label;
};

// One run to make: which problem (shared by the runs of a variant), which configuration, the
// run index within the configuration and an optional wall-time budget. Shares the problem, so a
// job list stays valid on its own.
struct RunJob {
  std::shared_ptr<const Problem> problem;
  std::string variant;  // which problem of the experiment, e.g. "n=20" or "sweep a r=2"
  RunConfig config;
  int run = 0;
  double time_limit_s = std::numeric_limits<double>::infinity();
  CancelToken cancel = {};  // the request's: tripped, run() throws CancelledError
};

struct RunRecord {
  std::string experiment;
  std::string scenario;
  std::string variant;
  int n = 0;
  RunConfig config;
  int run = 0;
  std::uint64_t seed = 0;
  PlanResult result;
  double lattice_s = 0.0;  // build time of the (shared) lattice this run used
  double gap_pct = std::numeric_limits<double>::quiet_NaN();  // to the DP optimum, same problem
  bool optimal = false;
  bool solved() const { return result.status == PlanStatus::solved && result.evaluation.feasible; }
  // eq. 4 of the evaluator's re-check; NaN when not solved.
  double cost() const {
    return solved() ? result.evaluation.cost : std::numeric_limits<double>::quiet_NaN();
  }
  double wall_s() const { return result.wall_seconds; }
  double total_s() const { return lattice_s + result.wall_seconds; }
};

class PlanRunner {
 public:
  // threads and max_memory_bytes go into every request (0 bytes = the library's default).
  explicit PlanRunner(int threads = 1, std::uint64_t max_memory_bytes = 0)
      : threads_(threads), max_memory_bytes_(max_memory_bytes) {}
  // It owns the planners it made: moved, not copied.
  PlanRunner(const PlanRunner&) = delete;
  PlanRunner& operator=(const PlanRunner&) = delete;
  PlanRunner(PlanRunner&&) = default;
  PlanRunner& operator=(PlanRunner&&) = default;
  // Plans job with `seed`; the record's experiment and scenario are left for the caller.
  RunRecord run(const RunJob& job, std::uint64_t seed);

 private:
  int threads_;
  std::uint64_t max_memory_bytes_;
  std::map<std::string, std::unique_ptr<Planner>> planners_;  // by name + options
};

}  // namespace uavplan
