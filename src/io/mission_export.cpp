// Mission writers. JSON formats through nlohmann (QGroundControl .plan: fileType "Plan", mission
// items of MAV_CMD_NAV_WAYPOINT with the MAVLink frame stated), KML and GeoJSON through GDAL/OGR's
// drivers (3-D LineString, absolute altitudes), the MAVLink WPL 110 text and a CSV by hand.
// Heading is the initial great-circle bearing of the leg leaving a node; leg length is the
// model's 3-D segment length (the local frame is conformal and its scale error over a few tens
// of km is below 1e-5).
#include "uavplan/io/mission_export.hpp"

#include <cmath>
#include <cstdio>
#include <mutex>
#include <optional>
#include <sstream>

#include "io/detail/geo_scenario_json.hpp"
#include "io/detail/mavlink.hpp"
#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/geo/vertical_datum.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/geo_frame_json.hpp"
#include "uavplan/io/result_file.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

using nlohmann::json;
using namespace detail;

namespace {

double bearing_deg(const MissionNode& a, const MissionNode& b) {
  const double p1 = deg_to_rad(a.lat_deg), p2 = deg_to_rad(b.lat_deg);
  const double dl = deg_to_rad(b.lon_deg - a.lon_deg);
  const double y = std::sin(dl) * std::cos(p2);
  const double x = std::cos(p1) * std::sin(p2) - std::sin(p1) * std::cos(p2) * std::cos(dl);
  double h = rad_to_deg(std::atan2(y, x));
  if (h < 0) h += 360.0;
  return h;
}

std::string num(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// v rounded up to the format's decimals: an altitude a file states is never below the planned
// one, so rounding cannot take a node under the clearance (model/boundary.hpp keeps it below
// z_max by far more than a decimal).
double round_up(double v, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::ceil(v * scale) / scale;
}

// What a GeoJSON feature's properties and a KML placemark carry besides the line: the
// result's status and verdict, and (forced export only) the warning that it must not be flown.
struct LineLabel {
  std::string name;
  std::string status;
  bool feasible = false;
  std::string warning;
  VerticalDatum datum = VerticalDatum::unstated;  // what the altitudes are heights above
};

void write_ogr_line(const std::vector<MissionNode>& nodes, const std::string& out,
                    const std::string& driver_name, const detail::GdalOptions& options,
                    const detail::GdalOptions& layer_options, const LineLabel& label) {
  const detail::GdalBackend& gdal = detail::gdal_backend();
  if (!gdal.has_vector_driver(driver_name))
    throw InputError(out, "", "GDAL has no " + driver_name + " driver");
  // "Name" and "Description" are the fields OGR's KML driver writes as <name> and <description>.
  detail::GdalLineFeature feature;
  feature.name = label.name;
  feature.description =
      (label.warning.empty() ? "uavplan result: status " + label.status + ", feasible"
                             : label.warning) +
      "; altitudes above " + describe(label.datum);
  feature.altitude_datum = to_string(label.datum);
  feature.status = label.status;
  feature.feasible = label.feasible;
  // Altitudes rounded up at the writer's 9 decimals (COORDINATE_PRECISION below).
  for (const MissionNode& n : nodes) {
    feature.points.push_back({n.lon_deg, n.lat_deg, round_up(n.alt_amsl_m, 9)});
  }
  // The driver writes a temporary of the same extension, which replaces out only when complete.
  write_file_atomic_via(out, [&](const std::string& temp) {
    const std::string why = gdal.write_line(driver_name, temp, options, layer_options, feature);
    if (!why.empty()) throw IoError(out + ": " + why);
  });
}

}  // namespace

json geo_result_json(const Problem& problem, const Trajectory& nodes) {
  const GeoFrame& frame = *problem.geo_frame();
  const GeoRasterInfo& r = problem.geo_raster_info();
  const GeoSpec& g = *problem.scenario().geo;
  std::vector<double> lons, lats;
  for (const Vec3& p : nodes) {
    double lon, lat;
    frame.to_geo(p.x, p.y, lon, lat);
    lons.push_back(lon), lats.push_back(lat);
  }
  // The altitude the mission states (export's), beside the model's, when the datums differ.
  const bool convert = g.mission_datum() != g.vertical_datum;
  const std::vector<double> shift =
      vertical_shift_m(g.vertical_datum, g.mission_datum(), lons, lats);
  json list = json::array();
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Vec3& p = nodes[i];
    const double lon = lons[i], lat = lats[i];
    // Ground is the source DEM's (what the aircraft flies over); the planning grid's upper
    // envelope beside it.
    const double planning = problem.terrain().height_km(p.x, p.y) * 1e3;
    const double ground =
        problem.source_raster() ? problem.source_raster()->height_km(p.x, p.y) * 1e3 : planning;
    list.push_back({{"lon_deg", lon},
                    {"lat_deg", lat},
                    {"alt_amsl_m", p.z * 1e3},
                    {"ground_m", ground},
                    {"agl_m", p.z * 1e3 - ground},
                    {"planning_ground_m", planning}});
    if (convert) list.back()["alt_mission_m"] = p.z * 1e3 + shift[i];
  }
  const Extent map = problem.terrain().extent();
  return {{"frame", geo_frame_to_json(frame)},
          {"map_extent_km",
           {{"x_min", map.x_min_km},
            {"x_max", map.x_max_km},
            {"y_min", map.y_min_km},
            {"y_max", map.y_max_km}}},
          {"raster",
           {{"opened", r.opened_path},
            {"driver", r.driver},
            {"source_crs", r.source_crs},
            {"crs_assumed_wgs84", r.crs_assumed},
            {"crs_from_scenario", r.crs_from_scenario},
            {"source_cell_m", r.source_cell_m},
            {"cell_m", r.cell_m},
            {"source_cells_read", r.source_cells_read},
            {"source_box_cells", r.source_box_cells},
            {"nodata_filled", r.nodata_filled},
            {"nodata_voids", r.nodata_voids},
            {"largest_void_cells", r.largest_void_cells},
            {"planning_grid", "upper envelope of the source (bilinear between cell centres)"},
            {"track_tolerance_m", r.track_tolerance_m},
            {"envelope_raise_max_m", r.envelope_raise_max_m},
            {"envelope_raise_mean_m", r.envelope_raise_mean_m},
            {"walled_nodes", r.walled_nodes}}},
          {"vertical_datum",
           {{"dem", to_string(g.vertical_datum)},
            {"mission", to_string(g.mission_datum())},
            {"grid", convert ? json(kEgm96Grid) : json(nullptr)}}},
          {"nodes", list}};
}

namespace {

// The two trajectory fields of a result describe one path: nodes (km, what is written) and
// geo.nodes (lon/lat/AMSL, what a reader of the result sees). Both come from the same doubles
// through the same frame, so they agree to far below a millimetre; one edited alone is refused.
void check_geo_node(const std::string& source, std::size_t i, const MissionNode& n, const json& g) {
  const double lon = g.value("lon_deg", std::nan("")), lat = g.value("lat_deg", std::nan(""));
  const double alt = g.value("alt_amsl_m", std::nan(""));
  const double apart_m =
      std::hypot((lon - n.lon_deg) * std::cos(deg_to_rad(n.lat_deg)), lat - n.lat_deg) * 111320.0;
  const double dz_m = std::abs(alt - n.alt_amsl_m);
  if (!(apart_m <= 1e-3 && dz_m <= 1e-3)) {
    throw InputError(source, "geo.nodes[" + std::to_string(i) + "]",
                     "disagrees with nodes[" + std::to_string(i) + "] (" +
                         format_fixed(apart_m, 3) + " m apart, altitudes " + format_fixed(alt, 3) +
                         " and " + format_fixed(n.alt_amsl_m, 3) +
                         " m AMSL): the two trajectory fields must describe one path; re-run "
                         "`uavplan plan --out` rather than edit one of them");
  }
}

// The trajectory runs from the placed S to the placed T (problem.start, problem.target), within
// the evaluator's endpoint tolerance.
void check_endpoints(const json& result, const std::string& source) {
  const json& km = result["nodes"];
  auto at = [](const json& p) {
    return Vec3{p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
  };
  const double tolerance_km = EvaluateOptions{}.endpoint_tolerance_km;
  const std::pair<const char*, std::size_t> ends[] = {{"start", 0}, {"target", km.size() - 1}};
  for (const auto& [key, i] : ends) {
    const Vec3 want = at(result["problem"][key]);
    const double err_km = distance(at(km[i]), want);
    if (!(err_km <= tolerance_km)) {
      throw InputError(source, "nodes[" + std::to_string(i) + "]",
                       std::string("is ") + format_fixed(err_km * 1e3, 3) + " m from problem." +
                           key + " (" + (i == 0 ? "S" : "T") +
                           "): a trajectory must run from S to T; not exported");
    }
  }
}

}  // namespace

std::vector<MissionNode> mission_nodes(const json& result, const std::string& source) {
  if (!result.is_object() || !result.contains("geo") || !result["geo"].is_object()) {
    throw InputError(source, "",
                     "not a geo-referenced result (no \"geo\" section): export needs "
                     "a result of a geo scenario (terrain.kind \"geo_raster\")");
  }
  const json& geo = result["geo"];
  const auto frame = geo_frame_from_json(geo.value("frame", json()), source + ": geo.frame");
  if (!result.contains("nodes") || !result["nodes"].is_array() || result["nodes"].empty()) {
    throw InputError(source, "", "result has no trajectory to export");
  }
  const json& km = result["nodes"];
  const json& gn = geo.value("nodes", json::array());
  if (!gn.is_array() || gn.size() != km.size()) {
    throw InputError(source, "", "geo.nodes does not match nodes");
  }
  std::vector<MissionNode> out;
  for (std::size_t i = 0; i < km.size(); ++i) {
    const json& p = km[i];
    if (!p.is_array() || p.size() != 3 || !gn[i].contains("ground_m")) {
      throw InputError(source, "nodes[" + std::to_string(i) + "]", "expected [x, y, z] in km");
    }
    MissionNode n;
    frame->to_geo(p[0].get<double>(), p[1].get<double>(), n.lon_deg, n.lat_deg);
    n.alt_amsl_m = p[2].get<double>() * 1e3;
    n.ground_m = gn[i]["ground_m"].get<double>();
    check_geo_node(source, i, n, gn[i]);
    out.push_back(n);
  }
  check_endpoints(result, source);
  return out;
}

namespace {

// The scenario's no-fly cylinders as QGroundControl geofence exclusion circles ({"circle":
// {"center": [lat, lon], "radius": m}, "inclusion": false, "version": 1}, as QGCFenceCircle
// saves them). A QGC circle has no altitude band, so a cylinder with a floor or ceiling becomes a
// fence of full height: stricter than the planner's, never looser.
json fence_circles(const json& result, const std::string& source) {
  json circles = json::array();
  if (!result.contains("scenario")) return circles;
  const json& sc = result["scenario"];
  if (!sc.contains("threats") || !sc["threats"].contains("no_fly_cylinders")) return circles;
  const json& list = sc["threats"]["no_fly_cylinders"];
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = "scenario.threats.no_fly_cylinders[" + std::to_string(i) + "]";
    const json& c = list[i];
    for (const char* key : {"lon_deg", "lat_deg", "radius_m"}) {
      if (!c.is_object() || !c.contains(key) || !c[key].is_number()) {
        throw InputError(source, field + "." + key, "expected a number (geo scenario layout)");
      }
    }
    circles.push_back(
        {{"circle",
          {{"center", json::array({c["lat_deg"].get<double>(), c["lon_deg"].get<double>()})},
           {"radius", c["radius_m"].get<double>()}}},
         {"inclusion", false},
         {"version", 1}});
  }
  return circles;
}

}  // namespace

MissionEnd parse_mission_end(const std::string& name) {
  if (name == "auto") return MissionEnd::automatic;
  if (name == "land") return MissionEnd::land;
  if (name == "rtl") return MissionEnd::rtl;
  if (name == "loiter") return MissionEnd::loiter;
  if (name == "none") return MissionEnd::none;
  throw InputError("--end", name, "expected auto, land, rtl, loiter or none");
}

const char* to_string(MissionEnd end) {
  switch (end) {
    case MissionEnd::automatic:
      return "auto";
    case MissionEnd::land:
      return "land";
    case MissionEnd::rtl:
      return "rtl";
    case MissionEnd::loiter:
      return "loiter";
    case MissionEnd::none:
      return "none";
  }
  return "?";
}

MissionEnd resolve_mission_end(MissionEnd end, VehicleType type) {
  const bool multirotor = type == VehicleType::multirotor;
  if (end == MissionEnd::automatic) return multirotor ? MissionEnd::land : MissionEnd::loiter;
  if (end == MissionEnd::land && !multirotor) {
    throw InputError("--end", "land",
                     "a fixed wing lands along an approach (a glide from a waypoint to a "
                     "touchdown point ahead of it, PX4 FW_LND_ANG) that the planner does not "
                     "plan; use loiter or rtl, or add a landing pattern in QGroundControl");
  }
  return end;
}

namespace {

// The evaluator's map (geo.map_extent_km of the result), for the inclusion fence; nullopt for a
// result written before it was stated.
std::optional<Extent> map_extent(const json& result, const std::string& source) {
  const json& geo = result["geo"];
  if (!geo.contains("map_extent_km")) return std::nullopt;
  const json& m = geo["map_extent_km"];
  Extent e;
  const std::pair<const char*, double*> keys[] = {{"x_min", &e.x_min_km},
                                                  {"x_max", &e.x_max_km},
                                                  {"y_min", &e.y_min_km},
                                                  {"y_max", &e.y_max_km}};
  for (const auto& [key, dst] : keys) {
    if (!m.is_object() || !m.contains(key) || !m[key].is_number() ||
        !std::isfinite(m[key].get<double>())) {
      throw InputError(source, std::string("geo.map_extent_km.") + key, "expected a finite number");
    }
    *dst = m[key].get<double>();
  }
  if (!(e.x_max_km > e.x_min_km && e.y_max_km > e.y_min_km)) {
    throw InputError(source, "geo.map_extent_km", "expected x_max > x_min and y_max > y_min");
  }
  return e;
}

}  // namespace

MissionFormat parse_mission_format(const std::string& name) {
  if (name == "qgc") return MissionFormat::qgc;
  if (name == "wpl") return MissionFormat::wpl;
  if (name == "kml") return MissionFormat::kml;
  if (name == "geojson") return MissionFormat::geojson;
  if (name == "csv") return MissionFormat::csv;
  throw InputError("--format", name, "expected qgc, wpl, kml, geojson or csv");
}

const char* to_string(MissionFormat format) {
  switch (format) {
    case MissionFormat::qgc:
      return "qgc";
    case MissionFormat::wpl:
      return "wpl";
    case MissionFormat::kml:
      return "kml";
    case MissionFormat::geojson:
      return "geojson";
    case MissionFormat::csv:
      return "csv";
  }
  return "?";
}

namespace {

// A string member of the result, "" when absent or not a string.
std::string string_at(const json& result, const char* key) {
  if (!result.is_object() || !result.contains(key) || !result[key].is_string()) return "";
  return result[key].get<std::string>();
}

}  // namespace

std::string export_refusal(const json& result) {
  const std::string s = string_at(result, "status");
  const json* eval =
      result.is_object() && result.contains("evaluation") ? &result["evaluation"] : nullptr;
  const bool feasible = eval != nullptr && eval->is_object() && eval->contains("feasible") &&
                        (*eval)["feasible"] == true;
  if (s == "solved" && feasible) return "";
  std::string why = "the result is not a flyable trajectory: status " +
                    (s.empty() ? std::string("missing") : "\"" + s + "\"") + ", evaluation " +
                    (feasible ? "feasible" : "infeasible");
  if (const std::string m = string_at(result, "message"); !m.empty()) why += " (" + m + ")";
  return why;
}

void check_mission_altitude(MissionFormat format, MissionAltitude altitude) {
  if (altitude == MissionAltitude::amsl) return;
  switch (format) {
    case MissionFormat::qgc:
    case MissionFormat::wpl:
      return;
    case MissionFormat::kml:
      // KML's relativeToGround is height above the ground under each point, not above home:
      // writing our altitudes so would fly a different path.
      throw InputError("--altitude", "relative",
                       "kml has no altitude relative to home (relativeToGround is above the "
                       "ground under each point); kml is written AMSL (altitudeMode absolute)");
    case MissionFormat::geojson:
      throw InputError("--altitude", "relative",
                       "GeoJSON has no altitude reference other than the coordinates' own; "
                       "geojson is written AMSL");
    case MissionFormat::csv:
      throw InputError("--altitude", "relative",
                       "csv is written AMSL with the height above ground beside it (columns "
                       "alt_amsl_m, agl_m); there is no home-relative column");
  }
}

namespace {

// MAV_CMD_NAV_WAYPOINT param 2 of each node under the scenario's flight model
// (docs/real-terrain.md, "The path as flown"): a multirotor's acceptance radius at every waypoint;
// a fixed wing's corner distance R tan(turn / 2) at each interior one, where its turn must begin (0
// at S and T, the autopilot's default). Rounded down to the centimetre, so the switch never comes
// earlier than the corner the evaluator certified. Without a flight model every param 2 stays 0.
std::vector<double> acceptance_radii(const json& result, const VehicleSpec& vehicle) {
  const json& km = result["nodes"];
  std::vector<double> out(km.size(), 0.0);
  if (!vehicle.flight) return out;
  const double r_m = vehicle.flight_radius_m();
  auto node = [&](std::size_t i) {
    return Vec3{km[i][0].get<double>(), km[i][1].get<double>(), km[i][2].get<double>()};
  };
  auto down = [](double m) { return std::floor(m * 100.0) / 100.0; };
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (vehicle.type == VehicleType::multirotor) {
      out[i] = down(r_m);
    } else if (i > 0 && i + 1 < out.size()) {
      FlightModel f;
      f.radius_km = r_m * 1e-3;
      out[i] = down(corner_distance_km(f, turn_angle_rad(node(i - 1), node(i), node(i + 1))) * 1e3);
    }
  }
  return out;
}

// What the text formats share: the nodes, home (the ground under S, where the vehicle arms, the
// reference of relative altitudes), the vehicle, the verdict the file carries and how it ends.
struct MissionText {
  const json& result;
  const std::string& source;
  const std::vector<MissionNode>& nodes;
  MissionNode home;
  bool relative;
  VehicleSpec vehicle;
  bool has_vehicle;  // the scenario states a vehicle section (speed items come from it)
  bool feasible;
  std::string warning;
  MissionEnd end;                    // resolved: never automatic
  std::optional<Extent> map_km;      // the evaluator's map, for the inclusion fence
  std::vector<double> acceptance_m;  // per node: MAV_CMD_NAV_WAYPOINT param 2 (0: default)
  MissionDatums datums;              // the altitudes (and home) are in datums.mission already
  // As a text format states it at `digits` decimals, rounded up: home is written rounded and a
  // relative altitude is taken from that written home, so home + altitude, as a reader adds
  // them, is never below the planned altitude.
  double home_text(int digits) const {
    return std::round(home.ground_m * std::pow(10.0, digits)) / std::pow(10.0, digits);
  }
  double alt_text(double amsl_m, int digits) const {
    return round_up(relative ? amsl_m - home_text(digits) : amsl_m, digits);
  }
  double alt_exact(double amsl_m) const { return relative ? amsl_m - home.ground_m : amsl_m; }
};

// One MAVLink mission item as both the .plan and the WPL file state it. An item with a position
// takes its frame from the altitude layout; one without (speed, return) is MAV_FRAME_MISSION.
struct MavOut {
  int command;
  double p1 = 0, p2 = 0, p3 = 0, p4 = std::nan("");  // p4: yaw, NaN = the autopilot's own
  std::optional<MissionNode> at;  // lat, lon and altitude (alt_amsl_m) of the item
};

// The whole flight in file order (docs/real-terrain.md, "A whole flight"): take-off over S, the
// vehicle's speed, the planned waypoints S..T, then the end at T.
std::vector<MavOut> flight_items(const MissionText& m) {
  std::vector<MavOut> items;
  const MissionNode& s = m.nodes.front();
  const MissionNode& t = m.nodes.back();
  const bool multirotor = m.vehicle.type == VehicleType::multirotor;
  if (m.vehicle.takeoff) items.push_back({kMavCmdNavTakeoff, 0, 0, 0, std::nan(""), s});
  if (m.has_vehicle) {
    // PX4 and ArduPilot: param 1 speed type (0 airspeed, 1 ground speed), 2 speed, 3 throttle
    // (-1 unchanged). A fixed wing holds its airspeed, a multirotor its ground speed.
    const double speed = multirotor ? m.vehicle.hover_speed_mps.value_or(m.vehicle.cruise_speed_mps)
                                    : m.vehicle.cruise_speed_mps;
    items.push_back({kMavCmdDoChangeSpeed, multirotor ? 1.0 : 0.0, speed, -1.0, 0.0, {}});
  }
  for (std::size_t i = 0; i < m.nodes.size(); ++i) {
    items.push_back({kMavCmdNavWaypoint, 0, m.acceptance_m[i], 0, std::nan(""), m.nodes[i]});
  }
  switch (m.end) {
    case MissionEnd::land: {
      // Straight down over T to the ground there (a multirotor's landing).
      MissionNode ground = t;
      ground.alt_amsl_m = t.ground_m;
      items.push_back({kMavCmdNavLand, 0, 0, 0, std::nan(""), ground});
      break;
    }
    case MissionEnd::rtl:
      items.push_back({kMavCmdNavReturnToLaunch, 0, 0, 0, 0, {}});
      break;
    case MissionEnd::loiter:
      // Radius 0: the autopilot's own loiter radius (PX4 NAV_LOITER_RAD, ArduPilot WP_LOITER_RAD).
      items.push_back({kMavCmdNavLoiterUnlim, 0, 0, 0, std::nan(""), t});
      break;
    case MissionEnd::automatic:
    case MissionEnd::none:
      break;
  }
  return items;
}

// The map as QGroundControl's inclusion fence polygon ([lat, lon] vertices, as QGCMapPolygon saves
// them), every edge cut into pieces of at most 100 m so that a vertex-to-vertex line in lon/lat
// stays on the local frame's straight edge to far below the nodes' inset.
json fence_polygon(const json& result, const std::string& source, const Extent& e) {
  const auto frame = geo_frame_from_json(result["geo"]["frame"], source + ": geo.frame");
  json ring = json::array();
  const double corners[5][2] = {{e.x_min_km, e.y_min_km},
                                {e.x_max_km, e.y_min_km},
                                {e.x_max_km, e.y_max_km},
                                {e.x_min_km, e.y_max_km},
                                {e.x_min_km, e.y_min_km}};
  for (int c = 0; c < 4; ++c) {
    const double dx = corners[c + 1][0] - corners[c][0], dy = corners[c + 1][1] - corners[c][1];
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::hypot(dx, dy) / 0.1)));
    for (int k = 0; k < pieces; ++k) {
      double lon, lat;
      frame->to_geo(corners[c][0] + dx * k / pieces, corners[c][1] + dy * k / pieces, lon, lat);
      ring.push_back(json::array({lat, lon}));
    }
  }
  return {{"inclusion", true}, {"polygon", ring}, {"version", 1}};
}

std::string qgc_text(const MissionText& m) {
  const VehicleSpec& vehicle = m.vehicle;
  const MissionNode& home = m.home;
  const json& result = m.result;
  json items = json::array();
  const int altitude_mode = m.relative ? kQgcAltitudeRelative : kQgcAltitudeAmsl;
  auto nan_null = [](double v) { return std::isnan(v) ? json(nullptr) : json(v); };
  for (const MavOut& it : flight_items(m)) {
    json item = {{"type", "SimpleItem"},
                 {"autoContinue", true},
                 {"command", it.command},
                 {"doJumpId", static_cast<int>(items.size()) + 1}};
    if (it.at) {
      const double alt = m.alt_exact(it.at->alt_amsl_m);
      item["frame"] = m.relative ? kMavFrameGlobalRelativeAlt : kMavFrameGlobal;
      item["params"] =
          json::array({it.p1, it.p2, it.p3, nan_null(it.p4), it.at->lat_deg, it.at->lon_deg, alt});
      item["Altitude"] = alt;
      item["AltitudeMode"] = altitude_mode;
      item["AMSLAltAboveTerrain"] = nullptr;
    } else {
      item["frame"] = kMavFrameMission;
      item["params"] = json::array({it.p1, it.p2, it.p3, nan_null(it.p4), 0, 0, 0});
    }
    items.push_back(item);
  }
  const bool multirotor = vehicle.type == VehicleType::multirotor;
  json polygons = json::array();
  if (m.map_km) polygons.push_back(fence_polygon(result, m.source, *m.map_km));
  json plan = {
      {"fileType", "Plan"},
      {"version", 1},
      {"groundStation", "QGroundControl"},
      {"mission",
       {{"version", 2},
        {"firmwareType",
         vehicle.firmware == Firmware::px4 ? kMavAutopilotPx4 : kMavAutopilotArdupilot},
        {"vehicleType", multirotor ? kMavTypeQuadrotor : kMavTypeFixedWing},
        {"cruiseSpeed", vehicle.cruise_speed_mps},
        {"hoverSpeed", vehicle.hover_speed_mps.value_or(5.0)},
        {"globalPlanAltitudeMode", altitude_mode},
        {"plannedHomePosition", json::array({home.lat_deg, home.lon_deg, home.ground_m})},
        {"items", items}}},
      {"geoFence",
       {{"version", 2}, {"circles", fence_circles(result, m.source)}, {"polygons", polygons}}},
      {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
  // QGroundControl checks the keys it knows and ignores others, so the verdict travels in
  // a key of our own.
  json ours = {{"status", string_at(result, "status")},
               {"feasible", m.feasible},
               {"reported_trajectory", string_at(result, "reported_trajectory")},
               {"end", to_string(m.end)},
               {"altitude_datum", to_string(m.datums.mission)},
               {"dem_vertical_datum", to_string(m.datums.dem)}};
  if (!m.warning.empty()) ours["warning"] = m.warning;
  plan["uavplan"] = ours;
  return plan.dump(4) + "\n";
}

std::string wpl_text(const MissionText& m) {
  std::ostringstream f;
  // QGC WPL 110: INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE, tab
  // separated; line 0 is home (AMSL, frame 0), the items follow. The grammar has no comment or
  // name, so a forced export cannot say it is not flyable.
  f << "QGC WPL 110\n";
  f << "0\t1\t" << kMavFrameGlobal << '\t' << kMavCmdNavWaypoint << "\t0\t0\t0\t0\t"
    << num(m.home.lat_deg, 10) << '\t' << num(m.home.lon_deg, 10) << '\t' << num(m.home_text(4), 4)
    << "\t1\n";
  int index = 1;
  auto p = [](double v) { return std::isnan(v) ? std::string("0") : format_number(v); };
  for (const MavOut& it : flight_items(m)) {
    const int frame = !it.at       ? kMavFrameMission
                      : m.relative ? kMavFrameGlobalRelativeAlt
                                   : kMavFrameGlobal;
    f << index++ << "\t0\t" << frame << '\t' << it.command << '\t' << p(it.p1) << '\t' << p(it.p2)
      << '\t' << p(it.p3) << '\t' << p(it.p4) << '\t';
    if (it.at) {
      f << num(it.at->lat_deg, 10) << '\t' << num(it.at->lon_deg, 10) << '\t'
        << num(m.alt_text(it.at->alt_amsl_m, 4), 4);
    } else {
      f << "0\t0\t0";
    }
    f << "\t1\n";
  }
  return f.str();
}

std::string csv_text(const MissionText& m) {
  const std::vector<MissionNode>& nodes = m.nodes;
  std::ostringstream f;
  // Column names QGIS's delimited-text import recognises as coordinates (lon, lat). No comment
  // line: CSV has no portable one, so a forced export cannot say it is not flyable.
  const json& km = m.result["nodes"];
  // The altitude column names its datum: above mean sea level (the EGM96 geoid, or the DEM's own
  // unstated datum), or above the WGS 84 ellipsoid.
  f << "lon,lat," << (m.datums.mission == VerticalDatum::ellipsoid ? kCsvAltEllipsoid : kCsvAltAmsl)
    << ",agl_m,heading_deg,leg_length_m\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const MissionNode& n = nodes[i];
    f << num(n.lon_deg, 10) << ',' << num(n.lat_deg, 10) << ','
      << num(m.alt_text(n.alt_amsl_m, 4), 4) << ',' << num(n.alt_amsl_m - n.ground_m, 4) << ',';
    if (i + 1 < nodes.size()) {
      const Vec3 a{km[i][0].get<double>(), km[i][1].get<double>(), km[i][2].get<double>()};
      const Vec3 b{km[i + 1][0].get<double>(), km[i + 1][1].get<double>(),
                   km[i + 1][2].get<double>()};
      f << num(bearing_deg(n, nodes[i + 1]), 3) << ',' << num(distance(a, b) * 1e3, 3);
    } else {
      f << ',';  // the last node has no leg leaving it
    }
    f << '\n';
  }
  return f.str();
}

// The nodes' altitudes and ground heights restated in the mission's datum (the model's are the
// DEM's); heights above ground are unchanged.
void to_mission_datum(std::vector<MissionNode>& nodes, const MissionDatums& d) {
  if (d.dem == d.mission) return;
  std::vector<double> lon, lat;
  for (const MissionNode& n : nodes) lon.push_back(n.lon_deg), lat.push_back(n.lat_deg);
  const std::vector<double> shift = vertical_shift_m(d.dem, d.mission, lon, lat);
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    nodes[i].alt_amsl_m += shift[i];
    nodes[i].ground_m += shift[i];
  }
}

}  // namespace

MissionExportInfo export_mission(const json& result, const std::string& source,
                                 MissionFormat format, const std::string& out,
                                 const MissionExportOptions& options) {
  check_mission_altitude(format, options.altitude);
  MissionExportInfo info;
  info.refusal = export_refusal(result);
  if (!info.refusal.empty() && !options.allow_infeasible) {
    throw InputError(source, "", info.refusal + "; not exported (allow_infeasible to force)");
  }
  // Checked whole before anything is written: types, finite numbers, plausible nodes.
  validate_result_json(result, source);
  const std::string warning =
      info.refusal.empty() ? "" : "NOT FLYABLE, exported on request: " + info.refusal;
  std::vector<MissionNode> nodes = mission_nodes(result, source);
  const MissionDatums datums =
      datums_from_json(result.value("scenario", json::object()), source + ": scenario");
  to_mission_datum(nodes, datums);
  const std::string name = result.contains("scenario") && result["scenario"].contains("name")
                               ? result["scenario"]["name"].get<std::string>()
                               : "uavplan";
  // The vehicle section of the scenario the result echoes; absent: VehicleSpec's defaults.
  VehicleSpec vehicle;
  const bool has_vehicle = result.contains("scenario") && result["scenario"].is_object() &&
                           result["scenario"].contains("vehicle");
  if (has_vehicle) {
    vehicle = vehicle_from_json(result["scenario"]["vehicle"], source + ": scenario.vehicle");
  }
  // A refused end (a fixed wing's landing) is a usage error before anything is written; only
  // the formats with mission items carry an end.
  const bool items = format == MissionFormat::qgc || format == MissionFormat::wpl;
  const MissionEnd end = items ? resolve_mission_end(options.end, vehicle.type) : MissionEnd::none;
  check_output_file(out, "--out");
  info.marked =
      !info.refusal.empty() && format != MissionFormat::wpl && format != MissionFormat::csv;
  if (format == MissionFormat::kml || format == MissionFormat::geojson) {
    const LineLabel label{name, string_at(result, "status"), info.refusal.empty(), warning,
                          datums.mission};
    if (format == MissionFormat::kml) {
      // Altitudes above mean sea level.
      write_ogr_line(nodes, out, "KML", {{"AltitudeMode", "absolute"}}, {}, label);
    } else {
      // RFC 7946: WGS 84 lon/lat order, as the standard requires. WRAPDATELINE=NO: a route across
      // the antimeridian stays one LineString of its own waypoints (lon 179.98 then -179.98);
      // GDAL's default would cut it into a MultiLineString with a vertex added at +-180, which
      // is not the mission's path (an extra waypoint, a leg shorter than min_segment).
      write_ogr_line(nodes, out, "GeoJSON", {},
                     {{"RFC7946", "YES"}, {"COORDINATE_PRECISION", "9"}, {"WRAPDATELINE", "NO"}},
                     label);
    }
    return info;
  }
  const MissionText text{result,
                         source,
                         nodes,
                         {nodes.front().lon_deg, nodes.front().lat_deg, nodes.front().ground_m,
                          nodes.front().ground_m},
                         options.altitude == MissionAltitude::relative,
                         vehicle,
                         has_vehicle,
                         info.refusal.empty(),
                         warning,
                         end,
                         map_extent(result, source),
                         acceptance_radii(result, vehicle),
                         datums};
  write_file_atomic(out, format == MissionFormat::qgc   ? qgc_text(text)
                         : format == MissionFormat::wpl ? wpl_text(text)
                                                        : csv_text(text));
  return info;
}

}  // namespace uavplan
