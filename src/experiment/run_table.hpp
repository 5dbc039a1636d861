// The run table of an experiment: every run's record (what becomes runs.csv), the gaps to the DP
// optimum of the same problem, and the typed summary of a group of runs (one configuration on
// one problem) that the report tables and summary.json are made from.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "uavplan/experiment/runner.hpp"

namespace uavplan::detail {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Median, mean, min and max of the finite values; NaN when there are none.
double median(std::vector<double> v);
double mean(const std::vector<double>& v);
double min_of(const std::vector<double>& v);
double max_of(const std::vector<double>& v);
// Wilson score interval (95 %) of k successes in n trials.
std::pair<double, double> wilson(long k, long n);

// Summary figures of a group of runs. Costs are eq. 4 of the solved runs, gaps in percent to
// the DP optimum, times in seconds (search = the planner alone, total = with the lattice build).
// NaN where nothing was measured (no solved run, no DP optimum to compare with).
struct GroupSummary {
  long runs = 0;
  long solved = 0;
  double best = kNaN, mean = kNaN, median = kNaN, worst = kNaN;
  double gap_best_pct = kNaN, gap_mean_pct = kNaN, gap_median_pct = kNaN, gap_worst_pct = kNaN;
  // Runs that reached the optimum and the probability with its 95 % interval; absent (NaN)
  // when no run has a gap.
  std::optional<long> optimal_runs;
  double p_optimal = kNaN, p_optimal_low = kNaN, p_optimal_high = kNaN;
  double median_s = kNaN, mean_s = kNaN, min_s = kNaN, max_s = kNaN;
  double median_total_s = kNaN;
  double median_evaluations = kNaN;
  // Of the group's first run; absent for an empty group.
  std::optional<RunConfig> config;
  nlohmann::json options_used;
  double lattice_s = kNaN;

  bool all_optimal() const { return optimal_runs && *optimal_runs == runs; }
};
GroupSummary group_summary(const std::vector<const RunRecord*>& runs);
// summary.json's form: NaN as null, the configuration keys only for a non-empty group.
nlohmann::json to_json(const GroupSummary& g);
nlohmann::json finite_or_null(double v);

class RunTable {
 public:
  void add(RunRecord record) { records_.push_back(std::move(record)); }
  std::vector<RunRecord>& records() { return records_; }
  const std::vector<RunRecord>& records() const { return records_; }
  std::size_t size() const { return records_.size(); }

  std::vector<const RunRecord*> select(const std::string& experiment, const std::string& variant,
                                       const RunConfig& config) const;
  // DP optimum of a variant of an experiment, NaN when the DP did not solve it.
  double dp_optimum(const std::string& experiment, const std::string& variant) const;
  // Gap and optimality of every record of the experiment, per variant, against the solved DP
  // record of that variant.
  void assign_gaps(const std::string& experiment);
  // runs.csv: one row per run, the header first.
  std::string csv_text() const;

 private:
  std::vector<RunRecord> records_;
};

}  // namespace uavplan::detail
