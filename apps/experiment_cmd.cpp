// `uavplan experiment`: runs the paper's section V experiments (and the scaling study) through
// the library and prints where it wrote them. SIGINT/SIGTERM stop it between runs with complete
// files; the exit code is then 128 + the signal, the shell's convention. `uavplan-mpi experiment`
// is the same command with the runs shared among MPI ranks (ExperimentRanks): rank 0 prints and
// writes, every rank returns the same exit code.
#include "experiment_cmd.hpp"

#include <signal.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/experiment/experiment.hpp"

namespace uavplan::cli {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

// The first signal asks the experiment to stop between runs; a second ends the process at once.
void on_stop_signal(int sig) {
  if (g_stop_signal != 0) {
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_stop_signal = sig;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct ExperimentArgs {
  ScenarioSource scenario;
  std::string name;
  ExperimentOptions options;
  bool no_plots = false;
  std::string format = "svg";
  bool quiet = false;
  bool progress_log = false;
  bool no_timings = false;
  std::string max_memory;
};

// On a terminal one line rewritten in place; otherwise nothing, unless asked (--progress): then
// a line every 15 s and at each experiment's start, so that a long run in a log is visibly alive
// without flooding it.
std::function<void(const ExperimentProgress&)> make_experiment_progress(bool quiet, bool log) {
  const bool tty = stderr_is_terminal();
  if (quiet || (!tty && !log)) return {};
  auto last = std::make_shared<double>(-1e9);
  auto last_experiment = std::make_shared<std::string>();
  return [tty, last, last_experiment](const ExperimentProgress& p) {
    const bool fresh = p.experiment != *last_experiment;
    if (!fresh && p.elapsed_s - *last < (tty ? 0.2 : 15.0)) return;
    *last = p.elapsed_s;
    *last_experiment = p.experiment;
    std::string line = "[" + std::to_string(p.experiment_index) + "/" +
                       std::to_string(p.experiment_count) + " " + p.experiment + "] run " +
                       std::to_string(p.done) + "/" + std::to_string(p.total) + ", elapsed " +
                       duration(p.elapsed_s) + ", left in " + p.experiment + " ~" +
                       duration(p.eta_s) + " (" + p.what + ")";
    if (tty) {
      std::fprintf(stderr, "\r\033[K%s", line.c_str());
    } else {
      std::fprintf(stderr, "%s\n", line.c_str());
    }
    std::fflush(stderr);
  };
}

void print_outputs(const ExperimentArgs& args, const ExperimentOutput& out) {
  std::cout << "experiment " << args.name << " done"
            << (args.no_timings ? std::string() : " in " + format_fixed(out.wall_seconds, 1) + " s")
            << "\nreport     " << out.report_md << "\nruns       " << out.runs_csv
            << "\nsummary    " << out.summary_json << '\n';
  if (args.options.resume) {
    std::cout << "planned    " << out.runs_planned << " runs now, " << out.runs_resumed
              << " already done\n";
  }
  for (const std::string& f : out.figures) std::cout << "figure     " << f << '\n';
}

int run_experiment_cmd(ExperimentArgs& args, const ExperimentRanks& ranks) {
  ExperimentOptions& o = args.options;
  const bool root = ranks.rank == 0;
  o.max_memory_bytes = memory_limit(args.max_memory);
  o.scenario = load_scenario(args.scenario);
  o.scenario_label = args.scenario.file.empty()
                         ? args.scenario.preset
                         : std::filesystem::path(args.scenario.file).filename().string();
  o.plots = !args.no_plots;
  o.figure_format = args.format;
  o.timings = !args.no_timings;
  o.ranks = ranks;
  o.progress = make_experiment_progress(args.quiet || !root, args.progress_log);
  install_stop_handlers();
  o.interrupted = [] { return static_cast<int>(g_stop_signal); };
  const ExperimentOutput out = run_experiment(args.name, o);
  if (o.progress && stderr_is_terminal()) std::fprintf(stderr, "\r\033[K");
  if (root && !args.quiet) print_outputs(args, out);
  if (out.interrupted_by != 0) {
    if (root) {
      std::cerr << "interrupted by signal " << out.interrupted_by << "; " << out.runs_csv
                << " holds the runs completed so far, " << out.report_md
                << " is marked interrupted\n";
    }
    return 128 + out.interrupted_by;
  }
  if (!out.failed_runs.empty()) {
    // As a batch's failed job: named with its reason; the others' runs are in the files.
    if (root) {
      for (const std::string& f : out.failed_runs) std::cerr << "run " << f << '\n';
    }
    return out.failed_exit_code;
  }
  // Figures that could not be drawn: the data and report are written, the tool failed.
  for (const std::string& w : out.warnings) std::cerr << "error: " << w << '\n';
  return exit_code(out.warnings.empty() ? ExitCode::ok : ExitCode::tool);
}

void add_run_options(CLI::App* cmd, ExperimentArgs& exp) {
  cmd->add_option("NAME", exp.name, "table2, stages, table4, scaling or all")
      ->required()
      ->check(CLI::IsMember(experiment_names()));
  add_scenario_options(cmd, exp.scenario);
  cmd->add_option("--runs", exp.options.runs,
                  "Seeded runs per configuration for table2, stages and table4 (default "
                  "100 each)")
      ->type_name("R")
      ->check(at_least(1));
  cmd->add_option("--seed", exp.options.seed, "Base seed; run i uses derive_seed(S, {i})")
      ->type_name("S")
      ->capture_default_str()
      ->check(seed_value());
  cmd->add_option("--threads", exp.options.threads,
                  "Threads per run (lattice build and planner); runs go one at a time. 1 "
                  "keeps the time ratios between planners fair")
      ->type_name("T")
      ->capture_default_str()
      ->check(in_range(1, kMaxThreads));
  add_memory_option(cmd, exp.max_memory);
  cmd->add_option("--out", exp.options.out_dir, "Output directory (created)")
      ->type_name("DIR")
      ->capture_default_str();
}

void add_study_options(CLI::App* cmd, ExperimentOptions& o) {
  cmd->add_option("--table2-n", o.table2_n, "Node counts of table2 (n >= 3)")
      ->type_name("N,...")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--stages-q", o.stages_q, "Stage counts of stages (q >= 1)")
      ->type_name("Q,...")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--table4-q", o.table4_q, "DPGA stages in table4 and scaling")
      ->type_name("Q")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--dp-time-limit", o.dp_time_limit_s,
                  "scaling: stop a sweep after the first size where the DP (lattice build + "
                  "search) takes longer, in seconds")
      ->type_name("SEC")
      ->capture_default_str();
  cmd->add_option("--max-r", o.max_r, "scaling: largest refinement factor r")
      ->type_name("R")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--scaling-runs", o.scaling_runs, "scaling: GA and DPGA runs per size")
      ->type_name("R")
      ->capture_default_str()
      ->check(at_least(1));
  cmd->add_option("--max-lattice-mb", o.max_lattice_mb,
                  "scaling: do not build a lattice whose tables would need more (estimated)")
      ->type_name("MB")
      ->capture_default_str();
}

}  // namespace

Subcommand add_experiment_command(CLI::App& app, ExperimentRanks ranks) {
  auto args = std::make_shared<ExperimentArgs>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "Run the paper's section V experiments and write DIR/report.md (paper numbers beside "
      "ours), DIR/runs.csv (one row per run), DIR/summary.json, DIR/data/ and DIR/figures/ (PNG "
      "+ SVG via python3-matplotlib). NAME: table2 (DP and GA at n = 10 and 20 as the paper, more "
      "with --table2-n; "
      "default 100 runs), stages (DPGA q = 1..8, fixed and eq. 18 budgets; default 100 runs, as "
      "the "
      "paper), table4 (DP, GA, DPGA q = 4, Figures 1 and 7, convergence; default 100 runs), "
      "scaling (two refinement sweeps r = 1..8 until the DP passes --dp-time-limit; 3 runs per "
      "size), all (the four; the defaults are sized to finish in under 15 minutes on a 2-core "
      "machine, the time is measured and printed). Progress on stderr.");
  add_run_options(cmd, *args);
  add_study_options(cmd, args->options);
  cmd->add_option("--format", args->format,
                  "Figures as png, svg or pdf (PNG is always written too, for the report); "
                  "sized for a 3.5 in column or a 7 in page at 8-9 pt text")
      ->capture_default_str()
      ->check(CLI::IsMember({"png", "svg", "pdf"}));
  cmd->add_flag("--no-plots", args->no_plots,
                "Write data and report only (no python3/matplotlib needed)");
  cmd->add_flag("--quiet", args->quiet, "No progress on stderr and no summary on stdout");
  cmd->add_flag("--no-timings", args->no_timings,
                "Record every measured time as 0 (runs.csv, summary.json, report, logs, data): "
                "runs of the same experiment then write the same bytes, whatever the number of "
                "MPI ranks and whether resumed; the scaling sweep stops on --max-r and "
                "--max-lattice-mb only");
  cmd->add_flag("--resume", args->options.resume,
                "Keep every finished run in DIR/jobs/ and take the runs found there instead of "
                "planning them again (run the same command after a kill)");
  cmd->add_flag("--progress", args->progress_log,
                "Progress lines on stderr also when it is not a terminal (a log: one line every "
                "15 s); on a terminal one line with elapsed and time left is always shown");
  return {cmd, [args, ranks] { return run_experiment_cmd(*args, ranks); }};
}

Subcommand add_experiment_command(CLI::App& app) {
  return add_experiment_command(app, ExperimentRanks{});
}

}  // namespace uavplan::cli
