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

namespace {

FlightSpec flight_from_json(const ObjectReader& r) {
  r.allow_only({"turn_radius_m", "bank_deg", "acceptance_radius_m", "altitude"});
  FlightSpec f;
  f.turn_radius_m = optional_number(r, "turn_radius_m");
  f.bank_deg = optional_number(r, "bank_deg");
  f.acceptance_radius_m = optional_number(r, "acceptance_radius_m");
  const std::string alt = r.string("altitude");
  if (alt == "linear") {
    f.altitude = FlightAltitude::linear;
  } else if (alt == "early") {
    f.altitude = FlightAltitude::early;
  } else {
    throw InputError(r.child("altitude"), "\"" + alt + "\"", "expected \"linear\" or \"early\"");
  }
  return f;
}

}  // namespace

VehicleSpec vehicle_from_json(const nlohmann::json& j, const std::string& path) {
  const ObjectReader r(j, path);
  r.allow_only({"type", "firmware", "cruise_speed_mps", "hover_speed_mps", "takeoff", "flight"});
  VehicleSpec v;
  const std::string type = r.string("type");
  if (type == "multirotor") {
    v.type = VehicleType::multirotor;
  } else if (type == "fixed_wing") {
    v.type = VehicleType::fixed_wing;
  } else {
    throw InputError(r.child("type"), "\"" + type + "\"",
                     "expected \"multirotor\" or \"fixed_wing\"");
  }
  if (r.find("firmware") != nullptr) {
    const std::string fw = r.string("firmware");
    if (fw == "px4") {
      v.firmware = Firmware::px4;
    } else if (fw == "ardupilot") {
      v.firmware = Firmware::ardupilot;
    } else {
      throw InputError(r.child("firmware"), "\"" + fw + "\"", "expected \"px4\" or \"ardupilot\"");
    }
  }
  v.cruise_speed_mps = r.number("cruise_speed_mps");
  v.hover_speed_mps = optional_number(r, "hover_speed_mps");
  v.takeoff = r.boolean("takeoff");
  if (const json* f = r.find("flight"); f != nullptr) {
    v.flight = flight_from_json(ObjectReader(*f, r.child("flight")));
  }
  return v;
}

MissionDatums datums_from_json(const nlohmann::json& scenario, const std::string& path) {
  MissionDatums out;
  auto text_at = [&](const char* section, const char* key) -> const json* {
    if (!scenario.is_object() || !scenario.contains(section)) return nullptr;
    const json& s = scenario[section];
    if (!s.is_object() || !s.contains(key)) return nullptr;
    const json& v = s[key];
    if (!v.is_string()) {
      throw InputError(path + "." + section + "." + key, quote_value(v), "expected a string");
    }
    return &v;
  };
  const std::string dem_key = path + ".terrain.vertical_datum";
  const std::string mission_key = path + ".mission.altitude_datum";
  if (const json* v = text_at("terrain", "vertical_datum")) {
    out.dem = parse_vertical_datum(v->get<std::string>(), dem_key);
  }
  out.mission = out.dem;
  if (const json* v = text_at("mission", "altitude_datum")) {
    out.mission = parse_vertical_datum(v->get<std::string>(), mission_key);
    if (out.dem == VerticalDatum::unstated) {
      throw InputError(mission_key, quote_value(*v), "needs " + dem_key + " to convert from");
    }
  }
  return out;
}

bool is_geo_scenario_json(const nlohmann::json& j) {
  if (!j.is_object()) return false;
  auto t = j.find("terrain");
  if (t == j.end() || !t->is_object()) return false;
  auto k = t->find("kind");
  return k != t->end() && *k == "geo_raster";
}

namespace {

// One raster path made absolute against the scenario's folder (a /vsi path is kept).
std::string absolute_raster_path(const std::string& given, const std::string& base_dir) {
  std::filesystem::path p(given);
  if (!p.empty() && p.is_relative() && p.string().rfind("/vsi", 0) != 0) {
    p = std::filesystem::absolute(std::filesystem::path(base_dir.empty() ? "." : base_dir) / p)
            .lexically_normal();
  }
  return detail::resolve_archive_path(p.string(), base_dir);
}

// terrain.path: a string, or an array of strings (tiles GDAL mosaics); a list of one is that
// path. Each entry is refused by its index: not a string, empty.
void read_raster_paths(const ObjectReader& t, const std::string& base_dir, GeoSpec& g) {
  const json& v = t.require("path");
  if (!v.is_array()) {
    g.raster_path = absolute_raster_path(t.string("path"), base_dir);
    return;
  }
  if (v.empty()) {
    throw InputError(t.child("path"), "[]",
                     "must name at least one raster file (a string, or an array of tiles)");
  }
  std::vector<std::string> tiles;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string field = t.child("path") + "[" + std::to_string(i) + "]";
    if (!v[i].is_string()) {
      throw InputError(field, quote_value(v[i]),
                       std::string("expected a string (a raster file), got ") + v[i].type_name());
    }
    if (v[i].get_ref<const std::string&>().empty()) {
      throw InputError(field, "\"\"", "must name a raster file");
    }
    tiles.push_back(absolute_raster_path(v[i].get<std::string>(), base_dir));
  }
  if (tiles.size() == 1) {
    g.raster_path = tiles[0];
  } else {
    g.raster_tiles = tiles;
    g.raster_path = raster_list_name(tiles);
  }
}

// terrain: the raster (made absolute against the scenario's folder), its no-data policy,
// planning-grid step and CRS.
void read_geo_terrain(const ObjectReader& root, const std::string& base_dir, GeoSpec& g) {
  const ObjectReader t = root.object("terrain");
  // Keys of earlier versions whose promise was more than they gave: refused, naming what replaces
  // them (a fill of a void is no statement about its ground).
  if (t.find("avoid_filled") != nullptr) {
    throw InputError(t.child("avoid_filled"), quote_value(*t.find("avoid_filled")),
                     "no longer a key: legs over no-data voids are infeasible by default now "
                     "(terrain.nodata \"unknown\"); remove it, or state an upper bound of the "
                     "ground in voids with terrain.void_ground_max_m or "
                     "terrain.void_rim_allowance_m to fly over them");
  }
  t.allow_only({"kind", "path", "nodata", "void_ground_max_m", "void_rim_allowance_m", "cell_m",
                "crs", "allow_remote", "vertical_datum"},
               " for kind \"geo_raster\"");
  if (t.find("allow_remote") != nullptr) g.raster.allow_remote = t.boolean("allow_remote");
  read_raster_paths(t, base_dir, g);
  if (const json* nd = t.find("nodata"); nd != nullptr) {
    const std::string replaced =
        "; no fill of a void is a statement about its ground (the real ground may stand above "
        "any fill): legs over voids are infeasible unless you state an upper bound of their "
        "ground, with terrain.void_ground_max_m (metres) or terrain.void_rim_allowance_m "
        "(metres above the void's highest rim cell)";
    if (nd->is_number()) {
      throw InputError(t.child("nodata"), quote_value(*nd),
                       "a fill height is no longer accepted; if it is an upper bound of the "
                       "ground in every void, write it as terrain.void_ground_max_m" +
                           replaced);
    } else if (*nd == "error") {
      g.raster.nodata = NodataPolicy::error;
    } else if (*nd == "unknown") {
      g.raster.nodata = NodataPolicy::unknown;
    } else if (*nd == "fill_min" || *nd == "fill_nearest" || *nd == "fill_border") {
      throw InputError(
          t.child("nodata"), quote_value(*nd),
          "no longer accepted: expected \"unknown\" (the default) or \"error\"" + replaced);
    } else {
      throw InputError(t.child("nodata"), quote_value(*nd),
                       "expected \"unknown\" (the default: voids are unknown ground) or "
                       "\"error\" (refuse any no-data cell in the region)");
    }
  }
  g.raster.void_ground_max_m = optional_number(t, "void_ground_max_m");
  g.raster.void_rim_allowance_m = optional_number(t, "void_rim_allowance_m");
  g.raster.cell_m = optional_number(t, "cell_m");
  if (t.find("vertical_datum") != nullptr) {
    g.vertical_datum = parse_vertical_datum(t.string("vertical_datum"), t.child("vertical_datum"));
  }
  if (t.find("crs") != nullptr) {
    g.raster.crs = t.string("crs");
    if (g.raster.crs.empty()) {
      throw InputError(t.child("crs"), "\"\"",
                       "must name a CRS (e.g. \"EPSG:32613\"), or be left out");
    }
  }
}

// frame: the stage axis, corridor and margins.
void read_geo_frame(const ObjectReader& root, GeoSpec& g) {
  const ObjectReader f = root.object("frame");
  f.allow_only({"stage_axis", "corridor_half_width_m", "margin_m", "track_tolerance_m"});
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
  if (const auto tol = optional_number(f, "track_tolerance_m")) g.raster.track_tolerance_m = *tol;
}

// threats: peaks and no-fly cylinders by lon/lat and metres.
void read_geo_threats(const ObjectReader& root, GeoSpec& g) {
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
      g.no_fly_cylinders.push_back({q.number("lon_deg"), q.number("lat_deg"), q.number("radius_m"),
                                    optional_number(q, "floor_m"),
                                    optional_number(q, "ceiling_m")});
    }
  }
}

// constraints: limits in metres and degrees, and the clearance rule.
void read_geo_constraints(const ObjectReader& root, Scenario& s, GeoSpec& g) {
  const ObjectReader c = root.object("constraints");
  c.allow_only({"min_segment_m", "max_turn_deg", "max_climb_deg", "max_dive_deg", "clearance_m",
                "z_max_m", "sampling_step_m", "clearance_check", "source_step_m", "max_agl_m",
                "dem_error_m"});
  g.min_segment_m = c.number("min_segment_m");
  s.constraints.max_turn_deg = c.number("max_turn_deg");
  s.constraints.max_climb_deg = c.number("max_climb_deg");
  s.constraints.max_dive_deg = optional_number(c, "max_dive_deg");
  g.clearance_m = c.number("clearance_m");
  g.z_max_m = c.number("z_max_m");
  g.sampling_step_m = c.number("sampling_step_m");
  if (c.find("clearance_check") != nullptr) {
    const std::string rule = c.string("clearance_check");
    if (rule == "certified") {
      g.clearance_check = ClearanceCheck::certified;
    } else if (rule == "sampled") {
      g.clearance_check = ClearanceCheck::sampled;
    } else {
      throw InputError(c.child("clearance_check"), "\"" + rule + "\"",
                       "expected \"certified\" or \"sampled\"");
    }
  }
  if (const auto step = optional_number(c, "source_step_m")) g.source_step_m = *step;
  g.max_agl_m = optional_number(c, "max_agl_m");
  if (const auto e = optional_number(c, "dem_error_m")) g.dem_error_m = *e;
}

// mission: what the exported altitudes are heights above. Converting needs the DEM's own datum.
void read_geo_mission(const ObjectReader& root, GeoSpec& g) {
  if (root.find("mission") == nullptr) return;
  const ObjectReader m = root.object("mission");
  m.allow_only({"altitude_datum"});
  const std::string text = m.string("altitude_datum");
  g.altitude_datum = parse_vertical_datum(text, m.child("altitude_datum"));
  if (g.vertical_datum == VerticalDatum::unstated) {
    throw InputError(
        m.child("altitude_datum"), "\"" + text + "\"",
        "needs terrain.vertical_datum, the datum of the DEM's heights (\"egm96\" "
        "for SRTM and DTED, \"ellipsoid\"), to convert the mission's altitudes from "
        "it; state it, or leave mission.altitude_datum out to write the DEM's heights");
  }
}

}  // namespace

Scenario geo_scenario_from_json(const nlohmann::json& j, const std::string& base_dir) {
  const ObjectReader root(j, "");
  root.allow_only({"name", "terrain", "frame", "threats", "start", "target", "lattice",
                   "constraints", "cost", "vehicle", "mission"},
                  " for a geo scenario (terrain.kind \"geo_raster\")");
  Scenario s;
  GeoSpec g;
  s.name = root.find("name") != nullptr ? root.string("name") : "unnamed";

  read_geo_terrain(root, base_dir, g);
  read_geo_mission(root, g);
  read_geo_frame(root, g);
  read_geo_threats(root, g);
  g.start = read_endpoint(root.object("start"));
  g.target = read_endpoint(root.object("target"));

  const ObjectReader l = root.object("lattice");
  l.allow_only({"n", "h_x_m", "h_y_m", "h_z_m", "lambda_y", "lambda_z"});
  s.lattice.n = read_plane_count(l);
  g.h_x_m = l.number("h_x_m");
  g.h_y_m = l.number("h_y_m");
  g.h_z_m = l.number("h_z_m");
  s.lattice.lambda_y = l.number("lambda_y");
  s.lattice.lambda_z = l.number("lambda_z");

  read_geo_constraints(root, s, g);
  const ObjectReader w = root.object("cost");
  w.allow_only({"w1", "w2"});
  s.cost = {w.number("w1"), w.number("w2")};
  if (const json* v = root.find("vehicle"); v != nullptr)
    g.vehicle = vehicle_from_json(*v, "vehicle");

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
  if (!g.raster_tiles.empty()) terrain["path"] = g.raster_tiles;
  terrain["nodata"] = to_string(g.raster.nodata);
  if (g.raster.void_ground_max_m) terrain["void_ground_max_m"] = *g.raster.void_ground_max_m;
  if (g.raster.void_rim_allowance_m) {
    terrain["void_rim_allowance_m"] = *g.raster.void_rim_allowance_m;
  }
  if (g.raster.cell_m) terrain["cell_m"] = *g.raster.cell_m;
  if (!g.raster.crs.empty()) terrain["crs"] = g.raster.crs;
  if (g.vertical_datum != VerticalDatum::unstated) {
    terrain["vertical_datum"] = to_string(g.vertical_datum);
  }
  // The optional keys are written when they differ from their defaults, so that a scenario
  // read and written back is the file the user wrote.
  const GeoSpec defaults;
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
  if (g.max_agl_m) constraints["max_agl_m"] = *g.max_agl_m;
  if (g.dem_error_m != defaults.dem_error_m) constraints["dem_error_m"] = g.dem_error_m;
  if (g.clearance_check != defaults.clearance_check) {
    constraints["clearance_check"] = to_string(g.clearance_check);
  }
  if (g.source_step_m != defaults.source_step_m) constraints["source_step_m"] = g.source_step_m;
  if (s.constraints.max_dive_deg) constraints["max_dive_deg"] = *s.constraints.max_dive_deg;
  json frame = {{"stage_axis", to_string(g.stage_axis)},
                {"corridor_half_width_m", g.corridor_half_width_m},
                {"margin_m", g.margin_m}};
  if (g.raster.track_tolerance_m != defaults.raster.track_tolerance_m) {
    frame["track_tolerance_m"] = g.raster.track_tolerance_m;
  }
  json out = {{"name", s.name},
              {"terrain", terrain},
              {"frame", frame},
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
  if (g.vehicle) {
    const VehicleSpec& v = *g.vehicle;
    json vehicle = {{"type", to_string(v.type)},
                    {"firmware", to_string(v.firmware)},
                    {"cruise_speed_mps", v.cruise_speed_mps}};
    if (v.hover_speed_mps) vehicle["hover_speed_mps"] = *v.hover_speed_mps;
    vehicle["takeoff"] = v.takeoff;
    if (v.flight) {
      const FlightSpec& f = *v.flight;
      json flight = {{"altitude", to_string(f.altitude)}};
      if (f.turn_radius_m) flight["turn_radius_m"] = *f.turn_radius_m;
      if (f.bank_deg) flight["bank_deg"] = *f.bank_deg;
      if (f.acceptance_radius_m) flight["acceptance_radius_m"] = *f.acceptance_radius_m;
      vehicle["flight"] = flight;
    }
    out["vehicle"] = vehicle;
  }
  if (g.altitude_datum) out["mission"] = {{"altitude_datum", to_string(*g.altitude_datum)}};
  return out;
}

}  // namespace uavplan::detail
