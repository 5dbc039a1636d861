// What an experiment works through: the Context ties the runner (planners from the registry,
// one Problem per lattice, seeded runs in order, progress with an estimate of the time left),
// the run table (run_table.hpp: records, gaps, group summaries, runs.csv) and the report
// (report.hpp: sections, figures, summary.json, report.md) of one `uavplan experiment` call.
#pragma once

#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "experiment/report.hpp"
#include "experiment/run_table.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/experiment/runner.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan::detail {

// Thrown by Context::run_jobs when ExperimentOptions::interrupted asks to stop; caught by the
// experiment runner, which then writes what it has.
struct Interrupted {
  int signal_number = 0;
};

// Thrown by Context::run_jobs, on every rank alike, after a group of runs of which some failed
// (their planner threw): the others are in the table; the experiment runner writes what it has
// and reports these (ExperimentOutput::failed_runs).
struct RunsFailed {
  std::vector<std::string> messages;  // "<experiment> <label>, <variant>, run <k> failed: ..."
  int exit_code = 0;                  // the largest
};

// What became of one run on the rank that planned it, or read it back (--resume).
struct RunOutcome {
  std::size_t index = 0;  // in the group of runs
  bool resumed = false;
  std::optional<RunRecord> record;  // none: failed
  int exit_code = 0;
  std::string error;  // when failed: "<experiment> <label>, <variant>, run <k> failed: ..."
};

class Context {
 public:
  Context(const ExperimentOptions& options, std::vector<std::string> experiments);

  const ExperimentOptions& options() const { return options_; }
  const std::string& out_dir() const { return out_dir_; }
  // Rank 0 writes DIR's files; the other ranks only plan their share (ExperimentRanks).
  bool writer() const { return options_.ranks.rank == 0; }
  // The problem's lattice build time, 0 under --no-timings.
  double lattice_seconds(const Problem& problem) const;
  // A data file (writer only); under --no-timings without its "*_seconds" keys.
  void write_data(const std::string& path, const nlohmann::json& j) const;
  std::string data_path(const std::string& file) const;
  std::string earlier_data_list() const;  // the names in earlier_data_, `quoted`, at most 20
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
  // Runs the jobs (this rank's share of them, ExperimentRanks), appends one record per job in
  // job order on every rank and returns their indices. RunsFailed after the group when a run
  // failed, Interrupted when a rank was asked to stop.
  std::vector<std::size_t> run_jobs(const std::vector<RunJob>& jobs);

  // The run table, seen from the current experiment.
  void assign_gaps() { table_.assign_gaps(experiment_); }
  std::vector<RunRecord>& records() { return table_.records(); }
  std::vector<const RunRecord*> select(const std::string& variant, const RunConfig& config) const {
    return table_.select(experiment_, variant, config);
  }
  double dp_optimum(const std::string& variant) const {
    return table_.dp_optimum(experiment_, variant);
  }

  // The report.
  nlohmann::json& summary(const std::string& experiment) { return report_.summary(experiment); }
  void add_section(std::string markdown) { report_.add_section(std::move(markdown)); }
  bool plotting() const { return report_.plotting(); }
  void plot(const std::string& script, const std::vector<std::string>& args,
            const std::vector<std::string>& figures);
  const PlotEnvironment& plot_env() const { return report_.plot_env(); }
  void add_figures(const std::vector<std::string>& paths) { report_.add_figures(paths); }
  std::string figure_md(const std::string& base, const std::string& caption) const {
    return report_.figure_md(base, caption);
  }

  // Writes runs.csv, summary.json and report.md from what has been gathered.
  ExperimentOutput finish();
  // benchmark_<experiment>.log for each experiment of the run (OMPL's format).
  void write_ompl_logs() const;
  // Marks the output as stopped by a signal (report title and warning) before finish().
  void mark_interrupted(int signal_number, const std::string& experiment) {
    report_.mark_interrupted(signal_number, experiment, table_.size());
  }
  // Before finish() after an error: the report says which experiment stopped and why.
  void add_warning(std::string text) { report_.add_warning(std::move(text)); }

 private:
  RunOutcome run_one(const RunJob& job, std::size_t index);
  // Every rank's outcomes of a group, in job order, on every rank; `stop` becomes the first
  // rank's nonzero stop signal.
  std::vector<RunOutcome> exchange(std::vector<RunOutcome> mine, const std::vector<RunJob>& jobs,
                                   int& stop);
  void add_outcome(RunOutcome& outcome, std::vector<std::size_t>& indices, RunsFailed& failed);
  double wall_seconds() const { return options_.timings ? clock_.seconds() : 0.0; }
  ExperimentProgress progress_now() const;  // where the current experiment stands
  void report_progress(const std::string& what);
  void report_run(const RunJob& job, const std::vector<RunJob>& jobs, std::size_t next);
  // runs.csv with the runs so far, when the last such write is older than 10 s.
  void checkpoint(bool force);
  double estimate_left(const std::vector<RunJob>& jobs, std::size_t next) const;
  static std::string group_key(const RunJob& job);

  const ExperimentOptions& options_;
  std::vector<std::string> experiments_;
  std::string out_dir_;
  // Files in data/ that an earlier run into this folder left and this run has not (yet) written
  // (data_path removes a name as this run claims it): the reports name them, so that a run killed
  // over an old folder does not pass the old data off as its own.
  mutable std::set<std::string> earlier_data_;
  PlanRunner runner_;
  RunTable table_;
  ExperimentReport report_;
  Stopwatch clock_;
  double last_checkpoint_s_ = 0.0;
  long runs_planned_ = 0;
  long runs_resumed_ = 0;
  // Progress state of the current experiment.
  std::string experiment_;
  int experiment_index_ = 0;
  long total_ = 0;
  long done_ = 0;
  double begun_s_ = 0.0;
  double done_seconds_ = 0.0;  // wall time of the finished runs (planner + overhead)
  std::map<std::string, std::pair<double, long>> group_time_;  // key -> (seconds, runs)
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
