// Result files. A result echoes the scenario and the derived problem geometry so that it can be
// re-checked and compared without the command line that produced it. Non-finite numbers (the
// cost of an infeasible trajectory, the minimum over no segments) are written as null: JSON has
// no NaN or infinity, and a reader should see "no value", not a made-up number.
#include "uavplan/io/result_json.hpp"

#include <cmath>

#include "uavplan/core/error.hpp"
#include "uavplan/core/version.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/lattice.hpp"

namespace uavplan {
namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json point(const Vec3& p) { return json::array({p.x, p.y, p.z}); }

json points(const Trajectory& nodes) {
  json list = json::array();
  for (const Vec3& p : nodes) list.push_back(point(p));
  return list;
}

json violation_to_json(const Violation& v) {
  return {{"kind", to_string(v.kind)},
          {"index", v.index},
          {"sample", v.sample},
          {"value", finite_or_null(v.value)},
          {"limit", finite_or_null(v.limit)},
          {"message", v.message}};
}

json lattice_stats_to_json(const LatticeStats& s) {
  return {{"tables", s.tables},
          {"nodes", s.nodes},
          {"edges", s.edges},
          {"feasible_edges", s.feasible_edges},
          {"pruned_edges", s.pruned_edges},
          {"terrain_samples", s.terrain_samples},
          {"memory_bytes", s.memory_bytes},
          {"build_seconds", s.build_seconds}};
}

}  // namespace

nlohmann::json evaluation_to_json(const Evaluation& e) {
  json violations = json::array();
  for (const Violation& v : e.violations) violations.push_back(violation_to_json(v));
  json out = {{"feasible", e.feasible},
              {"cost", finite_or_null(e.cost)},
              {"raw_cost", finite_or_null(e.raw_cost)},
              {"length_km", finite_or_null(e.length_km)},
              {"min_segment_km", finite_or_null(e.min_segment_km)},
              {"max_turn_deg", finite_or_null(e.max_turn_deg)},
              {"max_climb_deg", finite_or_null(e.max_climb_deg)},
              {"min_clearance_km", finite_or_null(e.min_clearance_km)},
              {"min_altitude_km", finite_or_null(e.min_altitude_km)},
              {"max_altitude_km", finite_or_null(e.max_altitude_km)},
              {"samples_checked", e.samples_checked},
              {"violations", violations}};
  if (e.certified_rule || e.source_checked) {
    out["clearance_rule"] = e.certified_rule ? "certified" : "sampled";
  }
  if (e.source_checked) {
    // Geo scenarios: the check against the source DEM itself, in the user's metres.
    out["source_check"] = {{"step_m", e.source_step_km * 1e3},
                           {"samples", e.source_samples},
                           {"min_clearance_m", finite_or_null(e.source_min_clearance_km * 1e3)},
                           {"worst_segment", e.source_worst_segment},
                           {"worst_t", e.source_worst_t},
                           {"worst_corner", e.source_worst_corner},
                           // z - ground - clearance over real cells: the guarantee's price.
                           {"excess_median_m", finite_or_null(e.source_excess_median_km * 1e3)},
                           {"excess_max_m", finite_or_null(e.source_excess_max_km * 1e3)}};
    // Over voids the ground is the user's statement (or unknown): counted apart from the DEM.
    out["nodata"] = {
        {"void_legs", e.void_legs},
        {"void_samples", e.void_samples},
        {"void_min_clearance_m", finite_or_null(e.void_min_clearance_km * 1e3)},
        {"largest_void_cells", e.largest_void_cells},
        {"largest_void_m2", e.largest_void_m2},
        {"void_ground", e.void_statement.empty() ? json("unknown") : json(e.void_statement)}};
    out["dem_error_m"] = e.dem_error_km * 1e3;
  }
  if (e.flight_checked) {
    out["flight"] = {{"assumption", e.flight_assumption},
                     {"corners", e.corners_checked},
                     {"corner_min_margin_m", finite_or_null(e.corner_min_margin_km * 1e3)},
                     {"corner_worst", e.corner_worst},
                     {"corner_max_distance_m", e.corner_max_distance_km * 1e3}};
  }
  if (e.ceiling_checked) {
    out["ceiling"] = {{"max_agl_m", e.max_agl_km * 1e3},
                      {"source_max_agl_m", finite_or_null(e.source_max_agl_km * 1e3)},
                      {"certified", e.ceiling_certified}};
  }
  if (e.certified_checked) {
    out["certified"] = {{"verdict", to_string(e.certified_verdict)},
                        {"min_margin_km", finite_or_null(e.certified_min_margin_km)},
                        {"attained_margin_km", finite_or_null(e.certified_attained_margin_km)},
                        {"worst_segment", e.certified_worst_segment},
                        {"worst_t", e.certified_worst_t},
                        {"terrain_evaluations", e.certified_evaluations},
                        {"agrees_with_sampled", e.certified_note.empty()},
                        {"note", e.certified_note}};
  }
  return out;
}

nlohmann::json evaluation_file_json(const Problem& problem, const Trajectory& nodes,
                                    const Evaluation& e, const std::string& path,
                                    const std::string& format,
                                    const std::vector<std::string>& notes) {
  json j = evaluation_to_json(e);
  j["input"] = {{"path", path}, {"format", format}, {"notes", notes}};
  j["scenario"] = scenario_to_json(problem.scenario());
  j["nodes"] = points(nodes);
  if (problem.geo_frame() != nullptr) j["geo"] = geo_result_json(problem, nodes);
  return j;
}

nlohmann::json refine_result_to_json(const RefineResult& r) {
  return {{"start_feasible", r.start_feasible},
          {"start_cost", finite_or_null(r.start_cost)},
          {"start_certified_verdict", to_string(r.start_certified_verdict)},
          {"start_certified_note", r.start_certified_note},
          {"refined_cost", finite_or_null(r.refined_cost)},
          {"improvement", finite_or_null(r.improvement)},
          {"improvement_percent", finite_or_null(r.improvement_percent)},
          {"iterations", r.iterations},
          {"evaluations", r.evaluations},
          {"rounds", r.rounds},
          {"rejected_candidates", r.rejected},
          {"wall_seconds", r.wall_seconds},
          {"fine_sampled_feasible", r.fine_sampled_feasible},
          {"certified_verdict", to_string(r.certified_verdict)},
          {"certified_min_margin_km", finite_or_null(r.certified_min_margin_km)},
          {"message", r.message},
          {"evaluation", evaluation_to_json(r.evaluation)},
          {"nodes", points(r.nodes)}};
}

nlohmann::json result_to_json(const Problem& problem, const PlanResult& result,
                              const RefineResult* refined) {
  const Trajectory& reported = refined != nullptr ? refined->nodes : result.nodes;
  json history = json::array();
  for (double v : result.history) history.push_back(finite_or_null(v));
  json out = {
      {"uavplan_version", uavplan_version()},
      {"scenario", scenario_to_json(problem.scenario())},
      {"problem",
       {{"n", problem.n()},
        {"l_y", problem.l_y()},
        {"l_z", problem.l_z()},
        {"terrain", problem.terrain().describe()},
        {"start", point(problem.start())},
        {"target", point(problem.target())},
        {"lattice", lattice_stats_to_json(problem.lattice_geometry().stats())}}},
      {"planner", result.planner},
      {"options", result.options.is_null() ? json::object() : result.options},
      {"status", to_string(result.status)},
      {"message", result.message},
      {"seed", result.seed},
      {"reported_trajectory", refined != nullptr ? "refined" : "lattice_path"},
      {"cost", finite_or_null(refined != nullptr ? refined->evaluation.cost : result.cost())},
      {"evaluations", result.evaluations},
      {"wall_seconds", result.wall_seconds},
      {"evaluation",
       evaluation_to_json(refined != nullptr ? refined->evaluation : result.evaluation)},
      {"nodes", points(reported)},
      {"history", history},
      {"details", result.details.is_null() ? json::object() : result.details},
      // What the user should hear before trusting the result (Problem::warnings).
      {"warnings", problem.warnings()},
  };
  if (refined != nullptr) {
    out["lattice_path"] = {{"nodes", points(result.nodes)},
                           {"cost", finite_or_null(result.cost())},
                           {"evaluation", evaluation_to_json(result.evaluation)}};
    // The refined nodes and their evaluation are the top level; not repeated here.
    json r = refine_result_to_json(*refined);
    r.erase("nodes");
    r.erase("evaluation");
    out["refinement"] = r;
  }
  // Geo-referenced scenarios: the frame (so that `uavplan export` can invert it) and the
  // reported nodes in lon/lat/metres.
  if (problem.geo_frame() != nullptr) out["geo"] = geo_result_json(problem, reported);
  return out;
}

void write_json_file(const std::string& path, const nlohmann::json& j) {
  check_output_file(path, "output file");
  // A planner message with a stray non-UTF-8 byte must not cost the user the whole result file.
  write_file_atomic(path, j.dump(2, ' ', false, json::error_handler_t::replace) + '\n');
}

}  // namespace uavplan
