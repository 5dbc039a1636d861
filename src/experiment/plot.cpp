// Plot data and the bridge to the matplotlib scripts. The C++ side owns every number (terrain
// heights, sampled profiles) so the scripts only draw; the scripts are found at run time so that
// a figure can be restyled without rebuilding.
#include "uavplan/experiment/plot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "experiment/map_parts.hpp"
#include "experiment/share_dirs.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/terrain/threats.hpp"

namespace uavplan {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Single-quoted for /bin/sh: the only character needing care inside is the quote itself.
std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

bool has_matplotlib(const std::string& python) {
  const std::string cmd = shell_quote(python) + " -c 'import matplotlib' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

bool is_scripts_dir(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "trajectories.py", ec);
}

json point(const Vec3& p) { return json::array({p.x, p.y, p.z}); }

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Metres with 0.1 m kept, degrees with 1e-7 (about 1 cm): what a figure can show, written short.
double metres(double km) { return std::round(km * 1e4) / 10.0; }
double degrees(double deg) { return std::round(deg * 1e7) / 1e7; }

json lon_lat(const GeoFrame& f, double x_km, double y_km) {
  double lon = 0.0, lat = 0.0;
  f.to_geo(x_km, y_km, lon, lat);
  return json::array({degrees(lon), degrees(lat)});
}

// The corridor's rectangle of the local frame as a closed lon/lat outline; its edges are
// sampled, since the frame's projection bends them slightly in lon/lat.
json lon_lat_rect(const GeoFrame& f, const detail::MapRect& r) {
  const double c[5][2] = {{r.x0_km, r.y0_km},
                          {r.x1_km, r.y0_km},
                          {r.x1_km, r.y1_km},
                          {r.x0_km, r.y1_km},
                          {r.x0_km, r.y0_km}};
  json out = json::array();
  for (int k = 0; k < 4; ++k) {
    for (int s = 0; s < 16; ++s) {
      const double t = s / 16.0;
      out.push_back(
          lon_lat(f, c[k][0] + (c[k + 1][0] - c[k][0]) * t, c[k][1] + (c[k + 1][1] - c[k][1]) * t));
    }
  }
  out.push_back(out.front());
  return out;
}

json no_fly_json(const Problem& problem, const GeoFrame& f) {
  json list = json::array();
  for (const NoFlyCylinder& c : problem.scenario().threats.no_fly_cylinders) {
    json outline = json::array();
    for (int k = 0; k <= 72; ++k) {
      const double a = 2.0 * kPi * k / 72.0;
      outline.push_back(
          lon_lat(f, c.x_km + c.radius_km * std::cos(a), c.y_km + c.radius_km * std::sin(a)));
    }
    list.push_back(
        {{"outline", outline},
         {"centre", lon_lat(f, c.x_km, c.y_km)},
         {"radius_m", metres(c.radius_km)},
         {"floor_m", std::isfinite(c.floor_km) ? json(metres(c.floor_km)) : json()},
         {"ceiling_m", std::isfinite(c.ceiling_km) ? json(metres(c.ceiling_km)) : json()}});
  }
  return list;
}

// The map of a geo scenario in its user's terms: the source DEM (what the aircraft flies over;
// the planning grid is an upper envelope of it) in metres AMSL on a grid of lon/lat points, its
// voids, the corridor, the no-fly cylinders, S and T. The relief's range excludes voids, whose
// cells hold a stated bound or a placeholder, not ground.
json geo_map_json(const Problem& problem, int samples) {
  const GeoFrame& f = *problem.geo_frame();
  const Extent e = problem.terrain().extent();
  const std::size_t n = static_cast<std::size_t>(samples) * samples;
  std::vector<double> xs(n), ys(n), zs(n);
  std::vector<std::int32_t> voids(n, -1);
  for (int j = 0; j < samples; ++j) {
    for (int i = 0; i < samples; ++i) {
      xs[j * samples + i] = e.x_min_km + (e.x_max_km - e.x_min_km) * i / (samples - 1);
      ys[j * samples + i] = e.y_min_km + (e.y_max_km - e.y_min_km) * j / (samples - 1);
    }
  }
  const SourceRaster* src = problem.source_raster();
  if (src) {
    src->sample(static_cast<int>(n), xs.data(), ys.data(), zs.data(), voids.data());
  } else {
    for (std::size_t k = 0; k < n; ++k) zs[k] = problem.terrain().height_km(xs[k], ys[k]);
  }
  json lon = json::array(), lat = json::array(), z = json::array(), vd = json::array();
  double lo = INFINITY, hi = -INFINITY;
  long void_samples = 0;
  for (int j = 0; j < samples; ++j) {
    json rlon = json::array(), rlat = json::array(), rz = json::array(), rv = json::array();
    for (int i = 0; i < samples; ++i) {
      const std::size_t k = static_cast<std::size_t>(j) * samples + i;
      const json ll = lon_lat(f, xs[k], ys[k]);
      rlon.push_back(ll[0]);
      rlat.push_back(ll[1]);
      rz.push_back(metres(zs[k]));
      rv.push_back(voids[k] >= 0);
      if (voids[k] >= 0) {
        ++void_samples;
      } else {
        lo = std::min(lo, zs[k]);
        hi = std::max(hi, zs[k]);
      }
    }
    lon.push_back(std::move(rlon));
    lat.push_back(std::move(rlat));
    z.push_back(std::move(rz));
    vd.push_back(std::move(rv));
  }
  const auto endpoint = [&](const Vec3& p) {
    json ll = lon_lat(f, p.x, p.y);
    ll.push_back(metres(p.z));
    return ll;
  };
  return {{"units", "m"},
          {"source", src ? "source DEM " + src->source() : problem.terrain().describe()},
          {"frame", f.describe()},
          {"lon0_deg", f.lon0_deg()},
          {"lat0_deg", f.lat0_deg()},
          {"lon", lon},
          {"lat", lat},
          {"z_m", z},
          {"void", vd},
          {"void_samples", void_samples},
          {"z_min_m", finite_or_null(metres(lo))},
          {"z_max_m", finite_or_null(metres(hi))},
          {"corridor", lon_lat_rect(f, detail::corridor_rect(problem))},
          {"no_fly", no_fly_json(problem, f)},
          {"start", endpoint(problem.start())},
          {"target", endpoint(problem.target())},
          {"clearance_m", metres(problem.scenario().constraints.clearance_km)},
          {"z_max_allowed_m", metres(problem.scenario().constraints.z_max_km)}};
}

struct Profile {
  std::vector<double> x, y, d, z, terrain;  // km: local x, y, distance along the path, altitude
};

// The profile in the user's terms: distance and altitude AMSL in metres, the source DEM under
// each sample (the ground the evaluator's source_clearance is judged on) with its voids, the
// planning grid's envelope, and each sample's lon/lat.
json geo_profile_json(const Problem& problem, const Profile& p) {
  const int n = static_cast<int>(p.x.size());
  std::vector<double> ground(p.x.size());
  std::vector<std::int32_t> voids(p.x.size(), -1);
  if (const SourceRaster* src = problem.source_raster()) {
    src->sample(n, p.x.data(), p.y.data(), ground.data(), voids.data());
  } else {
    ground = p.terrain;
  }
  json d = json::array(), alt = json::array(), g = json::array(), env = json::array(),
       vd = json::array(), lon = json::array(), lat = json::array(), nf = json::array();
  const std::vector<NoFlyCylinder>& cylinders = problem.scenario().threats.no_fly_cylinders;
  for (std::size_t k = 0; k < p.x.size(); ++k) {
    // The first cylinder whose footprint holds the sample (-1: none), so that the profile can
    // draw the column the path must keep out of.
    int inside = -1;
    for (std::size_t c = 0; c < cylinders.size() && inside < 0; ++c) {
      const double dx = p.x[k] - cylinders[c].x_km, dy = p.y[k] - cylinders[c].y_km;
      if (std::hypot(dx, dy) <= cylinders[c].radius_km) inside = static_cast<int>(c);
    }
    nf.push_back(inside);
    d.push_back(metres(p.d[k]));
    alt.push_back(metres(p.z[k]));
    g.push_back(metres(ground[k]));
    env.push_back(metres(p.terrain[k]));
    vd.push_back(voids[k] >= 0);
    const json ll = lon_lat(*problem.geo_frame(), p.x[k], p.y[k]);
    lon.push_back(ll[0]);
    lat.push_back(ll[1]);
  }
  return {{"distance_m", d}, {"alt_m", alt}, {"ground_m", g}, {"planning_ground_m", env},
          {"void", vd},      {"lon", lon},   {"lat", lat},    {"no_fly", nf}};
}

}  // namespace

PlotEnvironment find_plot_environment(const std::string& scripts_dir_hint) {
  PlotEnvironment env;
  const std::vector<fs::path> candidates =
      detail::share_dir_candidates(scripts_dir_hint, "UAVPLAN_PLOTS_DIR", "scripts/plots", "plots");
  for (const fs::path& c : candidates) {
    if (is_scripts_dir(c)) {
      env.scripts_dir = fs::weakly_canonical(c).string();
      break;
    }
  }
  if (env.scripts_dir.empty()) {
    throw ToolError("plotting: scripts/plots/trajectories.py not found (looked in " +
                    detail::join_paths(candidates) +
                    "); set UAVPLAN_PLOTS_DIR to the repository's scripts/plots");
  }

  std::vector<std::string> pythons;
  if (const char* e = std::getenv("UAVPLAN_PYTHON")) pythons.emplace_back(e);
  // python3 on PATH may be a private interpreter (pyenv, venv) without Debian's matplotlib;
  // /usr/bin/python3 is the one python3-matplotlib installs into.
  pythons.emplace_back("python3");
  pythons.emplace_back("/usr/bin/python3");
  for (const std::string& p : pythons) {
    if (has_matplotlib(p)) {
      env.python = p;
      return env;
    }
  }
  throw ToolError(
      "plotting: no python3 with matplotlib found (tried $UAVPLAN_PYTHON, python3 on PATH, "
      "/usr/bin/python3); install it with `apt-get install python3-matplotlib` (scripts/deps.sh "
      "does), or pass --no-plots to write the data and report without figures");
}

std::vector<std::string> figure_formats(const std::string& format) {
  if (format != "png" && format != "svg" && format != "pdf") {
    throw InputError("--format", format, "expected png, svg or pdf");
  }
  if (format == "png") return {"png"};
  return {"png", format};
}

std::vector<std::string> figure_files(const PlotEnvironment& env, const std::string& base) {
  std::vector<std::string> out;
  for (const std::string& f : env.formats) out.push_back(base + "." + f);
  return out;
}

void run_plot_script(const PlotEnvironment& env, const std::string& script,
                     const std::vector<std::string>& args) {
  std::string cmd =
      shell_quote(env.python) + " " + shell_quote((fs::path(env.scripts_dir) / script).string());
  for (const std::string& a : args) cmd += " " + shell_quote(a);
  // Agg: no display is needed or wanted, also when DISPLAY happens to be set.
  std::string formats;
  for (const std::string& f : env.formats) formats += (formats.empty() ? "" : ",") + f;
  cmd = "MPLBACKEND=Agg UAVPLAN_PLOT_FORMATS=" + shell_quote(formats) + " " + cmd;
  // The script's stderr is kept aside: on a failure the user gets its last line (the Python
  // exception) in one message, never a traceback.
  char log_template[] = "/tmp/uavplan-plot-XXXXXX";
  const int log_fd = ::mkstemp(log_template);
  const std::string log_path = log_fd >= 0 ? log_template : "/dev/null";
  if (log_fd >= 0) ::close(log_fd);
  const int rc = std::system((cmd + " 2>" + shell_quote(log_path)).c_str());
  std::string last_line;
  if (log_fd >= 0) {
    std::ifstream log(log_path);
    for (std::string line; std::getline(log, line);) {
      if (line.find_first_not_of(" \t\r") != std::string::npos) last_line = line;
    }
    ::unlink(log_path.c_str());
  }
  if (rc != 0) {
    const int status = WIFEXITED(rc) ? WEXITSTATUS(rc) : rc;
    throw ToolError("plotting: " + script + " failed (exit status " + std::to_string(status) +
                    (last_line.empty() ? "" : ": " + printable(last_line, 300)) +
                    "); command: " + cmd);
  }
}

nlohmann::json terrain_grid_json(const Problem& problem, int samples) {
  const Terrain& t = problem.terrain();
  const Extent e = t.extent();
  json xs = json::array(), ys = json::array(), z = json::array();
  for (int i = 0; i < samples; ++i) {
    xs.push_back(e.x_min_km + (e.x_max_km - e.x_min_km) * i / (samples - 1));
    ys.push_back(e.y_min_km + (e.y_max_km - e.y_min_km) * i / (samples - 1));
  }
  for (int j = 0; j < samples; ++j) {
    json row = json::array();
    for (int i = 0; i < samples; ++i) row.push_back(t.height_km(xs[i], ys[j]));
    z.push_back(std::move(row));
  }
  json peaks = json::array();
  for (const GaussianPeak& p : problem.scenario().threats.gaussian_peaks) {
    peaks.push_back(
        {{"x0", p.x0_km}, {"y0", p.y0_km}, {"h", p.h_km}, {"x1", p.x1_km}, {"y1", p.y1_km}});
  }
  json out = {{"scenario", problem.scenario().name},
              {"terrain", t.describe()},
              {"x", xs},
              {"y", ys},
              {"z", z},
              {"peaks", peaks},
              {"start", point(problem.start())},
              {"target", point(problem.target())},
              {"clearance_km", problem.scenario().constraints.clearance_km}};
  if (problem.geo_frame()) out["geo"] = geo_map_json(problem, samples);
  return out;
}

nlohmann::json trajectory_plot_json(const Problem& problem,
                                    const std::vector<NamedTrajectory>& trajectories,
                                    double step_km) {
  // A geo profile shows the ground at the evaluator's own sampling step (30 m in the examples),
  // so that a ridge between two 100 m samples is not missed.
  const double step =
      problem.geo_frame()
          ? std::min(step_km, std::max(1e-3, problem.scenario().constraints.sampling_step_km))
          : step_km;
  // The profile's size follows the path's length (a node 1e6 km away is 2e7 samples): said
  // before it is built. Five JSON numbers per sample, each up to twice its size while the
  // arrays grow.
  double samples = 0.0;
  for (const NamedTrajectory& tr : trajectories) {
    for (std::size_t i = 0; i + 1 < tr.nodes.size(); ++i) {
      samples += std::max(1.0, std::ceil(horizontal_distance(tr.nodes[i], tr.nodes[i + 1]) / step));
    }
  }
  check_memory(MemoryEstimate{}.add(samples, 5.0 * 2.0 * sizeof(json)), 0,
               "figure profile (" + format_number(samples) + " terrain samples under the path)",
               "the trajectory's length (nodes far off the map?)");
  if (!(samples <= kMaxIndexCount)) {
    throw InputError("nodes", format_number(samples) + " profile samples",
                     "too many to plot; at most " + format_number(kMaxIndexCount));
  }
  json out = terrain_grid_json(problem);
  json list = json::array();
  for (const NamedTrajectory& tr : trajectories) {
    json nodes = json::array();
    for (const Vec3& p : tr.nodes) nodes.push_back(point(p));
    // The profile follows the path segment by segment, sampled densely enough that the terrain
    // line between two nodes is the real ground under the path, not a chord.
    Profile prof;
    double dist = 0.0;
    for (std::size_t i = 0; i + 1 < tr.nodes.size(); ++i) {
      const Vec3& a = tr.nodes[i];
      const Vec3& b = tr.nodes[i + 1];
      const double h = horizontal_distance(a, b);
      const int m = static_cast<int>(std::max(1.0, std::ceil(h / step)));  // checked above
      for (int s = (i == 0 ? 0 : 1); s <= m; ++s) {
        const double u = static_cast<double>(s) / m;
        const Vec3 p = a + (b - a) * u;
        prof.x.push_back(p.x);
        prof.y.push_back(p.y);
        prof.d.push_back(dist + h * u);
        prof.z.push_back(p.z);
        prof.terrain.push_back(problem.terrain().height_km(p.x, p.y));
      }
      dist += h;
    }
    json item = {{"label", tr.label},
                 {"cost", finite_or_null(tr.cost)},
                 {"nodes", nodes},
                 {"profile",
                  {{"x", prof.x},
                   {"y", prof.y},
                   {"distance_km", prof.d},
                   {"z_path", prof.z},
                   {"z_terrain", prof.terrain}}}};
    if (problem.geo_frame()) {
      item["geo_profile"] = geo_profile_json(problem, prof);
      json ll = json::array();
      for (const Vec3& p : tr.nodes) ll.push_back(lon_lat(*problem.geo_frame(), p.x, p.y));
      item["nodes_lon_lat"] = ll;
    }
    list.push_back(std::move(item));
  }
  out["trajectories"] = list;
  return out;
}

std::vector<std::string> plot_trajectories(const PlotEnvironment& env, const Problem& problem,
                                           const std::vector<NamedTrajectory>& trajectories,
                                           const std::string& out_dir, const std::string& stem) {
  fs::create_directories(out_dir);
  const std::string data = (fs::path(out_dir) / (stem + "_data.json")).string();
  write_json_file(data, trajectory_plot_json(problem, trajectories));
  const std::string base = (fs::path(out_dir) / stem).string();
  run_plot_script(env, "trajectories.py", {data, base});
  return figure_files(env, base);
}

std::vector<std::string> plot_result_file(const std::string& result_json,
                                          const std::string& out_dir,
                                          const std::string& scripts_dir_hint,
                                          const std::string& format) {
  // Every field used below is checked here (types, finite, plausible), so the scripts only
  // ever see data this library wrote from validated numbers.
  const json j = read_result_file(result_json);
  // One node is no path (the scripts failed on it: exit 4, as if a tool were missing); refused
  // before the tools are looked for, so the answer does not depend on them.
  if (j.at("nodes").size() < 2) {
    throw InputError(result_json + ": nodes",
                     j.at("nodes").empty() ? "[]" : std::to_string(j.at("nodes").size()) + " node",
                     "the result has no trajectory to plot (at least S and T are needed)");
  }
  check_output_dir(out_dir, "--out");
  // Found before the problem is built, so a missing matplotlib fails at once.
  PlotEnvironment env = find_plot_environment(scripts_dir_hint);
  env.formats = figure_formats(format);
  Scenario scenario =
      scenario_from_json(j.at("scenario"), fs::path(result_json).parent_path().string());
  ProblemOptions po;
  po.build_lattice = false;  // the terrain and the placed endpoints are all a figure needs
  const Problem problem = Problem::build(scenario, po);

  NamedTrajectory tr;
  tr.label = j.at("planner").get<std::string>();
  const json& cost = j.at("evaluation").at("cost");
  tr.cost = cost.is_number() ? cost.get<double>() : std::nan("");
  for (const json& p : j.at("nodes")) {
    tr.nodes.push_back({p[0].get<double>(), p[1].get<double>(), p[2].get<double>()});
  }
  return plot_trajectory_and_terrain(env, problem, tr, out_dir,
                                     fs::path(result_json).stem().string());
}

std::vector<std::string> plot_trajectory_and_terrain(const PlotEnvironment& env,
                                                     const Problem& problem,
                                                     const NamedTrajectory& trajectory,
                                                     const std::string& out_dir,
                                                     const std::string& stem) {
  if (trajectory.nodes.empty()) {
    throw InputError("nodes", "[]", "the trajectory to plot has no nodes");
  }
  std::vector<std::string> figures = plot_trajectories(env, problem, {trajectory}, out_dir, stem);
  const std::string terrain_data = (fs::path(out_dir) / (stem + "_terrain_data.json")).string();
  write_json_file(terrain_data, terrain_grid_json(problem));
  const std::string base = (fs::path(out_dir) / (stem + "_terrain")).string();
  run_plot_script(env, "terrain.py", {terrain_data, base});
  for (const std::string& f : figure_files(env, base)) figures.push_back(f);
  return figures;
}

}  // namespace uavplan
