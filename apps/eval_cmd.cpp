// `uavplan eval`: judges a trajectory file or a mission against a scenario with the one
// evaluator and prints the library's evaluation report. Exit 0 feasible, 1 infeasible.
#include <iostream>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/mission_import.hpp"
#include "uavplan/io/report.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/trajectory_csv.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan::cli {

namespace {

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
      throw InputError("--scenario", args.scenario.label(),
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
  if (mission) nodes = mission_to_local(problem, *mission, &mission->notes);
  EvaluateOptions eval_options;
  eval_options.certified = args.certified;
  const Evaluation e = evaluate(problem, nodes, eval_options);
  const std::vector<std::string> notes = mission ? mission->notes : std::vector<std::string>{};
  if (!args.out_json.empty()) {
    write_json_file(args.out_json,
                    evaluation_file_json(problem, nodes, e, args.path, to_string(format), notes));
  }
  // --json - puts the evaluation on standard output; the report then goes to stderr.
  const bool stdout_taken = args.out_json == "-" || args.out_json == "/dev/stdout";
  (stdout_taken ? std::cerr : std::cout)
      << full_report(problem, e, EvalSource{args.path, to_string(format), nodes.size(), notes});
  return exit_code(e.feasible ? ExitCode::ok : ExitCode::no_solution);
}

}  // namespace

Subcommand add_eval_command(CLI::App& app) {
  auto args = std::make_shared<EvalArgs>();
  auto* cmd = app.add_subcommand(
      "eval",
      "Evaluate a trajectory (CSV x,y,z in km) or a mission (QGC .plan, WPL, GeoJSON, lon/lat "
      "CSV; against a geo scenario) against a scenario: cost (paper eq. 4) and every constraint "
      "of docs/problem.md section 3, listing each violation. Exit 0 feasible, 1 infeasible.");
  cmd->add_option("PATH", args->path,
                  "Trajectory CSV (header x,y,z; km) or a mission as `uavplan export` writes "
                  "it (csv, qgc, wpl, geojson; lon/lat, altitude AMSL) for a geo scenario")
      ->required();
  cmd->add_option("--format", args->format,
                  "auto (from the extension .plan/.waypoints/.wpl/.geojson, else the content), "
                  "xyz (km trajectory), csv (lon,lat,alt_amsl_m), qgc, wpl or geojson")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "xyz", "csv", "qgc", "wpl", "geojson"}));
  add_scenario_options(cmd, args->scenario);
  cmd->add_option("--json", args->out_json, "Also write the evaluation as JSON to this file")
      ->type_name("FILE");
  cmd->add_flag("--certified", args->certified,
                "Also certify clearance over the whole continuous segments (not only the "
                "samples) and report the certified minimum margin; the verdict stays the "
                "sampled one");
  add_memory_option(cmd, args->max_memory);
  return {cmd, [args] { return run_eval(*args); }};
}

}  // namespace uavplan::cli
