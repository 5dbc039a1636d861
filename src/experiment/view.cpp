// The 3-D view's data and page. Every number the page shows is computed here from the library's
// model: the terrain through Problem::terrain() (the paper's analytic surface with its peaks, a
// raster) or, for a geo scenario, the source DEM the aircraft flies over; clearances and the
// waypoint read-out from the same segment geometry the evaluator uses; violations from the one
// evaluator. Coordinates go out in the scenario's own unit (km, or metres for a geo scenario)
// and rounded to what a screen can show, which keeps the page small.
#include "uavplan/experiment/view.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiment/map_parts.hpp"
#include "experiment/share_dirs.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_file.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/terrain/threats.hpp"

namespace uavplan {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMinGrid = 16;
constexpr int kMaxGrid = 1024;
// Path vertices drawn at most; a longer path is sampled more coarsely (the read-out stays per
// waypoint, exact).
constexpr double kMaxPathSamples = 4000.0;

// Rounded to `digits` decimals, so that JSON prints the short form (0.1234, not 0.12340000000001).
double rounded(double v, int digits) {
  const double f = std::pow(10.0, digits);
  return std::round(v * f) / f;
}

json finite_or_null(double v, int digits) {
  return std::isfinite(v) ? json(rounded(v, digits)) : json(nullptr);
}

// The scenario's unit for the page: km with 4 decimals (0.1 m), or metres with 1 decimal.
struct Units {
  bool geo = false;
  double per_km = 1.0;
  int digits = 4;
  double of(double km) const { return rounded(km * per_km, digits); }
};

using detail::ground_km;

json terrain_json(const Problem& problem, const Units& u, int samples) {
  const Extent e = problem.terrain().extent();
  const double wx = e.x_max_km - e.x_min_km, wy = e.y_max_km - e.y_min_km;
  const double step = std::max(wx, wy) / (samples - 1);
  const int nx = std::max(2, static_cast<int>(std::lround(wx / step)) + 1);
  const int ny = std::max(2, static_cast<int>(std::lround(wy / step)) + 1);
  std::vector<double> xs(static_cast<std::size_t>(nx) * ny), ys(xs.size()), zs(xs.size());
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * nx + i;
      xs[k] = e.x_min_km + wx * i / (nx - 1);
      ys[k] = e.y_min_km + wy * j / (ny - 1);
    }
  }
  if (const SourceRaster* src = problem.source_raster()) {
    src->sample(static_cast<int>(xs.size()), xs.data(), ys.data(), zs.data());
  } else {
    for (std::size_t k = 0; k < xs.size(); ++k) zs[k] = problem.terrain().height_km(xs[k], ys[k]);
  }
  json z = json::array();
  double lo = INFINITY, hi = -INFINITY;
  for (double v : zs) {
    z.push_back(u.of(v));
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  return {{"nx", nx},
          {"ny", ny},
          {"x0", u.of(e.x_min_km)},
          {"x1", u.of(e.x_max_km)},
          {"y0", u.of(e.y_min_km)},
          {"y1", u.of(e.y_max_km)},
          {"z_min", u.of(lo)},
          {"z_max", u.of(hi)},
          {"source", problem.source_raster() ? "source DEM " + problem.source_raster()->source()
                                             : problem.terrain().describe()},
          {"z", z}};
}

// The path sampled along its horizontal length with the clearance over the ground at each
// sample: what the page colours.
json path_json(const Problem& problem, const Trajectory& nodes, const Units& u) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    length += horizontal_distance(nodes[i], nodes[i + 1]);
  }
  const double step =
      std::max(problem.scenario().constraints.sampling_step_km, length / kMaxPathSamples);
  json x = json::array(), y = json::array(), z = json::array(), c = json::array();
  const auto add = [&](const Vec3& p) {
    x.push_back(u.of(p.x));
    y.push_back(u.of(p.y));
    z.push_back(u.of(p.z));
    c.push_back(u.of(p.z - ground_km(problem, p.x, p.y)));
  };
  add(nodes.front());
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const Vec3& a = nodes[i];
    const Vec3& b = nodes[i + 1];
    const int m = static_cast<int>(std::max(1.0, std::ceil(horizontal_distance(a, b) / step)));
    for (int s = 1; s <= m; ++s) add(a + (b - a) * (static_cast<double>(s) / m));
  }
  return {{"x", x}, {"y", y}, {"z", z}, {"clearance", c}};
}

json waypoints_json(const Problem& problem, const Trajectory& nodes, const Units& u) {
  json list = json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Vec3& p = nodes[i];
    const double ground = ground_km(problem, p.x, p.y);
    json w = {{"x", u.of(p.x)},
              {"y", u.of(p.y)},
              {"z", u.of(p.z)},
              {"ground", u.of(ground)},
              {"agl", u.of(p.z - ground)}};
    if (const GeoFrame* f = problem.geo_frame()) {
      double lon = 0.0, lat = 0.0;
      f->to_geo(p.x, p.y, lon, lat);
      w["lon"] = rounded(lon, 6);
      w["lat"] = rounded(lat, 6);
    }
    if (i + 1 < nodes.size()) {
      const Vec3& b = nodes[i + 1];
      w["leg"] = u.of(distance(p, b));
      // Signed: positive climbs, negative dives.
      w["climb_deg"] = rounded((b.z >= p.z ? 1 : -1) * rad_to_deg(climb_angle_rad(p, b)), 2);
    }
    if (i > 0 && i + 1 < nodes.size()) {
      w["turn_deg"] = rounded(rad_to_deg(turn_angle_rad(nodes[i - 1], p, nodes[i + 1])), 2);
    }
    list.push_back(std::move(w));
  }
  return list;
}

// A closed outline draped on the ground (5 % of the relief above it, so it is not hidden).
json draped_loop(const Problem& problem, const Units& u, double x0, double x1, double y0, double y1,
                 double lift_km) {
  json pts = json::array();
  const double corners[5][2] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}, {x0, y0}};
  for (int c = 0; c < 4; ++c) {
    const double ax = corners[c][0], ay = corners[c][1];
    const double bx = corners[c + 1][0], by = corners[c + 1][1];
    for (int s = 0; s < 64; ++s) {
      const double t = s / 64.0;
      const double px = ax + (bx - ax) * t, py = ay + (by - ay) * t;
      pts.push_back({u.of(px), u.of(py), u.of(ground_km(problem, px, py) + lift_km)});
    }
  }
  pts.push_back(pts.front());
  return pts;
}

json corridor_json(const Problem& problem, const Units& u, double lift_km) {
  const detail::MapRect r = detail::corridor_rect(problem);
  return draped_loop(problem, u, r.x0_km, r.x1_km, r.y0_km, r.y1_km, lift_km);
}

json threats_json(const Problem& problem, const Units& u, double z_top_km) {
  json peaks = json::array(), cylinders = json::array();
  for (const GaussianPeak& p : problem.scenario().threats.gaussian_peaks) {
    peaks.push_back({{"x", u.of(p.x0_km)},
                     {"y", u.of(p.y0_km)},
                     {"z", u.of(problem.terrain().height_km(p.x0_km, p.y0_km))}});
  }
  const Extent e = problem.terrain().extent();
  for (const NoFlyCylinder& c : problem.scenario().threats.no_fly_cylinders) {
    const double floor =
        std::isfinite(c.floor_km) ? c.floor_km : ground_km(problem, c.x_km, c.y_km) - 0.05;
    const double ceiling = std::isfinite(c.ceiling_km) ? c.ceiling_km : z_top_km;
    cylinders.push_back({{"x", u.of(c.x_km)},
                         {"y", u.of(c.y_km)},
                         {"r", u.of(c.radius_km)},
                         {"floor", u.of(std::max(floor, -12.0))},
                         {"ceiling", u.of(ceiling)},
                         {"inside_map", e.contains(c.x_km, c.y_km)}});
  }
  return {{"peaks", peaks}, {"cylinders", cylinders}};
}

// Where a violation is: at its node, or at the middle of its segment (ViolationKind says which
// index it carries, model/evaluator.hpp).
json violations_json(const Trajectory& nodes, const Evaluation& e, const Units& u) {
  json list = json::array();
  for (const Violation& v : e.violations) {
    json item = {{"kind", to_string(v.kind)}, {"message", v.message}};
    const bool segment =
        v.kind == ConstraintKind::min_segment || v.kind == ConstraintKind::max_climb ||
        v.kind == ConstraintKind::max_dive || v.kind == ConstraintKind::clearance ||
        v.kind == ConstraintKind::no_fly || v.kind == ConstraintKind::source_clearance ||
        v.kind == ConstraintKind::over_void;
    const int n = static_cast<int>(nodes.size());
    if (v.index >= 0 && v.index < n) {
      Vec3 p = nodes[static_cast<std::size_t>(v.index)];
      if (segment && v.index + 1 < n) p = (p + nodes[static_cast<std::size_t>(v.index) + 1]) * 0.5;
      item["at"] = {u.of(p.x), u.of(p.y), u.of(p.z)};
    }
    list.push_back(std::move(item));
  }
  return list;
}

json evaluation_summary(const Evaluation& e, const Units& u) {
  return {{"feasible", e.feasible},
          {"cost", finite_or_null(e.cost, 6)},
          {"length", finite_or_null(e.length_km * u.per_km, u.digits)},
          {"min_clearance", finite_or_null(e.min_clearance_km * u.per_km, u.digits)},
          {"max_turn_deg", finite_or_null(e.max_turn_deg, 2)},
          {"max_climb_deg", finite_or_null(e.max_climb_deg, 2)},
          {"violations", e.violations.size()}};
}

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in && !in.eof()) throw ToolError("view: cannot read " + what + " " + path);
  return s.str();
}

// Replaces the one occurrence of marker; a template without it is not ours.
void fill(std::string& page, const std::string& marker, const std::string& text,
          const std::string& template_path) {
  const std::size_t at = page.find(marker);
  if (at == std::string::npos) {
    throw ToolError("view: " + template_path + " has no " + marker + " (not uavplan's template)");
  }
  page.replace(at, marker.size(), text);
}

}  // namespace

ViewEnvironment find_view_environment(const std::string& template_dir_hint) {
  ViewEnvironment env;
  const std::vector<fs::path> candidates =
      detail::share_dir_candidates(template_dir_hint, "UAVPLAN_VIEW_DIR", "share/view", "view");
  std::error_code ec;
  for (const fs::path& c : candidates) {
    if (fs::exists(c / "mission.html", ec)) {
      env.template_path = fs::weakly_canonical(c / "mission.html").string();
      break;
    }
  }
  if (env.template_path.empty()) {
    throw ToolError("view: the page template mission.html was not found (looked in " +
                    detail::join_paths(candidates) +
                    "); set UAVPLAN_VIEW_DIR to the repository's share/view");
  }
  const char* e = std::getenv("UAVPLAN_THREE_JS_DIR");
  const fs::path three = e ? fs::path(e) : fs::path("/usr/share/javascript/three");
  env.three_js_path = (three / "three.min.js").string();
  env.orbit_controls_path = (three / "examples" / "js" / "controls" / "OrbitControls.js").string();
  for (const std::string& p : {env.three_js_path, env.orbit_controls_path}) {
    if (!fs::exists(p, ec)) {
      throw ToolError("view: " + p +
                      " not found; install three.js with `apt-get install libjs-three` "
                      "(scripts/deps.sh does) or set UAVPLAN_THREE_JS_DIR to a directory "
                      "holding three.min.js and examples/js/controls/OrbitControls.js");
    }
  }
  return env;
}

nlohmann::json view_data_json(const Problem& problem, const Trajectory& nodes,
                              const Evaluation& evaluation, const ViewOptions& options) {
  if (nodes.empty()) throw InputError("nodes", "[]", "the trajectory to view has no nodes");
  if (options.grid_samples < kMinGrid || options.grid_samples > kMaxGrid) {
    throw InputError("--grid", std::to_string(options.grid_samples),
                     "must be in [" + std::to_string(kMinGrid) + ", " + std::to_string(kMaxGrid) +
                         "] samples along the map's longer side");
  }
  Units u;
  u.geo = problem.scenario().geo.has_value();
  if (u.geo) {
    u.per_km = 1e3;
    u.digits = 1;
  }
  json terrain = terrain_json(problem, u, options.grid_samples);
  const double relief_km =
      std::max(1e-3, (terrain["z_max"].get<double>() - terrain["z_min"].get<double>()) / u.per_km);
  const Constraints& c = problem.scenario().constraints;
  json out = {
      {"title", options.title.empty() ? problem.scenario().name : options.title},
      {"units", u.geo ? "m" : "km"},
      {"geo", u.geo},
      {"terrain", std::move(terrain)},
      {"path", path_json(problem, nodes, u)},
      {"waypoints", waypoints_json(problem, nodes, u)},
      {"start", {u.of(problem.start().x), u.of(problem.start().y), u.of(problem.start().z)}},
      {"target", {u.of(problem.target().x), u.of(problem.target().y), u.of(problem.target().z)}},
      {"clearance_floor", u.of(c.clearance_km)},
      {"z_max", u.of(c.z_max_km)},
      {"corridor", corridor_json(problem, u, 0.02 * relief_km)},
      {"threats", threats_json(problem, u, c.z_max_km)},
      {"violations", violations_json(nodes, evaluation, u)},
      {"evaluation", evaluation_summary(evaluation, u)}};
  if (const GeoFrame* f = problem.geo_frame()) {
    // North in the local frame: the direction from the centre to a point 0.01 deg north of it.
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
    f->to_local_km(f->lon0_deg(), f->lat0_deg(), x0, y0);
    f->to_local_km(f->lon0_deg(), f->lat0_deg() + 0.01, x1, y1);
    const double len = std::hypot(x1 - x0, y1 - y0);
    out["north"] = {rounded((x1 - x0) / len, 6), rounded((y1 - y0) / len, 6)};
    out["frame"] = f->describe();
  }
  return out;
}

std::string view_html(const ViewEnvironment& env, const nlohmann::json& data) {
  std::string page = read_text(env.template_path, "the page template");
  // "</" inside a script would end it early: JSON's strings may hold any text (a scenario's
  // name), so every '/' after '<' is escaped, which JSON reads back unchanged.
  std::string payload = data.dump();
  for (std::size_t at = payload.find("</"); at != std::string::npos;
       at = payload.find("</", at + 3)) {
    payload.replace(at, 2, "<\\/");
  }
  fill(page, "/*@UAVPLAN_THREE_JS@*/", read_text(env.three_js_path, "three.js"), env.template_path);
  fill(page, "/*@UAVPLAN_ORBIT_CONTROLS@*/", read_text(env.orbit_controls_path, "OrbitControls.js"),
       env.template_path);
  fill(page, "/*@UAVPLAN_DATA@*/", payload, env.template_path);
  return page;
}

std::size_t view_result_file(const std::string& result_json, const std::string& out_html,
                             const ViewOptions& options, const std::string& template_dir_hint) {
  // Every field used below is checked here; a bad output path and a missing three.js fail
  // before the terrain is loaded.
  const json j = read_result_or_evaluation_file(result_json);
  check_output_file(out_html, "--out");
  const ViewEnvironment env = find_view_environment(template_dir_hint);
  const Scenario scenario =
      scenario_from_json(j.at("scenario"), fs::path(result_json).parent_path().string());
  ProblemOptions po;
  po.build_lattice = false;  // the terrain and the placed endpoints are all the view needs
  const Problem problem = Problem::build(scenario, po);
  Trajectory nodes;
  for (const json& p : j.at("nodes")) {
    nodes.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
  }
  if (nodes.empty()) {
    throw InputError(result_json + ": nodes", "[]", "the file has no trajectory to view");
  }
  // Re-judged by the one evaluator, so that the marks are this library's verdict on these
  // nodes, whatever wrote the file.
  const Evaluation evaluation = evaluate(problem, nodes);
  ViewOptions o = options;
  if (o.title.empty()) {
    const std::string who = j.contains("planner")
                                ? j["planner"].get<std::string>()
                                : "eval " + fs::path(result_json).filename().string();
    o.title = problem.scenario().name + " - " + who;
  }
  const std::string page = view_html(env, view_data_json(problem, nodes, evaluation, o));
  write_file_atomic(out_html, page);
  return page.size();
}

}  // namespace uavplan
