// What the experiments share: the seeded job runner (planners from the registry, one Problem per
// lattice, progress with an estimate of the time left), the per-run records that become
// runs.csv, summary statistics, markdown helpers and the files written at the end.
#pragma once

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uavplan/core/timer.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"

namespace uavplan::detail {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Config {
  std::string planner;     // registry name
  nlohmann::json options;  // as passed to make_planner (only the keys set)
  std::string label;       // for tables and legends, e.g. "DPGA q=4 (eq. 18)"
};

struct RunRecord {
  std::string experiment;
  std::string scenario;
  std::string variant;  // which problem of the experiment, e.g. "n=20" or "sweep a r=2"
  int n = 0;
  Config config;
  int run = 0;
  std::uint64_t seed = 0;
  PlanResult result;
  double lattice_s = 0.0;  // build time of the (shared) lattice this run used
  double gap_pct = kNaN;   // to the DP optimum of the same problem
  bool optimal = false;
  bool solved() const { return result.status == PlanStatus::solved && result.evaluation.feasible; }
  double cost() const { return solved() ? result.evaluation.cost : kNaN; }
  double wall_s() const { return result.wall_seconds; }
  double total_s() const { return lattice_s + result.wall_seconds; }
};

struct Job {
  const Problem* problem = nullptr;
  std::string variant;
  Config config;
  int run = 0;
  double time_limit_s = std::numeric_limits<double>::infinity();
};

// Median, mean, quantile of the finite values; NaN when there are none.
double median(std::vector<double> v);
double mean(const std::vector<double>& v);
double min_of(const std::vector<double>& v);
double max_of(const std::vector<double>& v);
// Wilson score interval (95 %) of k successes in n trials.
std::pair<double, double> wilson(long k, long n);

// "-" for NaN, else fixed with `digits` decimals.
std::string fmt(double v, int digits);
std::string pct(double v, int digits = 2);  // "6.35 %"
std::string md_table(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows);
nlohmann::json finite_or_null(double v);

// Summary figures of a group of runs of one configuration on one problem.
nlohmann::json group_summary(const std::vector<const RunRecord*>& runs);

class Context {
 public:
  Context(const ExperimentOptions& options, std::vector<std::string> experiments);

  const ExperimentOptions& options() const { return options_; }
  const std::string& out_dir() const { return out_dir_; }
  std::string data_path(const std::string& file) const;
  std::string figure_base(const std::string& stem) const;  // without extension

  std::uint64_t run_seed(int run) const;
  // held_bytes: memory already held by problems the caller keeps alive; the memory limit
  // (ExperimentOptions::max_memory_bytes) covers them and this one together.
  std::unique_ptr<Problem> build_problem(const Scenario& scenario, double held_bytes = 0.0) const;
  // --table4-q must fit the problem (q <= n - 1): refused with the allowed range, not clamped.
  void require_table4_q(const Problem& problem) const;

  // Starts an experiment (for progress): `total` runs are expected (an estimate is fine).
  void begin(const std::string& experiment, long total);
  void add_to_total(long more) { total_ += more; }
  // Runs the jobs in order, appends one record per job and returns their indices.
  std::vector<std::size_t> run_jobs(const std::vector<Job>& jobs);
  // Gap and optimality of every record of the current experiment, per variant, against the
  // solved DP record of that variant.
  void assign_gaps();
  std::vector<RunRecord>& records() { return records_; }
  std::vector<const RunRecord*> select(const std::string& variant, const Config& config) const;
  // DP optimum of a variant of the current experiment, NaN when the DP did not solve it.
  double dp_optimum(const std::string& variant) const;

  nlohmann::json& summary(const std::string& experiment) { return summary_[experiment]; }
  void add_section(std::string markdown) { sections_.push_back(std::move(markdown)); }
  bool plotting() const { return plot_env_.has_value(); }
  // Runs a plot script; `figures` are the bases (no extension) it writes as .png and .svg.
  void plot(const std::string& script, const std::vector<std::string>& args,
            const std::vector<std::string>& figures);
  const PlotEnvironment& plot_env() const { return *plot_env_; }
  void add_figures(const std::vector<std::string>& paths);
  // Markdown image line for a figure base, relative to report.md.
  std::string figure_md(const std::string& base, const std::string& caption) const;

  // Writes runs.csv, summary.json and report.md from what has been gathered.
  ExperimentOutput finish();
  // Before finish() after an error: the report says which experiment stopped and why.
  void add_warning(std::string text) { warnings_.push_back(std::move(text)); }

 private:
  void report_progress(const std::string& what);
  double estimate_left(const std::vector<Job>& jobs, std::size_t next) const;
  static std::string group_key(const Job& job);

  const ExperimentOptions& options_;
  std::vector<std::string> experiments_;
  std::string out_dir_;
  std::optional<PlotEnvironment> plot_env_;
  Stopwatch clock_;
  std::vector<RunRecord> records_;
  nlohmann::json summary_ = nlohmann::json::object();
  std::vector<std::string> sections_;
  std::vector<std::string> figures_;
  std::vector<std::string> warnings_;
  // Progress state of the current experiment.
  std::string experiment_;
  int experiment_index_ = 0;
  long total_ = 0;
  long done_ = 0;
  double begun_s_ = 0.0;
  double done_seconds_ = 0.0;  // wall time of the finished runs (planner + overhead)
  std::map<std::string, std::pair<double, long>> group_time_;  // key -> (seconds, runs)
};

// Paper values as printed (section V), for the report tables.
struct PaperNumbers {
  // Table 2: two runs per n.
  static constexpr double dp_value_n10 = 32.99, dp_value_n20 = 37.51;
  static constexpr double dp_time_n10[2] = {2.71, 3.24};
  static constexpr double dp_time_n20[2] = {12.09, 11.68};
  static constexpr double ga_value_n10[2] = {32.99, 36.18};
  static constexpr double ga_time_n10[2] = {2.53, 3.15};
  static constexpr double ga_value_n20[2] = {45.76, 39.89};
  static constexpr double ga_time_n20[2] = {4.17, 3.94};
  // Table 4.
  static constexpr double t4_dp_value = 37.51, t4_dp_time = 11.68;
  static constexpr double t4_ga_value = 39.89, t4_ga_time = 3.94;
  static constexpr double t4_dpga_value = 37.64, t4_dpga_time = 3.73;
  static constexpr const char* machine = "Intel Core i7-8700 CPU @ 3.20 GHz, 8 GB";
};

// The scaling report's sentence on where the fitted search-time lines of the DP and DPGA
// (log time = a + b log edges) cross, set against what was measured: DPGA faster at
// `dpga_faster` of `compared` sizes whose candidate edges span [edges_min, edges_max].
std::string crossing_sentence(double b_dp, double a_dp, double b_dpga, double a_dpga,
                              double edges_min, double edges_max, int dpga_faster, int compared);

void table2(Context& ctx);
void stages(Context& ctx);
void table4(Context& ctx);
void scaling(Context& ctx);

}  // namespace uavplan::detail
