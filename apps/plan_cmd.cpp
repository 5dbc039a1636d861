// `uavplan plan`: builds the problem, runs one planner (and optionally the continuous
// refinement), writes the requested files and prints the library's plan report. Exit 0 solved,
// 1 no feasible trajectory or budget exhausted (the reason on stderr).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>

#include "cli.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/report.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/io/trajectory_csv.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan::cli {

namespace {

using nlohmann::json;

struct PlanArgs {
  ScenarioSource scenario;
  std::string algo = "astar";
  std::uint64_t seed = 1;
  int threads = 0;
  double time_limit_s = std::numeric_limits<double>::infinity();
  std::optional<int> q;
  std::vector<std::string> opts;
  std::string out_json;
  std::string out_csv;
  std::string plot_dir;
  bool refine = false;
  std::optional<double> refine_angle_margin_deg;  // RefineOptions::angle_margin_deg
  std::optional<double> refine_trust_km;          // RefineOptions::trust_radius_km
  bool certified_edges = false;
  bool no_prune = false;
  bool quiet = false;
  std::string max_memory;
};

// --opt values are JSON when they parse as JSON, so that numbers and booleans arrive typed;
// anything else (a bare word such as a strategy name) is taken as a string rather than refused.
json planner_options(const PlanArgs& args) {
  json options = json::object();
  if (args.q) options["q"] = *args.q;
  for (const std::string& opt : args.opts) {
    const auto eq = opt.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--opt", opt, "expected KEY=VALUE");
    const std::string key = opt.substr(0, eq);
    const std::string text = opt.substr(eq + 1);
    if (options.contains(key)) {
      throw InputError("--opt", opt,
                       key == "q" && args.q ? "q is already given by --q" : "key given twice");
    }
    JsonReadOptions read;
    read.discard_syntax_errors = true;
    json value = read_json(text, "--opt " + key, read);
    options[key] = value.is_discarded() ? json(text) : value;
  }
  return options;
}

// Progress goes to stderr and only to a terminal: a redirected stderr (a log, a CI job) should
// hold the messages that matter, not a stream of carriage returns.
std::function<void(double, const std::string&)> make_progress(bool quiet) {
  if (quiet || !stderr_is_terminal()) return {};
  auto last = std::make_shared<double>(-1.0);
  auto clock = std::make_shared<Stopwatch>();
  return [last, clock](double fraction, const std::string& what) {
    const double now = clock->seconds();
    if (now - *last < 0.2 && fraction < 1.0) return;
    *last = now;
    // The time left, extrapolated from this phase's rate once 2 % is done and a second has
    // passed (earlier the rate is mostly start-up).
    const std::string left = fraction >= 0.02 && fraction < 1.0 && now >= 1.0
                                 ? ", ~" + duration(now * (1.0 - fraction) / fraction) + " left"
                                 : "";
    std::fprintf(stderr, "\r\033[K[%3.0f%%] %s (%s elapsed%s)", 100.0 * fraction, what.c_str(),
                 duration(now).c_str(), left.c_str());
    if (fraction >= 1.0) std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  };
}

// Planners may already lead their message with the verdict; saying it twice reads as a bug.
std::string with_prefix(const std::string& prefix, const std::string& message) {
  return message.starts_with(prefix) ? message : prefix + message;
}

// A bad option, a missing matplotlib or an unwritable output fails before the (possibly long)
// lattice build and planning, not after them.
void check_before_planning(const PlanArgs& args, const RefineOptions& refine_options) {
  if (!args.out_json.empty()) check_output_file(args.out_json, "--out");
  if (!args.out_csv.empty()) check_output_file(args.out_csv, "--csv");
  if (!args.plot_dir.empty()) {
    find_plot_environment();
    check_output_dir(args.plot_dir, "--plot");
  }
  // Its limits against the scenario are checked by refine().
  refine_options.validate();
}

// --plot: DIR/result.json (for `uavplan plot` and `export` later) and the figures of the
// reported trajectory, drawn from the problem in memory.
std::vector<std::string> plot_into(const std::string& dir, const Problem& problem,
                                   const PlanResult& result, const RefineResult* refined) {
  const Trajectory& nodes = refined ? refined->nodes : result.nodes;
  if (nodes.empty()) {
    std::cerr << "note: no trajectory to plot into " << dir << '\n';
    return {};
  }
  write_json_file((std::filesystem::path(dir) / "result.json").string(),
                  result_to_json(problem, result, refined));
  const Evaluation& e = refined ? refined->evaluation : result.evaluation;
  NamedTrajectory tr{result.planner, nodes, std::isfinite(e.cost) ? e.cost : std::nan("")};
  return plot_trajectory_and_terrain(find_plot_environment(), problem, tr, dir, "result");
}

int plan_exit(const PlanResult& result) {
  switch (result.status) {
    case PlanStatus::solved:
      return exit_code(ExitCode::ok);
    case PlanStatus::infeasible:
      std::cerr << with_prefix("no feasible trajectory: ", result.message) << '\n';
      return exit_code(ExitCode::no_solution);
    case PlanStatus::budget_exhausted:
      std::cerr << with_prefix("budget exhausted: ", result.message) << '\n';
      return exit_code(ExitCode::no_solution);
  }
  return exit_code(ExitCode::internal);
}

int run_plan(const PlanArgs& args) {
  const Scenario scenario = load_scenario(args.scenario);
  const std::unique_ptr<Planner> planner = make_planner(args.algo, planner_options(args));
  RefineOptions refine_options;
  if (args.refine_angle_margin_deg) refine_options.angle_margin_deg = *args.refine_angle_margin_deg;
  if (args.refine_trust_km) refine_options.trust_radius_km = *args.refine_trust_km;
  check_before_planning(args, refine_options);
  const int threads = resolve_threads(args.threads);
  ProblemOptions problem_options;
  problem_options.threads = threads;
  problem_options.certified_edges = args.certified_edges;
  problem_options.prune_unreachable = !args.no_prune;
  problem_options.progress = make_progress(args.quiet);
  // A planner that decides edges on demand does not need the tables; building them would be
  // most of the work (docs/planners.md, "astar").
  problem_options.lattice_tables = planner->needs_lattice_tables();
  problem_options.max_memory_bytes = memory_limit(args.max_memory);
  const Problem problem = Problem::build(scenario, problem_options);
  // Warnings go to stderr even with --quiet: they qualify the result, like errors do.
  for (const std::string& w : problem.warnings()) std::cerr << "warning: " << w << '\n';

  PlanRequest request;
  request.seed = args.seed;
  request.threads = threads;
  request.time_limit_s = args.time_limit_s;
  request.max_memory_bytes = problem_options.max_memory_bytes;
  request.progress = make_progress(args.quiet);
  const PlanResult result = planner->plan(problem, request);
  if (request.progress) request.progress(1.0, "");
  // --refine: the refined trajectory is then the one reported (the result file's top level,
  // --csv and --plot carry it; the planner's path is kept under "lattice_path").
  std::optional<RefineResult> refined;
  if (args.refine && !result.nodes.empty()) refined = refine(problem, result.nodes, refine_options);
  const RefineResult* reported_refined = refined ? &*refined : nullptr;
  const Trajectory& reported_nodes = refined ? refined->nodes : result.nodes;

  if (!args.out_json.empty()) {
    write_json_file(args.out_json, result_to_json(problem, result, reported_refined));
  }
  if (!args.out_csv.empty()) {
    if (reported_nodes.empty()) {
      // A CSV of an earlier run must not stay beside this run's result as if it were its path.
      std::error_code ec;
      const bool removed = args.out_csv != "-" &&
                           std::filesystem::is_regular_file(args.out_csv, ec) &&
                           std::filesystem::remove(args.out_csv, ec);
      std::cerr << "note: no trajectory to write to " << args.out_csv
                << (removed ? " (the previous file there is removed)" : "") << '\n';
    } else {
      write_trajectory_csv(args.out_csv, reported_nodes);
    }
  }
  PlanReportExtras report{refined, threads, {}};
  if (!args.plot_dir.empty()) {
    report.figures = plot_into(args.plot_dir, problem, result, reported_refined);
  }
  // A file written to standard output (--out -) keeps it to itself; the report goes to stderr.
  const auto is_stdout = [](const std::string& p) { return p == "-" || p == "/dev/stdout"; };
  const bool stdout_taken = is_stdout(args.out_json) || is_stdout(args.out_csv);
  if (!args.quiet) (stdout_taken ? std::cerr : std::cout) << full_report(problem, result, report);
  return plan_exit(result);
}

void add_plan_options(CLI::App* cmd, PlanArgs& plan) {
  std::vector<std::string> algo_names;
  for (const PlannerEntry& p : planner_registry()) algo_names.push_back(p.name);
  add_scenario_options(cmd, plan.scenario);
  cmd->add_option("--algo", plan.algo, "Planner (see `uavplan planners`)")
      ->capture_default_str()
      ->check(CLI::IsMember(algo_names));
  cmd->add_option("--seed", plan.seed, "Seed of every random engine the planner uses")
      ->type_name("S")
      ->capture_default_str()
      ->check(seed_value());
  cmd->add_option("--threads", plan.threads,
                  "Worker threads for the lattice build and the planner; 0 = all hardware "
                  "threads. Results do not depend on it")
      ->type_name("T")
      ->capture_default_str()
      ->check(in_range(0, kMaxThreads));
  add_memory_option(cmd, plan.max_memory);
  cmd->add_option("--time-limit", plan.time_limit_s,
                  "Wall-time budget of the planner in seconds (default: none); a planner "
                  "stopped by it reports status budget_exhausted")
      ->type_name("SEC")
      ->check(positive_seconds());
  cmd->add_option("--q", plan.q, "Number of stages (DPGA); shorthand for --opt q=Q")
      ->type_name("Q")
      ->check(at_least(1));
  cmd->add_option("--opt", plan.opts,
                  "Planner option KEY=VALUE, repeatable; VALUE is read as JSON when it parses "
                  "(numbers, true/false), else as a string")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

void add_output_options(CLI::App* cmd, PlanArgs& plan) {
  cmd->add_option("--out", plan.out_json,
                  "Write the full result as JSON to this file (also when no feasible "
                  "trajectory is found)")
      ->type_name("FILE");
  cmd->add_option("--csv", plan.out_csv,
                  "Write the trajectory nodes to this CSV file (header x,y,z; km)")
      ->type_name("FILE");
  cmd->add_option("--plot", plan.plot_dir,
                  "Also write DIR/result.json and draw its Figure 7 panels and terrain into DIR "
                  "(as `uavplan plot`; needs python3-matplotlib, exit 4 without it)")
      ->type_name("DIR");
  cmd->add_flag("--quiet", plan.quiet, "Print nothing to stdout (errors still go to stderr)");
  cmd->add_flag("--certified-edges", plan.certified_edges,
                "Also require every lattice edge to be proven clear along its whole length "
                "(certified check), not only at the problem statement's sample points");
  cmd->add_flag("--no-prune", plan.no_prune,
                "Evaluate every lattice edge, also those of nodes no S-T path can visit "
                "within the perturbation limits (same result, about twice the lattice work "
                "on the paper preset; the infeasibility report then counts every edge)");
  cmd->add_flag("--refine", plan.refine,
                "Refine the planner's trajectory continuously (nodes off the lattice, NLopt "
                "SLSQP) under every constraint with certified clearance; prints both costs");
  cmd->add_option("--refine-angle-margin-deg", plan.refine_angle_margin_deg,
                  "With --refine: degrees the refined trajectory keeps inside every angle "
                  "limit (turn, climb, dive); default 0.01");
  cmd->add_option("--refine-trust-km", plan.refine_trust_km,
                  "With --refine: how far (km) a round may move a node, so that over a raster "
                  "each segment's clearance margin takes only the cells it can reach; default "
                  "two lattice rows (2 h_y)");
}

}  // namespace

Subcommand add_plan_command(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  auto* cmd = app.add_subcommand(
      "plan",
      "Plan a trajectory from S to T and print a summary table. Builds the lattice "
      "(docs/problem.md "
      "section 4) once, runs one planner, re-checks its result with the evaluator.");
  add_plan_options(cmd, *args);
  add_output_options(cmd, *args);
  return {cmd, [args] { return run_plan(*args); }};
}

}  // namespace uavplan::cli
