// The paper's section V as functions: table2 (Experiment 1), stages (Experiment 2, Figures 5-6),
// table4 (Experiment 3, Table 4 and Figure 7), scaling (the curse-of-dimension study the paper
// only claims) and all. Each takes ExperimentOptions, runs the registry's planners on seeded
// runs, and writes into the output directory the raw per-run CSV, a summary JSON, the figures
// (through scripts/plots) and report.md with the paper's numbers beside ours. Planners are named
// through the registry only, so the experiments run whatever planners it holds.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "uavplan/model/scenario.hpp"

namespace uavplan {

// One progress report: which experiment, how far, how long so far and how long still to go.
struct ExperimentProgress {
  std::string experiment;    // "table2", "stages", ...
  int experiment_index = 1;  // 1-based position within `all` (1 of 1 otherwise)
  int experiment_count = 1;
  long done = 0;   // runs finished in this experiment
  long total = 0;  // runs planned in this experiment (scaling: an estimate, it stops adaptively)
  double elapsed_s = 0.0;  // since the experiment (or `all`) started
  double eta_s = -1.0;     // estimated seconds left in this experiment; < 0 when unknown
  std::string what;        // the run in hand, e.g. "dpga {"q":3} n=20 run 7"
};

// How the runs of an experiment are shared among processes. Every rank runs the same experiment
// code (the same problems, the same decisions); of each group of runs the experiment plans
// together, run i is planned by rank i mod ranks (batch_job_is_mine, experiment/batch.hpp), and
// `all_gather` hands every rank every rank's records, so each continues from the same table.
// Rank 0 alone writes DIR's files. One process: rank 0 of 1, no gather. The MPI program
// (apps/mpi_main.cpp) supplies the gather; the library itself never links MPI.
struct ExperimentRanks {
  int rank = 0;
  int ranks = 1;
  // Called by every rank at the same point with its text; returns every rank's text, in rank
  // order, on every rank.
  std::function<std::vector<std::string>(const std::string&)> all_gather;
};

struct ExperimentOptions {
  Scenario scenario = Scenario::paper();
  std::string scenario_label = "paper";  // preset name or file name, copied into the CSV
  // Runs per configuration; 0 = each experiment's default (100 for table2, stages and table4,
  // the paper's count), with which `all` finishes in under 15 minutes on a 2-core machine.
  int runs = 0;
  std::uint64_t seed = 1;  // run i draws from derive_seed(seed, {i}), the same for every planner
  int threads = 1;         // lattice build and planner threads; 1 keeps time ratios fair
  std::string out_dir = "results";
  std::vector<int> table2_n = {10, 20};
  std::vector<int> stages_q = {1, 2, 3, 4, 5, 6, 7, 8};
  int table4_q = 4;
  // Scaling: the refinement factor r runs 1, 2, ... up to max_r, and stops after the first size
  // at which the DP (lattice build + search) takes longer than dp_time_limit_s, or before a
  // lattice whose tables would need more than max_lattice_mb.
  double dp_time_limit_s = 30.0;
  int max_r = 8;
  int scaling_runs = 3;  // GA and DPGA runs per size (the DP is deterministic: one run)
  double max_lattice_mb = 3072.0;
  // Memory limit in bytes for each problem's tables and each run (core/budget.hpp); 0 = the
  // default, half of the physical memory. table2 counts the problems it holds together.
  std::uint64_t max_memory_bytes = 0;
  bool plots = true;      // false: data and report only (no python3 needed)
  std::string plots_dir;  // scripts/plots; empty = found next to the executable or the source
  std::string figure_format = "svg";  // png, svg or pdf; PNG is written too (the report's)
  std::function<void(const ExperimentProgress&)> progress;
  // Asked between runs: nonzero (the signal number, e.g. SIGTERM) stops the experiment; the runs
  // so far are written with a report marked interrupted (ExperimentOutput::interrupted_by). The
  // command line sets it from its SIGINT/SIGTERM handler.
  std::function<int()> interrupted;
  // false (--no-timings): every measured time is recorded as 0 (runs.csv, summary.json, the
  // report's tables, the OMPL logs, the data files) and the report's wall time is left out, so
  // that two runs of the same experiment write the same bytes whatever the number of ranks and
  // whether they were resumed. The scaling sweep then stops on --max-r and --max-lattice-mb only.
  bool timings = true;
  // true (--resume): every finished run is kept in DIR/jobs/ (one file a run, written
  // atomically), and a run whose file is there (same experiment, scenario, problem, planner,
  // options, run, seed and timing mode) is read back instead of planned again.
  bool resume = false;
  ExperimentRanks ranks;

  // Throws InputError naming the option (as the command line spells it) on the first bad value.
  void validate() const;
  int runs_or(int fallback) const { return runs > 0 ? runs : fallback; }
};

// What a run of one or more experiments wrote.
struct ExperimentOutput {
  std::string report_md;             // path of report.md
  std::string runs_csv;              // path of runs.csv
  std::string summary_json;          // path of summary.json
  std::vector<std::string> figures;  // PNG and SVG paths written
  nlohmann::json summary;            // the summary.json content
  // Figures that could not be drawn (a plot script failed); the data and report are written
  // regardless, and the command line exits 4 when this is not empty.
  std::vector<std::string> warnings;
  double wall_seconds = 0.0;
  int interrupted_by = 0;  // nonzero: stopped early by ExperimentOptions::interrupted (its value)
  long runs_planned = 0;   // runs planned by this call (every rank's)
  long runs_resumed = 0;   // runs read back from DIR/jobs/ (--resume)
  // Runs that failed (their planner threw: bad options, the memory limit, ...), each "run
  // <experiment> <label>, <variant>, run <k>: <message>". The other runs of the group it
  // belonged to are kept; the experiment stopped after that group, and the report says so.
  std::vector<std::string> failed_runs;
  int failed_exit_code = 0;  // the largest exit code of the failed runs (ExitCode), 0 without
};

// Each writes runs.csv, summary.json, report.md, data/ and figures/ into options.out_dir, every
// file atomically (io/atomic_file.hpp). While it runs, report.md says "in progress" and runs.csv
// is rewritten with the runs completed so far at least every 10 s, so that even a run killed by
// SIGKILL leaves complete files that say what they are.
ExperimentOutput run_table2(const ExperimentOptions& options);
ExperimentOutput run_stages(const ExperimentOptions& options);
ExperimentOutput run_table4(const ExperimentOptions& options);
ExperimentOutput run_scaling(const ExperimentOptions& options);
ExperimentOutput run_all(const ExperimentOptions& options);

// By name: table2, stages, table4, scaling, all; InputError("NAME", ...) otherwise.
// The scenario of the scaling study at refinement factor r: sweep "a" refines rows and levels on
// the same planes (h_y / r, h_z / r, lambda * r), sweep "b" adds planes (h_x / r, L_min / r,
// h_y / r, n - 1 = (n_1 - 1) r); r = 1 is the base scenario.
Scenario scaling_scenario(const Scenario& base, const std::string& sweep, int r);

ExperimentOutput run_experiment(const std::string& name, const ExperimentOptions& options);
const std::vector<std::string>& experiment_names();

// "AMD EPYC (2 logical CPUs)" from /proc/cpuinfo; "unknown" when it cannot be read.
std::string machine_description();

}  // namespace uavplan
