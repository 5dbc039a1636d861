// The `uavplan` command line: print a scenario, plan on it, evaluate a trajectory file, list the
// planners. Exit codes are part of the interface so that scripts can branch on them: 0 success
// (solved / feasible), 1 a valid run with no feasible answer, 2 bad input or bad usage, 3 an
// internal error. Everything here is glue; the model, planners and file formats live in the
// library so that the tests and the benchmarks see the same code.
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <memory>
#include <new>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/core/version.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/mission_import.hpp"
#include "uavplan/io/result_file.hpp"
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
constexpr int kExitTool =
    4;                      // a needed external tool (python3 + matplotlib for figures) is missing
constexpr int kExitIo = 5;  // an output could not be written (disk full, I/O error)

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

// [min, max] with both bounds in the message (CLI11's Range prints them, but as 300-digit
// numbers for "no bound").
CLI::Validator in_range(long long min, long long max) {
  const std::string range = "[" + std::to_string(min) + ", " + std::to_string(max) + "]";
  return CLI::Validator(
      [min, max, range](std::string& text) -> std::string {
        long long v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return "expected an integer in " + range;
        return v >= min && v <= max ? "" : "must be in " + range;
      },
      range);
}

// A seed is any integer in [0, 2^64 - 1], written in decimal; "-1" and 2^64 are refused
// rather than wrapped or saturated to 2^64 - 1.
CLI::Validator seed_value() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto res = std::from_chars(text.data(), end, v);
        if (text.empty() || res.ec != std::errc() || res.ptr != end) {
          return "expected an integer in [0, 18446744073709551615] (2^64 - 1)";
        }
        return "";
      },
      "0..2^64-1");
}

// --max-memory: bytes, or K/M/G/T (powers of 1024); parse_memory_size's rule in the message.
CLI::Validator memory_size() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          parse_memory_size(text, "--max-memory");
        } catch (const InputError& e) {
          return e.rule();
        }
        return "";
      },
      "SIZE");
}

void add_memory_option(CLI::App* cmd, std::string& out) {
  cmd->add_option("--max-memory", out,
                  "Memory limit for every input-sized allocation (terrain grid, lattice tables, "
                  "planner tables and populations), checked before allocating: bytes or K, M, "
                  "G, T (powers of 1024). Default: half of the physical memory (" +
                      format_bytes(static_cast<double>(default_memory_limit_bytes())) + " here)")
      ->type_name("SIZE")
      ->check(memory_size());
}

std::uint64_t memory_limit(const std::string& text) {
  return text.empty() ? 0 : parse_memory_size(text, "--max-memory");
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
  // The name may come from a file name that is not UTF-8; JSON output must stay valid.
  std::cout << scenario_to_json(load_scenario(src))
                   .dump(2, ' ', false, nlohmann::ordered_json::error_handler_t::replace)
            << '\n';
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
  std::optional<double> refine_angle_margin_deg;  // RefineOptions::angle_margin_deg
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

// Geo scenarios: what the evaluator's source check measured (metres, over the source DEM itself)
// and what of the trajectory rests on filled no-data cells. label_width aligns with the caller.
void print_source_check(std::ostream& out, const Evaluation& e, const std::string& label,
                        std::size_t label_width) {
  if (!e.source_checked) return;
  auto pad = [&](const std::string& l) { return l + std::string(label_width - l.size(), ' '); };
  out << pad(label + "source") << "min clearance "
      << format_fixed(e.source_min_clearance_km * 1e3, 2) << " m over the source DEM (every "
      << format_number(e.source_step_km * 1e3) << " m, " << e.source_samples
      << " samples); clearance rule "
      << (e.certified_rule ? "certified (whole segments)" : "sampled (spec section 3)") << '\n'
      << pad(label + "nodata") << e.filled_legs << " legs, " << e.filled_samples
      << " samples over filled no-data cells";
  if (e.filled_legs > 0) {
    out << "; largest void crossed " << e.largest_void_cells << " cells (~"
        << format_fixed(e.largest_void_m2, 0) << " m^2)";
  }
  out << '\n';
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
  // A missing matplotlib or an unwritable output should fail before the planning, not after it.
  if (!args.out_json.empty()) check_output_file(args.out_json, "--out");
  if (!args.out_csv.empty()) check_output_file(args.out_csv, "--csv");
  if (!args.plot_dir.empty()) {
    find_plot_environment();
    check_output_dir(args.plot_dir, "--plot");
  }
  // Likewise a bad refinement option (its limits against the scenario are checked by refine()).
  RefineOptions refine_options;
  if (args.refine_angle_margin_deg) refine_options.angle_margin_deg = *args.refine_angle_margin_deg;
  refine_options.validate();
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
  // --refine: continuous refinement of the planner's trajectory (refine/refine.hpp). The refined
  // trajectory is then the one reported: the result file's top level, --csv and --plot carry
  // it, and the planner's lattice path is kept under "lattice_path".
  std::optional<RefineResult> refined;
  if (args.refine && !result.nodes.empty()) refined = refine(problem, result.nodes, refine_options);
  const RefineResult* reported_refined = refined ? &*refined : nullptr;
  const Trajectory& reported_nodes = refined ? refined->nodes : result.nodes;

  if (!args.out_json.empty()) {
    write_json_file(args.out_json, result_to_json(problem, result, reported_refined));
  }
  if (!args.out_csv.empty()) {
    if (reported_nodes.empty()) {
      std::cerr << "note: no trajectory to write to " << args.out_csv << '\n';
    } else {
      write_trajectory_csv(args.out_csv, reported_nodes);
    }
  }
  std::vector<std::string> figures;
  if (!args.plot_dir.empty()) {
    if (result.nodes.empty()) {
      std::cerr << "note: no trajectory to plot into " << args.plot_dir << '\n';
    } else {
      const std::string json_path = (std::filesystem::path(args.plot_dir) / "result.json").string();
      write_json_file(json_path, result_to_json(problem, result, reported_refined));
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
    // With no trajectory the evaluator's zeros are not measurements; show them as absent.
    const bool have = !result.nodes.empty();
    auto metric = [have](double v, int digits) { return have ? format_fixed(v, digits) : "-"; };
    auto row = [&](const std::string& trajectory, const Evaluation& e, std::size_t nodes,
                   double seconds) -> std::vector<std::string> {
      return {result.planner,
              trajectory,
              to_string(result.status),
              e.feasible ? "yes" : "no",
              metric(e.cost, 4),
              metric(e.length_km, 3),
              metric(e.max_turn_deg, 2),
              metric(e.max_climb_deg, 2),
              metric(e.min_clearance_km, 3),
              std::to_string(nodes),
              format_fixed(seconds, 3)};
    };
    // "reported" marks the trajectory the result file's top level, --csv and export carry.
    std::vector<std::vector<std::string>> rows;
    rows.push_back(row(refined ? "lattice_path" : "lattice_path (reported)", result.evaluation,
                       result.nodes.size(), result.wall_seconds));
    if (refined) {
      rows.push_back(row("refined (reported)", refined->evaluation, refined->nodes.size(),
                         refined->wall_seconds));
    }
    print_table(std::cout,
                {"planner", "trajectory", "status", "feasible", "cost", "length_km", "max_turn_deg",
                 "max_climb_deg", "min_clearance_km", "nodes", "time_s"},
                rows, "llllrrrrrrr");
    if (have) {
      std::cout << '\n';
      print_source_check(std::cout, result.evaluation, "", 10);
    }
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
      print_source_check(std::cout, r.evaluation, "r.", 10);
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
  std::string path;
  std::string format = "auto";
  std::string out_json;
  bool certified = false;
  std::string max_memory;
};

int run_eval(const EvalArgs& args) {
  const Scenario scenario = load_scenario(args.scenario);
  // Read before the terrain is loaded so that a bad file fails at once.
  const TrackFormat format =
      args.format == "auto" ? detect_track_format(args.path) : parse_track_format(args.format);
  std::optional<Mission> mission;
  Trajectory nodes;
  if (format == TrackFormat::xyz) {
    nodes = read_trajectory_csv(args.path);
  } else {
    mission = read_mission(args.path, format);
    if (!scenario.geo) {
      throw InputError("--scenario",
                       args.scenario.file.empty() ? args.scenario.preset : args.scenario.file,
                       std::string("a ") + to_string(format) +
                           " mission is in lon/lat: it needs a geo scenario (terrain.kind "
                           "\"geo_raster\")");
    }
  }
  if (!args.out_json.empty()) check_output_file(args.out_json, "--json");
  // The evaluator needs the terrain and the placed endpoints, not the lattice tables.
  ProblemOptions options;
  options.build_lattice = false;
  options.max_memory_bytes = memory_limit(args.max_memory);
  const Problem problem = Problem::build(scenario, options);
  // Missions: lon/lat/AMSL into the problem's local frame, the one the planner worked in.
  if (mission) nodes = mission_to_local(problem, *mission);
  EvaluateOptions eval_options;
  eval_options.certified = args.certified;
  const Evaluation e = evaluate(problem, nodes, eval_options);
  if (!args.out_json.empty()) {
    // What was judged, so that a script re-checking a mission sees a skipped take-off item too.
    json j = evaluation_to_json(e);
    j["input"] = {{"path", args.path},
                  {"format", to_string(format)},
                  {"notes", mission ? json(mission->notes) : json::array()}};
    write_json_file(args.out_json, j);
  }

  const Vec3& s = problem.start();
  const Vec3& t = problem.target();
  // With a node off the map the evaluator stops before the segments: the segment metrics were
  // not measured, and printing the evaluator's zeros would read as measurements.
  bool off_map = false;
  for (const Violation& v : e.violations) off_map = off_map || v.kind == ConstraintKind::off_map;
  auto metric = [off_map](double v, int digits) {
    return off_map ? std::string("n/a (a node is off the map)") : format_fixed(v, digits);
  };
  std::cout << "scenario          " << scenario.name << " (" << problem.terrain().describe()
            << ")\n"
            << "endpoints         S = (" << format_number(s.x) << ", " << format_number(s.y) << ", "
            << format_number(s.z) << "), T = (" << format_number(t.x) << ", " << format_number(t.y)
            << ", " << format_number(t.z) << ")\n"
            << "trajectory        " << printable(args.path, 200) << " (" << to_string(format)
            << "), " << nodes.size() << " nodes\n";
  if (mission) {
    for (const std::string& note : mission->notes)
      std::cout << "note              " << note << '\n';
  }
  std::cout << "feasible          " << (e.feasible ? "yes" : "no") << '\n'
            << "cost              " << format_fixed(e.cost, 4)
            << (e.feasible
                    ? ""
                    : " (eq. 4 sum ignoring the violations: " + format_fixed(e.raw_cost, 4) + ")")
            << '\n'
            << "length_km         " << metric(e.length_km, 3) << '\n'
            << "min_segment_km    " << metric(e.min_segment_km, 3) << '\n'
            << "max_turn_deg      " << metric(e.max_turn_deg, 2) << '\n'
            << "max_climb_deg     " << metric(e.max_climb_deg, 2) << '\n'
            << "min_clearance_km  " << metric(e.min_clearance_km, 3) << '\n'
            << "altitude_km       " << format_fixed(e.min_altitude_km, 3) << " .. "
            << format_fixed(e.max_altitude_km, 3) << '\n'
            << "samples_checked   " << e.samples_checked << '\n'
            << "violations        " << e.violations.size() << '\n';
  print_source_check(std::cout, e, "", 18);
  if (e.certified_checked) {
    // Lower bound over every point of every segment (model/certified.hpp); the verdict above
    // stays the spec's sampled one.
    std::cout << "certified         " << to_string(e.certified_verdict)
              << ": min margin >= " << format_number(e.certified_min_margin_km) << " km (attained "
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

volatile std::sig_atomic_t g_stop_signal = 0;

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
  bool quiet = false;
  std::string max_memory;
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
  o.max_memory_bytes = memory_limit(args.max_memory);
  o.scenario = load_scenario(args.scenario);
  o.scenario_label = args.scenario.file.empty()
                         ? args.scenario.preset
                         : std::filesystem::path(args.scenario.file).filename().string();
  o.plots = !args.no_plots;
  o.progress = make_experiment_progress(args.quiet);
  // SIGINT/SIGTERM stop the experiment between runs; what was measured is written, marked
  // interrupted. A second signal ends the process at once.
  install_stop_handlers();
  o.interrupted = [] { return static_cast<int>(g_stop_signal); };
  const ExperimentOutput out = run_experiment(args.name, o);
  if (o.progress && isatty(STDERR_FILENO) != 0) std::fprintf(stderr, "\r\033[K");
  if (!args.quiet) {
    std::cout << "experiment " << args.name << " done in " << format_fixed(out.wall_seconds, 1)
              << " s\nreport     " << out.report_md << "\nruns       " << out.runs_csv
              << "\nsummary    " << out.summary_json << '\n';
    for (const std::string& f : out.figures) std::cout << "figure     " << f << '\n';
  }
  if (out.interrupted_by != 0) {
    std::cerr << "interrupted by signal " << out.interrupted_by << "; " << out.runs_csv
              << " holds the runs completed so far, " << out.report_md
              << " is marked interrupted\n";
    return 128 + out.interrupted_by;  // the shell's convention for a command ended by a signal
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

struct ExportArgs {
  std::string result;
  std::string format;
  std::string out;
  std::string altitude = "amsl";
  bool allow_infeasible = false;
};

int run_export(const ExportArgs& args) {
  MissionExportOptions options;
  options.altitude =
      args.altitude == "relative" ? MissionAltitude::relative : MissionAltitude::amsl;
  options.allow_infeasible = args.allow_infeasible;
  const MissionFormat format = parse_mission_format(args.format);
  // A mode the format cannot state is a usage error, whatever the result holds.
  check_mission_altitude(format, options.altitude);
  // Validated whole (types, finite, plausible) before anything is written.
  const json result = read_result_file(args.result);
  check_output_file(args.out, "--out");
  // Not flyable: a valid result with no trajectory to fly, exit 1 as plan's own verdict.
  if (const std::string why = export_refusal(result); !why.empty() && !args.allow_infeasible) {
    std::cerr << "error: " << args.result << ": " << why
              << "; not exported (--allow-infeasible writes it anyway, marked where the format "
                 "allows)\n";
    return kExitNoSolution;
  }
  const MissionExportInfo info = export_mission(result, args.result, format, args.out, options);
  if (!info.refusal.empty()) {
    std::cerr << "warning: " << args.out << ": " << info.refusal << "; written on request ("
              << (info.marked ? "the file says so"
                              : std::string("a ") + to_string(format) +
                                    " file has no place to say so: it looks flyable")
              << ")\n";
  }
  std::cout << args.out << '\n';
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
      "figures), 5 an output file could not be written (disk full, I/O error; the previous "
      "file is kept), 128 + N experiment stopped by signal N (its files are complete)."};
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
      ->capture_default_str()
      ->check(seed_value());
  plan_cmd
      ->add_option("--threads", plan.threads,
                   "Worker threads for the lattice build and the planner; 0 = all hardware "
                   "threads. Results do not depend on it")
      ->type_name("T")
      ->capture_default_str()
      ->check(in_range(0, kMaxThreads));
  add_memory_option(plan_cmd, plan.max_memory);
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
  plan_cmd->add_option("--refine-angle-margin-deg", plan.refine_angle_margin_deg,
                       "With --refine: degrees the refined trajectory keeps inside every angle "
                       "limit (turn, climb, dive); default 0.01");

  EvalArgs eval;
  auto* eval_cmd = app.add_subcommand(
      "eval",
      "Evaluate a trajectory (CSV x,y,z in km) or a mission (QGC .plan, WPL, GeoJSON, lon/lat "
      "CSV; against a geo scenario) against a scenario: cost (paper eq. 4) and every constraint "
      "of spec section 3, listing each violation. Exit 0 feasible, 1 infeasible.");
  eval_cmd
      ->add_option("PATH", eval.path,
                   "Trajectory CSV (header x,y,z; km) or a mission as `uavplan export` writes "
                   "it (csv, qgc, wpl, geojson; lon/lat, altitude AMSL) for a geo scenario")
      ->required();
  eval_cmd
      ->add_option("--format", eval.format,
                   "auto (from the extension .plan/.waypoints/.wpl/.geojson, else the content), "
                   "xyz (km trajectory), csv (lon,lat,alt_amsl_m), qgc, wpl or geojson")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "xyz", "csv", "qgc", "wpl", "geojson"}));
  add_scenario_options(eval_cmd, eval.scenario);
  eval_cmd->add_option("--json", eval.out_json, "Also write the evaluation as JSON to this file")
      ->type_name("FILE");
  eval_cmd->add_flag("--certified", eval.certified,
                     "Also certify clearance over the whole continuous segments (not only the "
                     "samples) and report the certified minimum margin; the verdict stays the "
                     "sampled one");
  add_memory_option(eval_cmd, eval.max_memory);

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
      ->capture_default_str()
      ->check(seed_value());
  exp_cmd
      ->add_option("--threads", exp.options.threads,
                   "Threads per run (lattice build and planner); runs go one at a time. 1 "
                   "keeps the time ratios between planners fair")
      ->type_name("T")
      ->capture_default_str()
      ->check(in_range(1, kMaxThreads));
  add_memory_option(exp_cmd, exp.max_memory);
  exp_cmd->add_option("--out", exp.options.out_dir, "Output directory (created)")
      ->type_name("DIR")
      ->capture_default_str();
  exp_cmd->add_option("--table2-n", exp.options.table2_n, "Node counts of table2 (n >= 3)")
      ->type_name("N,...")
      ->delimiter(',')
      ->capture_default_str();
  exp_cmd->add_option("--stages-q", exp.options.stages_q, "Stage counts of stages (q >= 1)")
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
      ->add_option("--scaling-runs", exp.options.scaling_runs, "scaling: GA and DPGA runs per size")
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

  ExportArgs export_args;
  auto* export_cmd = app.add_subcommand(
      "export",
      "Write the trajectory of a geo-referenced result (`uavplan plan --out` of a geo scenario) "
      "as a mission: qgc (QGroundControl .plan), wpl (MAVLink QGC WPL 110), kml (3-D "
      "LineString, absolute altitudes), geojson (LineString with altitude), csv (lon, lat, "
      "altitude AMSL, height above ground, heading, leg length).");
  export_cmd->add_option("RESULT.json", export_args.result, "Result file of `uavplan plan --out`")
      ->required();
  export_cmd->add_option("--format", export_args.format, "qgc, wpl, kml, geojson or csv")
      ->required()
      ->check(CLI::IsMember({"qgc", "wpl", "kml", "geojson", "csv"}));
  export_cmd->add_option("--out", export_args.out, "Output file")->required()->type_name("FILE");
  export_cmd
      ->add_option("--altitude", export_args.altitude,
                   "amsl (MAV_FRAME_GLOBAL) or, qgc and wpl only, relative (MAV_FRAME_GLOBAL_"
                   "RELATIVE_ALT, above home = the ground under S); kml, geojson and csv refuse "
                   "relative (exit 2)")
      ->capture_default_str()
      ->check(CLI::IsMember({"amsl", "relative"}));
  export_cmd->add_flag("--allow-infeasible", export_args.allow_infeasible,
                       "Also write a result that is not solved and feasible (refused with exit 1 "
                       "otherwise); qgc, geojson and kml then say so in the file, wpl and csv "
                       "cannot");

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
  if (export_cmd->parsed()) return run_export(export_args);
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
  } catch (const std::bad_alloc&) {
    // Every input-sized allocation is estimated and checked first (core/budget.hpp); one that
    // still fails is an input too large for this machine rather than a bug.
    std::cerr << "error: out of memory: the input needs more memory than is available; lower "
                 "the lattice or population sizes, or set a --max-memory the machine can hold\n";
    return kExitBadInput;
  } catch (const IoError& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kExitIo;
  } catch (const std::exception& e) {
    std::cerr << "internal error: " << e.what() << '\n';
    return kExitInternal;
  }
}
