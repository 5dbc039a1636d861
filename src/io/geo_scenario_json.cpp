// Reader and writer of the geo scenario layout. Every key is required unless marked optional
// here and in the README; unknown, missing and mistyped keys are InputError naming the key. The
// raster path is made absolute so that a result file can be re-planned or plotted from anywhere.
#include "io/detail/geo_scenario_json.hpp"

#include <filesystem>
#include <limits>

#include "io/detail/json_reader.hpp"
#include "uavplan/core/error.hpp"

namespace uavplan::detail {

namespace {

std::optional<double> optional_number(const ObjectReader& r, std::string_view key) {
  if (r.find(key) == nullptr) return std::nullopt;
  return r.number(key);
}

GeoEndpoint read_endpoint(const ObjectReader& r) {
  r.allow_only({"lon_deg", "lat_deg", "alt_m", "alt_ref"});
  GeoEndpoint e;
  e.lon_deg = r.number("lon_deg");
  e.lat_deg = r.number("lat_deg");
  e.alt_m = r.number("alt_m");
  const std::string ref = r.string("alt_ref");
  if (ref == "agl") {
    e.ref = AltitudeRef::agl;
  } else if (ref == "amsl") {
    e.ref = AltitudeRef::amsl;
  } else {
    throw InputError(r.child("alt_ref"), "\"" + ref + "\"", "expected \"agl\" or \"amsl\"");
  }
  return e;
}

const json& array_at(const ObjectReader& r, std::string_view key) {
  const json& v = r.require(key);
  if (!v.is_array()) {
    throw InputError(r.child(key), quote_value(v),
                     std::string("expected an array, got ") + v.type_name());
  }
  return v;
}

}  // namespace

bool is_geo_scenario_json(const nlohmann::json& j) {
  if (!j.is_object()) return false;
  auto t = j.find("terrain");
  if (t == j.end() || !t->is_object()) return false;
  auto k = t->find("kind");
  return k != t->end() && *k == "geo_raster";
}

Scenario geo_scenario_from_json(const nlohmann::json& j, const std::string& base_dir) {
  const ObjectReader root(j, "");
  root.allow_only({"name", "terrain", "frame", "threats", "start", "target", "lattice",
                   "constraints", "cost"},
                  " for a geo scenario (terrain.kind \"geo_raster\")");
  Scenario s;
  GeoSpec g;
  s.name = root.find("name") != nullptr ? root.string("name") : "unnamed";

  const ObjectReader t = root.object("terrain");
  t.allow_only({"kind", "path", "nodata", "cell_m", "allow_remote"}, " for kind \"geo_raster\"");
  if (t.find("allow_remote") != nullptr) g.raster.allow_remote = t.boolean("allow_remote");
  std::filesystem::path p(t.string("path"));
  if (!p.empty() && p.is_relative() && p.string().rfind("/vsi", 0) != 0) {
    p = std::filesystem::absolute(std::filesystem::path(base_dir.empty() ? "." : base_dir) / p)
            .lexically_normal();
  }
  g.raster_path = p.string();
  if (const json* nd = t.find("nodata"); nd != nullptr) {
    if (nd->is_number()) {
      g.raster.nodata = NodataPolicy::fill_value;
      g.raster.fill_value_m = nd->get<double>();
    } else if (*nd == "error") {
      g.raster.nodata = NodataPolicy::error;
    } else if (*nd == "fill_min") {
      g.raster.nodata = NodataPolicy::fill_min;
    } else if (*nd == "fill_nearest") {
      g.raster.nodata = NodataPolicy::fill_nearest;
    } else {
      throw InputError(t.child("nodata"), quote_value(*nd),
                       "expected \"error\", \"fill_min\", \"fill_nearest\" or a height in metres");
    }
  }
  g.raster.cell_m = optional_number(t, "cell_m");

  const ObjectReader f = root.object("frame");
  f.allow_only({"stage_axis", "corridor_half_width_m", "margin_m"});
  const std::string axis = f.string("stage_axis");
  if (axis == "s_to_t") {
    g.stage_axis = StageAxis::s_to_t;
  } else if (axis == "east") {
    g.stage_axis = StageAxis::east;
  } else {
    throw InputError(f.child("stage_axis"), "\"" + axis + "\"", "expected \"s_to_t\" or \"east\"");
  }
  g.corridor_half_width_m = f.number("corridor_half_width_m");
  g.margin_m = f.number("margin_m");

  const ObjectReader th = root.object("threats");
  th.allow_only({"gaussian_peaks", "no_fly_cylinders"});
  if (th.find("gaussian_peaks") != nullptr) {
    const json& peaks = array_at(th, "gaussian_peaks");
    for (std::size_t i = 0; i < peaks.size(); ++i) {
      ObjectReader q(peaks[i], th.child("gaussian_peaks") + "[" + std::to_string(i) + "]");
      q.allow_only({"h_m", "lon_deg", "lat_deg", "x1_m", "y1_m"});
      g.gaussian_peaks.push_back({q.number("h_m"), q.number("lon_deg"), q.number("lat_deg"),
                                  q.number("x1_m"), q.number("y1_m")});
    }
  }
  if (th.find("no_fly_cylinders") != nullptr) {
    const json& cyl = array_at(th, "no_fly_cylinders");
    for (std::size_t i = 0; i < cyl.size(); ++i) {
      ObjectReader q(cyl[i], th.child("no_fly_cylinders") + "[" + std::to_string(i) + "]");
      q.allow_only({"lon_deg", "lat_deg", "radius_m", "floor_m", "ceiling_m"});
      g.no_fly_cylinders.push_back({q.number("lon_deg"), q.number("lat_deg"),
                                    q.number("radius_m"), optional_number(q, "floor_m"),
                                    optional_number(q, "ceiling_m")});
    }
  }
  g.start = read_endpoint(root.object("start"));
  g.target = read_endpoint(root.object("target"));

  const ObjectReader l = root.object("lattice");
  l.allow_only({"n", "h_x_m", "h_y_m", "h_z_m", "lambda_y", "lambda_z"});
  if (const json* n = l.find("n"); n != nullptr && *n != "auto") {
    const char* rule = "expected an integer >= 3 or \"auto\"";
    if (!n->is_number_integer() || n->get<long long>() > std::numeric_limits<int>::max() ||
        n->get<long long>() < std::numeric_limits<int>::min()) {
      throw InputError(l.child("n"), quote_value(*n), rule);
    }
    s.lattice.n = static_cast<int>(n->get<long long>());
  }
  g.h_x_m = l.number("h_x_m");
  g.h_y_m = l.number("h_y_m");
  g.h_z_m = l.number("h_z_m");
  s.lattice.lambda_y = l.number("lambda_y");
  s.lattice.lambda_z = l.number("lambda_z");

  const ObjectReader c = root.object("constraints");
  c.allow_only({"min_segment_m", "max_turn_deg", "max_climb_deg", "max_dive_deg", "clearance_m",
                "z_max_m", "sampling_step_m"});
  g.min_segment_m = c.number("min_segment_m");
  s.constraints.max_turn_deg = c.number("max_turn_deg");
  s.constraints.max_climb_deg = c.number("max_climb_deg");
  s.constraints.max_dive_deg = optional_number(c, "max_dive_deg");
  g.clearance_m = c.number("clearance_m");
  g.z_max_m = c.number("z_max_m");
  g.sampling_step_m = c.number("sampling_step_m");

  const ObjectReader w = root.object("cost");
  w.allow_only({"w1", "w2"});
  s.cost = {w.number("w1"), w.number("w2")};

  s.terrain.kind = TerrainKind::geo_raster;
  s.terrain.raster_path = g.raster_path;
  s.threats = Threats{};
  s.geo = std::move(g);
  return s;
}

nlohmann::ordered_json geo_scenario_to_json(const Scenario& s) {
  using json = nlohmann::ordered_json;  // keys in the documented order
  const GeoSpec& g = *s.geo;
  json terrain = {{"kind", "geo_raster"}, {"path", g.raster_path}};
  if (g.raster.nodata == NodataPolicy::fill_value) {
    terrain["nodata"] = g.raster.fill_value_m;
  } else {
    terrain["nodata"] = to_string(g.raster.nodata);
  }
  if (g.raster.cell_m) terrain["cell_m"] = *g.raster.cell_m;
  if (g.raster.allow_remote) terrain["allow_remote"] = true;
  json peaks = json::array();
  for (const GeoPeak& p : g.gaussian_peaks) {
    peaks.push_back({{"h_m", p.h_m},
                     {"lon_deg", p.lon_deg},
                     {"lat_deg", p.lat_deg},
                     {"x1_m", p.x1_m},
                     {"y1_m", p.y1_m}});
  }
  json cylinders = json::array();
  for (const GeoCylinder& z : g.no_fly_cylinders) {
    json c = {{"lon_deg", z.lon_deg}, {"lat_deg", z.lat_deg}, {"radius_m", z.radius_m}};
    if (z.floor_m) c["floor_m"] = *z.floor_m;
    if (z.ceiling_m) c["ceiling_m"] = *z.ceiling_m;
    cylinders.push_back(c);
  }
  auto endpoint = [](const GeoEndpoint& e) {
    return json{{"lon_deg", e.lon_deg},
                {"lat_deg", e.lat_deg},
                {"alt_m", e.alt_m},
                {"alt_ref", to_string(e.ref)}};
  };
  json constraints = {{"min_segment_m", g.min_segment_m},
                      {"max_turn_deg", s.constraints.max_turn_deg},
                      {"max_climb_deg", s.constraints.max_climb_deg},
                      {"clearance_m", g.clearance_m},
                      {"z_max_m", g.z_max_m},
                      {"sampling_step_m", g.sampling_step_m}};
  if (s.constraints.max_dive_deg) constraints["max_dive_deg"] = *s.constraints.max_dive_deg;
  return {{"name", s.name},
          {"terrain", terrain},
          {"frame",
           {{"stage_axis", to_string(g.stage_axis)},
            {"corridor_half_width_m", g.corridor_half_width_m},
            {"margin_m", g.margin_m}}},
          {"threats", {{"gaussian_peaks", peaks}, {"no_fly_cylinders", cylinders}}},
          {"start", endpoint(g.start)},
          {"target", endpoint(g.target)},
          {"lattice",
           {{"n", s.lattice.n ? json(*s.lattice.n) : json("auto")},
            {"h_x_m", g.h_x_m},
            {"h_y_m", g.h_y_m},
            {"h_z_m", g.h_z_m},
            {"lambda_y", s.lattice.lambda_y},
            {"lambda_z", s.lattice.lambda_z}}},
          {"constraints", constraints},
          {"cost", {{"w1", s.cost.w1}, {"w2", s.cost.w2}}}};
}

}  // namespace uavplan::detail
