// The `uavplan` command line: print a scenario, plan on it, evaluate a trajectory file, list the
// planners. Exit codes are part of the interface so that scripts can branch on them: 0 success
// (solved / feasible), 1 a valid run with no feasible answer, 2 bad input or bad usage, 3 an
// internal error. Everything here is glue; the model, planners and file formats live in the
// library so that the tests and the benchmarks see the same code.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/mission_export.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/io/trajectory_csv.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace {

using nlohmann::json;
using namespace uavplan;

constexpr int kExitOk = 0;
constexpr int kExitNoSolution = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;
constexpr int kExitTool = 4;  // a needed external tool (python3 + matplotlib for figures) is missing

// CLI11's Range validator prints its upper bound, which for "no upper bound" is a 300-digit
// number; this one says only what is required.
CLI::Validator at_least(int min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        long long v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return "expected an integer";
        return v >= min ? "" : "must be >= " + std::to_string(min);
      },
      ">= " + std::to_string(min));
}

// Where the scenario comes from; shared by every subcommand that needs one.
struct ScenarioSource {
  std::string preset = "paper";
  std::string file;
  std::optional<int> n;
};

void add_scenario_options(CLI::App* cmd, ScenarioSource& src) {
  auto* preset = cmd->add_option("--preset", src.preset,
                                 "Built-in scenario (known: paper = the paper's Tables 1 and 3 "
                                 "plus the spec's values for what the paper omits)")
                     ->type_name("NAME")
                     ->capture_default_str();
  auto* file = cmd->add_option("--scenario", src.file,
                               "Scenario JSON file (see README, \"Scenario file reference\"); "
                               "relative raster paths are resolved against its directory")
                   ->type_name("FILE");
  preset->excludes(file);
  cmd->add_option("--n", src.n,
                  "Lattice planes including S and T (>= 3); overrides the scenario's "
                  "lattice.n (default \"auto\": round((T.x - S.x) / h_x) + 1, 20 for paper)")
      ->type_name("N")
      ->check(at_least(3));
}

Scenario load_scenario(const ScenarioSource& src) {
  Scenario s = src.file.empty() ? scenario_preset(src.preset) : load_scenario_file(src.file);
  if (src.n) {
    s.lattice.n = *src.n;
    s.validate();
  }
  return s;
}

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

// Column widths follow the content so that the table stays aligned for any planner name or
// cost magnitude. align holds one letter per column: 'l' for text, 'r' for numbers.
void print_table(std::ostream& out, const std::vector<std::string>& header,
                 const std::vector<std::vector<std::string>>& rows, const std::string& align) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string pad(width[c] - cells[c].size(), ' ');
      if (c > 0) text += "  ";
      text += c < align.size() && align[c] == 'r' ? pad + cells[c] : cells[c] + pad;
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out << text << '\n';
  };
  line(header);
  for (const auto& row : rows) line(row);
}

// --------------------------------------------------------------------------------------------
// uavplan scenario

int run_scenario(const ScenarioSource& src) {
  std::cout << scenario_to_json(load_scenario(src)).dump(2) << '\n';
  return kExitOk;
}

// --------------------------------------------------------------------------------------------
// uavplan plan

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
  bool certified_edges = false;
  bool no_prune = false;
  bool quiet = false;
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
    json value = json::parse(text, nullptr, /*allow_exceptions=*/false);
    options[key] = value.is_discarded() ? json(text) : value;
  }
  return options;
}

// Progress goes to stderr and only to a terminal: a redirected stderr (a log, a CI job) should
// hold the messages that matter, not a stream of carriage returns.
std::function<void(double, const std::string&)> make_progress(bool quiet) {
  if (quiet || isatty(STDERR_FILENO) == 0) return {};
  auto last = std::make_shared<double>(-1.0);
  auto clock = std::make_shared<Stopwatch>();
  return [last, clock](double fraction, const std::string& what) {
    const double now = clock->seconds();
    if (now - *last < 0.2 && fraction < 1.0) return;
    *last = now;
    std::fprintf(stderr, "\r\033[K[%3.0f%%] %s", 100.0 * fraction, what.c_str());
    if (fraction >= 1.0) std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
  };
}

// Planners may already lead their message with the verdict; saying it twice reads as a bug.
std::string with_prefix(const std::string& prefix, const std::string& message) {
  return message.starts_with(prefix) ? message : prefix + message;
}

int run_plan(const PlanArgs& args) {
  const Scenario scenario = load_scenario(args.scenario);
  const json options = planner_options(args);
  // The planner is made before the (possibly long) lattice build so that a bad option fails
  // at once.
  const std::unique_ptr<Planner> planner = make_planner(args.algo, options);
  // A missing matplotlib should fail before the planning, not after it.
  if (!args.plot_dir.empty()) find_plot_environment();
  const int threads = resolve_threads(args.threads);
  ProblemOptions problem_options;
  problem_options.threads = threads;
  problem_options.certified_edges = args.certified_edges;
  problem_options.prune_unreachable = !args.no_prune;
  problem_options.progress = make_progress(args.quiet);
  // A planner that decides edges on demand does not need the tables; building them would be
  // most of the work (docs/planners.md, "astar").
  problem_options.lattice_tables = planner->needs_lattice_tables();
  const Problem problem = Problem::build(scenario, problem_options);

  PlanRequest request;
  request.seed = args.seed;
  request.threads = threads;
  request.time_limit_s = args.time_limit_s;
  request.progress = make_progress(args.quiet);
  const PlanResult result = planner->plan(problem, request);
  if (request.progress) request.progress(1.0, "");
  // --refine: continuous refinement of the planner's trajectory (refine/refine.hpp); the result
  // file gains a "refinement" object and --csv writes the refined nodes.
  std::optional<RefineResult> refined;
  if (args.refine && !result.nodes.empty()) refined = refine(problem, result.nodes);

  if (!args.out_json.empty()) {
    json j = result_to_json(problem, result);
    if (refined) j["refinement"] = refine_result_to_json(*refined);
    write_json_file(args.out_json, j);
  }
  if (!args.out_csv.empty()) {
    if (result.nodes.empty()) {
      std::cerr << "note: no trajectory to write to " << args.out_csv << '\n';
    } else {
      write_trajectory_csv(args.out_csv, refined ? refined->nodes : result.nodes);
    }
  }
  std::vector<std::string> figures;
  if (!args.plot_dir.empty()) {
    if (result.nodes.empty()) {
      std::cerr << "note: no trajectory to plot into " << args.plot_dir << '\n';
    } else {
      std::filesystem::create_directories(args.plot_dir);
      const std::string json_path = (std::filesystem::path(args.plot_dir) / "result.json").string();
      write_json_file(json_path, result_to_json(problem, result));
      figures = plot_result_file(json_path, args.plot_dir);
    }
  }

  if (!args.quiet) {
    const Lattice& lat = problem.lattice_geometry();
    const LatticeStats& st = lat.stats();
    std::cout << "scenario  " << scenario.name << " (" << problem.terrain().describe() << ")\n"
              << (problem.geo_frame() ? "frame     " + problem.geo_frame()->describe() + "\n"
                                      : std::string())
              << "lattice   n = " << problem.n() << ", l_y = " << problem.l_y()
              << ", l_z = " << problem.l_z() << "; " << st.nodes << " nodes, ";
    if (lat.has_tables()) {
      std::cout << st.feasible_edges << " feasible edges of " << st.edges << " (" << st.pruned_edges
                << " off every S-T path, not evaluated); built in "
                << format_fixed(problem.lattice_build_seconds(), 3) << " s on " << threads
                << (threads == 1 ? " thread\n" : " threads\n");
    } else {
      std::cout << lat.candidate_edges() << " candidate edges, decided on demand (no edge "
                << "tables); geometry built in " << format_fixed(problem.lattice_build_seconds(), 3)
                << " s\n";
    }
    std::cout << "seed      " << result.seed << "\nbudget    " << result.evaluations
              << " evaluations; " << result.message << "\n\n";
    const Evaluation& e = result.evaluation;
    // With no trajectory the evaluator's zeros are not measurements; show them as absent.
    const bool have = !result.nodes.empty();
    auto metric = [have](double v, int digits) { return have ? format_fixed(v, digits) : "-"; };
    print_table(std::cout,
                {"planner", "status", "feasible", "cost", "length_km", "max_turn_deg",
                 "max_climb_deg", "min_clearance_km", "nodes", "time_s"},
                {{result.planner, to_string(result.status), e.feasible ? "yes" : "no",
                  metric(e.cost, 4), metric(e.length_km, 3), metric(e.max_turn_deg, 2),
                  metric(e.max_climb_deg, 2), metric(e.min_clearance_km, 3),
                  std::to_string(result.nodes.size()), format_fixed(result.wall_seconds, 3)}},
                "lllrrrrrrr");
    if (refined) {
      const RefineResult& r = *refined;
      std::cout << "\nrefined   cost " << format_fixed(r.start_cost, 4) << " -> "
                << format_fixed(r.refined_cost, 4) << " (" << format_fixed(r.improvement_percent, 2)
                << " % lower), feasible " << (r.evaluation.feasible ? "yes" : "no")
                << " (sampled), " << (r.fine_sampled_feasible ? "yes" : "no")
                << " (0.01 km), certified " << to_string(r.certified_verdict)
                << " (min margin >= " << format_fixed(r.certified_min_margin_km, 6) << " km); "
                << r.iterations << " iterations, " << format_fixed(r.wall_seconds, 3) << " s\n";
      if (!r.evaluation.certified_note.empty()) {
        std::cout << "          " << r.evaluation.certified_note << '\n';
      }
    }
    if (!figures.empty()) {
      std::cout << "\nfigures  ";
      for (std::size_t i = 0; i < figures.size(); ++i) std::cout << (i ? ", " : "") << figures[i];
      std::cout << '\n';
    }
  }

  switch (result.status) {
    case PlanStatus::solved:
      return kExitOk;
    case PlanStatus::infeasible:
      std::cerr << with_prefix("no feasible trajectory: ", result.message) << '\n';
      return kExitNoSolution;
    case PlanStatus::budget_exhausted:
      std::cerr << with_prefix("budget exhausted: ", result.message) << '\n';
      return kExitNoSolution;
  }
  return kExitInternal;
}

// --------------------------------------------------------------------------------------------
// uavplan eval

struct EvalArgs {
  ScenarioSource scenario;
  std::string csv;
  std::string out_json;
  bool certified = false;
};

int run_eval(const EvalArgs& args) {
  const Scenario scenario = load_scenario(args.scenario);
  // Read before the lattice build so that a bad file fails at once.
  const Trajectory nodes = read_trajectory_csv(args.csv);
  // The evaluator needs the terrain and the placed endpoints, not the lattice tables.
  ProblemOptions options;
  options.build_lattice = false;
  const Problem problem = Problem::build(scenario, options);
  EvaluateOptions eval_options;
  eval_options.certified = args.certified;
  const Evaluation e = evaluate(problem, nodes, eval_options);
  if (!args.out_json.empty()) write_json_file(args.out_json, evaluation_to_json(e));

  const Vec3& s = problem.start();
  const Vec3& t = problem.target();
  std::cout << "scenario          " << scenario.name << " (" << problem.terrain().describe()
            << ")\n"
            << "endpoints         S = (" << format_number(s.x) << ", " << format_number(s.y) << ", "
            << format_number(s.z) << "), T = (" << format_number(t.x) << ", " << format_number(t.y)
            << ", " << format_number(t.z) << ")\n"
            << "trajectory        " << args.csv << ", " << nodes.size() << " nodes\n"
            << "feasible          " << (e.feasible ? "yes" : "no") << '\n'
            << "cost              " << format_fixed(e.cost, 4)
            << (e.feasible ? ""
                           : " (eq. 4 sum ignoring the violations: " + format_fixed(e.raw_cost, 4) + ")")
            << '\n'
            << "length_km         " << format_fixed(e.length_km, 3) << '\n'
            << "min_segment_km    " << format_fixed(e.min_segment_km, 3) << '\n'
            << "max_turn_deg      " << format_fixed(e.max_turn_deg, 2) << '\n'
            << "max_climb_deg     " << format_fixed(e.max_climb_deg, 2) << '\n'
            << "min_clearance_km  " << format_fixed(e.min_clearance_km, 3) << '\n'
            << "altitude_km       " << format_fixed(e.min_altitude_km, 3) << " .. "
            << format_fixed(e.max_altitude_km, 3) << '\n'
            << "samples_checked   " << e.samples_checked << '\n'
            << "violations        " << e.violations.size() << '\n';
  if (e.certified_checked) {
    // Lower bound over every point of every segment (model/certified.hpp); the verdict above
    // stays the spec's sampled one.
    std::cout << "certified         " << to_string(e.certified_verdict) << ": min margin >= "
              << format_number(e.certified_min_margin_km) << " km (attained "
              << format_number(e.certified_attained_margin_km) << " km on segment "
              << e.certified_worst_segment << " at t = " << format_fixed(e.certified_worst_t, 6)
              << "; " << e.certified_evaluations << " terrain evaluations)\n";
    if (!e.certified_note.empty()) std::cout << "certified_note    " << e.certified_note << '\n';
  }
  if (!e.violations.empty()) {
    std::vector<std::vector<std::string>> rows;
    for (const Violation& v : e.violations) {
      rows.push_back({to_string(v.kind), std::to_string(v.index),
                      v.sample >= 0 ? std::to_string(v.sample) : "-", format_number(v.value),
                      format_number(v.limit), v.message});
    }
    std::cout << '\n';
    print_table(std::cout, {"kind", "index", "sample", "value", "limit", "message"}, rows,
                "lrrrrl");
  }
  return e.feasible ? kExitOk : kExitNoSolution;
}

// --------------------------------------------------------------------------------------------
// uavplan experiment / uavplan plot

struct ExperimentArgs {
  ScenarioSource scenario;
  std::string name;
  ExperimentOptions options;
  bool no_plots = false;
  bool quiet = false;
};

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 60) {
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%lds", t);
  }
  return buf;
}

// On a terminal one line rewritten in place; otherwise (a log, CI) a line every 15 s and at
// each experiment's start, so that a long run is visibly alive without flooding the log.
std::function<void(const ExperimentProgress&)> make_experiment_progress(bool quiet) {
  if (quiet) return {};
  const bool tty = isatty(STDERR_FILENO) != 0;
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

int run_experiment_cmd(ExperimentArgs& args) {
  ExperimentOptions& o = args.options;
  o.scenario = load_scenario(args.scenario);
  o.scenario_label = args.scenario.file.empty()
                         ? args.scenario.preset
                         : std::filesystem::path(args.scenario.file).filename().string();
  o.plots = !args.no_plots;
  o.progress = make_experiment_progress(args.quiet);
  const ExperimentOutput out = run_experiment(args.name, o);
  if (o.progress && isatty(STDERR_FILENO) != 0) std::fprintf(stderr, "\r\033[K");
  if (!args.quiet) {
    std::cout << "experiment " << args.name << " done in " << format_fixed(out.wall_seconds, 1)
              << " s\nreport     " << out.report_md << "\nruns       " << out.runs_csv
              << "\nsummary    " << out.summary_json << '\n';
    for (const std::string& f : out.figures) std::cout << "figure     " << f << '\n';
  }
  for (const std::string& w : out.warnings) std::cerr << "error: " << w << '\n';
  return out.warnings.empty() ? kExitOk : kExitTool;
}

int run_plot_cmd(const std::string& result, const std::string& out_dir) {
  const std::string dir =
      out_dir.empty() ? std::filesystem::path(result).parent_path().string() : out_dir;
  for (const std::string& f : plot_result_file(result, dir.empty() ? "." : dir)) {
    std::cout << f << '\n';
  }
  return kExitOk;
}

// --------------------------------------------------------------------------------------------
// uavplan export

int run_export(const std::string& result_path, const std::string& format, const std::string& out,
               const std::string& altitude) {
  std::ifstream in(result_path, std::ios::binary);
  if (!in) throw InputError(result_path, "", "cannot open result file (missing or unreadable)");
  json result = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (result.is_discarded()) throw InputError(result_path, "", "not valid JSON");
  if (altitude != "amsl" && altitude != "relative") {
    throw InputError("--altitude", altitude, "expected amsl or relative");
  }
  export_mission(result, result_path, parse_mission_format(format), out,
                 altitude == "relative" ? MissionAltitude::relative : MissionAltitude::amsl);
  std::cout << out << '\n';
  return kExitOk;
}

// --------------------------------------------------------------------------------------------
// uavplan planners

int run_planners() {
  std::vector<std::vector<std::string>> rows;
  for (const PlannerEntry& p : planner_registry()) rows.push_back({p.name, p.summary});
  print_table(std::cout, {"name", "summary"}, rows, "ll");
  return kExitOk;
}

int run(int argc, char** argv) {
  CLI::App app{
      "uavplan: 3-D UAV trajectory planning over terrain on the lattice of the DPGA paper.\n"
      "Units: km for lengths and heights, degrees for angles.\n"
      "Exit codes: 0 solved/feasible, 1 no feasible trajectory or budget exhausted, 2 bad "
      "input or usage, 3 internal error, 4 missing external tool (python3 + matplotlib for "
      "figures)."};
  app.set_version_flag("--version", uavplan_version());
  app.require_subcommand(1);

  ScenarioSource scenario_src;
  auto* scenario_cmd = app.add_subcommand(
      "scenario",
      "Print a scenario as JSON (indent 2): the preset by default, or a scenario file after "
      "validation. The output is a valid --scenario file to start from.");
  add_scenario_options(scenario_cmd, scenario_src);

  std::vector<std::string> algo_names;
  for (const PlannerEntry& p : planner_registry()) algo_names.push_back(p.name);
  PlanArgs plan;
  auto* plan_cmd = app.add_subcommand(
      "plan",
      "Plan a trajectory from S to T and print a summary table. Builds the lattice (spec "
      "section 4) once, runs one planner, re-checks its result with the evaluator.");
  add_scenario_options(plan_cmd, plan.scenario);
  plan_cmd->add_option("--algo", plan.algo, "Planner (see `uavplan planners`)")
      ->capture_default_str()
      ->check(CLI::IsMember(algo_names));
  plan_cmd->add_option("--seed", plan.seed, "Seed of every random engine the planner uses")
      ->type_name("S")
      ->capture_default_str();
  plan_cmd
      ->add_option("--threads", plan.threads,
                   "Worker threads for the lattice build and the planner; 0 = all hardware "
                   "threads. Results do not depend on it")
      ->type_name("T")
      ->capture_default_str()
      ->check(at_least(0));
  plan_cmd
      ->add_option("--time-limit", plan.time_limit_s,
                   "Wall-time budget of the planner in seconds (default: none); a planner "
                   "stopped by it reports status budget_exhausted")
      ->type_name("SEC")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            double v = 0.0;
            return CLI::detail::lexical_cast(text, v) && v > 0.0 ? "" : "must be > 0 seconds";
          },
          "> 0"));
  plan_cmd->add_option("--q", plan.q, "Number of stages (DPGA); shorthand for --opt q=Q")
      ->type_name("Q")
      ->check(at_least(1));
  plan_cmd
      ->add_option("--opt", plan.opts,
                   "Planner option KEY=VALUE, repeatable; VALUE is read as JSON when it parses "
                   "(numbers, true/false), else as a string")
      ->type_name("KEY=VALUE")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  plan_cmd
      ->add_option("--out", plan.out_json,
                   "Write the full result as JSON to this file (also when no feasible "
                   "trajectory is found)")
      ->type_name("FILE");
  plan_cmd
      ->add_option("--csv", plan.out_csv,
                   "Write the trajectory nodes to this CSV file (header x,y,z; km)")
      ->type_name("FILE");
  plan_cmd
      ->add_option("--plot", plan.plot_dir,
                   "Also write DIR/result.json and draw its Figure 7 panels and terrain into DIR "
                   "(as `uavplan plot`; needs python3-matplotlib, exit 4 without it)")
      ->type_name("DIR");
  plan_cmd->add_flag("--quiet", plan.quiet, "Print nothing to stdout (errors still go to stderr)");
  plan_cmd->add_flag("--certified-edges", plan.certified_edges,
                     "Also require every lattice edge to be proven clear along its whole length "
                     "(certified check), not only at the spec's sample points");
  plan_cmd->add_flag("--no-prune", plan.no_prune,
                     "Evaluate every lattice edge, also those of nodes no S-T path can visit "
                     "within the perturbation limits (same result, about twice the lattice work "
                     "on the paper preset; the infeasibility report then counts every edge)");
  plan_cmd->add_flag("--refine", plan.refine,
                     "Refine the planner's trajectory continuously (nodes off the lattice, NLopt "
                     "SLSQP) under every constraint with certified clearance; prints both costs");

  EvalArgs eval;
  auto* eval_cmd = app.add_subcommand(
      "eval",
      "Evaluate a trajectory CSV (header x,y,z; km) against a scenario: cost (paper eq. 4) and "
      "every constraint of spec section 3, listing each violation. Exit 0 feasible, 1 "
      "infeasible.");
  eval_cmd->add_option("PATH.csv", eval.csv, "Trajectory CSV file")->required();
  add_scenario_options(eval_cmd, eval.scenario);
  eval_cmd->add_option("--json", eval.out_json, "Also write the evaluation as JSON to this file")
      ->type_name("FILE");
  eval_cmd->add_flag("--certified", eval.certified,
                     "Also certify clearance over the whole continuous segments (not only the "
                     "samples) and report the certified minimum margin; the verdict stays the "
                     "sampled one");

  auto* planners_cmd = app.add_subcommand("planners", "List the planners --algo accepts.");

  ExperimentArgs exp;
  auto* exp_cmd = app.add_subcommand(
      "experiment",
      "Run the paper's section V experiments and write DIR/report.md (paper numbers beside "
      "ours), DIR/runs.csv (one row per run), DIR/summary.json, DIR/data/ and DIR/figures/ (PNG "
      "+ SVG via python3-matplotlib). NAME: table2 (DP and GA at n = 10, 20, 30, 40; default "
      "100 runs), stages (DPGA q = 1..8, fixed and eq. 18 budgets; default 100 runs, as the "
      "paper), table4 (DP, GA, DPGA q = 4, Figures 1 and 7, convergence; default 100 runs), "
      "scaling (two refinement sweeps r = 1..8 until the DP passes --dp-time-limit; 3 runs per "
      "size), all (the four; the defaults are sized to finish in under 15 minutes on a 2-core "
      "machine, the time is measured and printed). Progress on stderr.");
  exp_cmd->add_option("NAME", exp.name, "table2, stages, table4, scaling or all")
      ->required()
      ->check(CLI::IsMember(experiment_names()));
  add_scenario_options(exp_cmd, exp.scenario);
  exp_cmd
      ->add_option("--runs", exp.options.runs,
                   "Seeded runs per configuration for table2, stages and table4 (default "
                   "100 each)")
      ->type_name("R")
      ->check(at_least(1));
  exp_cmd->add_option("--seed", exp.options.seed, "Base seed; run i uses derive_seed(S, {i})")
      ->type_name("S")
      ->capture_default_str();
  exp_cmd
      ->add_option("--threads", exp.options.threads,
                   "Threads per run (lattice build and planner); runs go one at a time. 1 "
                   "keeps the time ratios between planners fair")
      ->type_name("T")
      ->capture_default_str()
      ->check(at_least(1));
  exp_cmd->add_option("--out", exp.options.out_dir, "Output directory (created)")
      ->type_name("DIR")
      ->capture_default_str();
  exp_cmd
      ->add_option("--table2-n", exp.options.table2_n, "Node counts of table2 (n >= 3)")
      ->type_name("N,...")
      ->delimiter(',')
      ->capture_default_str();
  exp_cmd
      ->add_option("--stages-q", exp.options.stages_q, "Stage counts of stages (q >= 1)")
      ->type_name("Q,...")
      ->delimiter(',')
      ->capture_default_str();
  exp_cmd->add_option("--table4-q", exp.options.table4_q, "DPGA stages in table4 and scaling")
      ->type_name("Q")
      ->capture_default_str()
      ->check(at_least(1));
  exp_cmd
      ->add_option("--dp-time-limit", exp.options.dp_time_limit_s,
                   "scaling: stop a sweep after the first size where the DP (lattice build + "
                   "search) takes longer, in seconds")
      ->type_name("SEC")
      ->capture_default_str();
  exp_cmd->add_option("--max-r", exp.options.max_r, "scaling: largest refinement factor r")
      ->type_name("R")
      ->capture_default_str()
      ->check(at_least(1));
  exp_cmd
      ->add_option("--scaling-runs", exp.options.scaling_runs,
                   "scaling: GA and DPGA runs per size")
      ->type_name("R")
      ->capture_default_str()
      ->check(at_least(1));
  exp_cmd
      ->add_option("--max-lattice-mb", exp.options.max_lattice_mb,
                   "scaling: do not build a lattice whose tables would need more (estimated)")
      ->type_name("MB")
      ->capture_default_str();
  exp_cmd->add_flag("--no-plots", exp.no_plots,
                    "Write data and report only (no python3/matplotlib needed)");
  exp_cmd->add_flag("--quiet", exp.quiet, "No progress on stderr and no summary on stdout");

  std::string plot_result, plot_out;
  auto* plot_cmd = app.add_subcommand(
      "plot",
      "Draw the Figure 7 panels (3-D view over the terrain, x-y projection over contours with "
      "the threat peaks, x-z profile over the terrain under the path) and the terrain (Figure "
      "1) of a result JSON written by `uavplan plan --out`, as PNG and SVG (python3-matplotlib)."
      " Exit 4 when python3 with matplotlib is missing.");
  plot_cmd->add_option("RESULT.json", plot_result, "Result file of `uavplan plan --out`")
      ->required();
  plot_cmd
      ->add_option("--out", plot_out,
                   "Directory for the figures (default: the result file's directory)")
      ->type_name("DIR");

  std::string export_result, export_format, export_out, export_altitude = "amsl";
  auto* export_cmd = app.add_subcommand(
      "export",
      "Write the trajectory of a geo-referenced result (`uavplan plan --out` of a geo scenario) "
      "as a mission: qgc (QGroundControl .plan), wpl (MAVLink QGC WPL 110), kml (3-D "
      "LineString, absolute altitudes), geojson (LineString with altitude), csv (lon, lat, "
      "altitude AMSL, height above ground, heading, leg length).");
  export_cmd->add_option("RESULT.json", export_result, "Result file of `uavplan plan --out`")
      ->required();
  export_cmd->add_option("--format", export_format, "qgc, wpl, kml, geojson or csv")
      ->required()
      ->check(CLI::IsMember({"qgc", "wpl", "kml", "geojson", "csv"}));
  export_cmd->add_option("--out", export_out, "Output file")->required()->type_name("FILE");
  export_cmd
      ->add_option("--altitude", export_altitude,
                   "qgc and wpl: amsl (MAV_FRAME_GLOBAL) or relative (MAV_FRAME_GLOBAL_"
                   "RELATIVE_ALT, above home = the ground under S)")
      ->capture_default_str()
      ->check(CLI::IsMember({"amsl", "relative"}));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 reports a mistyped subcommand as "A subcommand is required", which hides the typo.
    const std::vector<std::string> extra = app.remaining();
    if (app.get_subcommands().empty() && !extra.empty() && !extra.front().starts_with("-")) {
      std::string known;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
        known += (known.empty() ? "" : ", ") + sub->get_name();
      }
      std::cerr << "unknown subcommand \"" << extra.front() << "\"; known: " << known << '\n'
                << "Run with --help for more information.\n";
      return kExitBadInput;
    }
    // app.exit prints help (code 0) or the parse error (CLI11's own nonzero codes); the
    // interface promises 2 for every usage error.
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }

  if (scenario_cmd->parsed()) return run_scenario(scenario_src);
  if (plan_cmd->parsed()) return run_plan(plan);
  if (eval_cmd->parsed()) return run_eval(eval);
  if (planners_cmd->parsed()) return run_planners();
  if (exp_cmd->parsed()) return run_experiment_cmd(exp);
  if (plot_cmd->parsed()) return run_plot_cmd(plot_result, plot_out);
  if (export_cmd->parsed()) {
    return run_export(export_result, export_format, export_out, export_altitude);
  }
  return kExitInternal;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitBadInput;
  } catch (const ToolError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitTool;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return kExitInternal;
  }
}
