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
#include <sstream>

#include "io/detail/geo_scenario_json.hpp"
#include "io/detail/mavlink.hpp"
#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/geo_frame_json.hpp"
#include "uavplan/io/result_file.hpp"
#include "uavplan/model/problem.hpp"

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

// What a GeoJSON feature's properties and a KML placemark carry besides the line: the
// result's status and verdict, and (forced export only) the warning that it must not be flown.
struct LineLabel {
  std::string name;
  std::string status;
  bool feasible = false;
  std::string warning;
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
  feature.description = label.warning.empty()
                            ? "uavplan result: status " + label.status + ", feasible"
                            : label.warning;
  feature.status = label.status;
  feature.feasible = label.feasible;
  for (const MissionNode& n : nodes) feature.points.push_back({n.lon_deg, n.lat_deg, n.alt_amsl_m});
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
  json list = json::array();
  for (const Vec3& p : nodes) {
    double lon, lat;
    frame.to_geo(p.x, p.y, lon, lat);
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
  }
  return {{"frame", geo_frame_to_json(frame)},
          {"raster",
           {{"opened", r.opened_path},
            {"driver", r.driver},
            {"source_crs", r.source_crs},
            {"crs_assumed_wgs84", r.crs_assumed},
            {"crs_from_scenario", r.crs_from_scenario},
            {"source_cell_m", r.source_cell_m},
            {"cell_m", r.cell_m},
            {"nodata_filled", r.nodata_filled},
            {"nodata_voids", r.nodata_voids},
            {"largest_void_cells", r.largest_void_cells},
            {"planning_grid", "upper envelope of the source (bilinear between cell centres)"},
            {"track_tolerance_m", r.track_tolerance_m},
            {"envelope_raise_max_m", r.envelope_raise_max_m},
            {"envelope_raise_mean_m", r.envelope_raise_mean_m},
            {"walled_nodes", r.walled_nodes}}},
          {"nodes", list}};
}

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
    out.push_back(n);
  }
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

// What the text formats share: the nodes, home (the ground under S, where the vehicle arms, the
// reference of relative altitudes), the vehicle and the verdict the file carries.
struct MissionText {
  const json& result;
  const std::string& source;
  const std::vector<MissionNode>& nodes;
  MissionNode home;
  bool relative;
  VehicleSpec vehicle;
  bool feasible;
  std::string warning;
  double alt(const MissionNode& n) const {
    return relative ? n.alt_amsl_m - home.ground_m : n.alt_amsl_m;
  }
};

std::string qgc_text(const MissionText& m) {
  const std::vector<MissionNode>& nodes = m.nodes;
  const VehicleSpec& vehicle = m.vehicle;
  const MissionNode& home = m.home;
  const json& result = m.result;
  const std::string& source = m.source;
  const bool relative = m.relative;
  auto alt = [&](const MissionNode& n) { return m.alt(n); };
  std::ostringstream f;
  json items = json::array();
  const int frame = relative ? kMavFrameGlobalRelativeAlt : kMavFrameGlobal;
  const int altitude_mode = relative ? kQgcAltitudeRelative : kQgcAltitudeAmsl;
  auto item = [&](int command, const MissionNode& n) {
    items.push_back({{"type", "SimpleItem"},
                     {"autoContinue", true},
                     {"command", command},
                     {"doJumpId", static_cast<int>(items.size()) + 1},
                     {"frame", frame},
                     {"params", json::array({0, 0, 0, nullptr, n.lat_deg, n.lon_deg, alt(n)})},
                     {"Altitude", alt(n)},
                     {"AltitudeMode", altitude_mode},
                     {"AMSLAltAboveTerrain", nullptr}});
  };
  // Take-off from home straight up to S's altitude over S; S itself follows as the first
  // waypoint, so the planned legs are the waypoints' and nothing else.
  if (vehicle.takeoff) item(kMavCmdNavTakeoff, nodes.front());
  for (const MissionNode& n : nodes) item(kMavCmdNavWaypoint, n);
  const bool multirotor = vehicle.type == VehicleType::multirotor;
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
       {{"version", 2}, {"circles", fence_circles(result, source)}, {"polygons", json::array()}}},
      {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
  // QGroundControl checks the keys it knows and ignores others, so the verdict travels in
  // a key of our own.
  json ours = {{"status", string_at(result, "status")},
               {"feasible", m.feasible},
               {"reported_trajectory", string_at(result, "reported_trajectory")}};
  if (!m.warning.empty()) ours["warning"] = m.warning;
  plan["uavplan"] = ours;
  f << plan.dump(4) << '\n';
  return f.str();
}

std::string wpl_text(const MissionText& m) {
  const std::vector<MissionNode>& nodes = m.nodes;
  const bool relative = m.relative;
  std::ostringstream f;
  // QGC WPL 110: INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE, tab
  // separated; line 0 is home (AMSL, frame 0), the waypoints follow. The grammar has no
  // comment or name, so a forced export cannot say it is not flyable.
  f << "QGC WPL 110\n";
  int index = 0;
  auto line = [&](int current, int frame, int command, const MissionNode& n, double a) {
    f << index++ << '\t' << current << '\t' << frame << '\t' << command << "\t0\t0\t0\t0\t"
      << num(n.lat_deg, 10) << '\t' << num(n.lon_deg, 10) << '\t' << num(a, 4) << "\t1\n";
  };
  line(1, kMavFrameGlobal, kMavCmdNavWaypoint, m.home, m.home.ground_m);
  const int frame = relative ? kMavFrameGlobalRelativeAlt : kMavFrameGlobal;
  if (m.vehicle.takeoff) line(0, frame, kMavCmdNavTakeoff, nodes.front(), m.alt(nodes.front()));
  for (const MissionNode& n : nodes) line(0, frame, kMavCmdNavWaypoint, n, m.alt(n));
  return f.str();
}

std::string csv_text(const MissionText& m) {
  const std::vector<MissionNode>& nodes = m.nodes;
  std::ostringstream f;
  // Column names QGIS's delimited-text import recognises as coordinates (lon, lat). No comment
  // line: CSV has no portable one, so a forced export cannot say it is not flyable.
  const json& km = m.result["nodes"];
  f << "lon,lat,alt_amsl_m,agl_m,heading_deg,leg_length_m\n";
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const MissionNode& n = nodes[i];
    f << num(n.lon_deg, 10) << ',' << num(n.lat_deg, 10) << ',' << num(n.alt_amsl_m, 4) << ','
      << num(n.alt_amsl_m - n.ground_m, 4) << ',';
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
  const std::vector<MissionNode> nodes = mission_nodes(result, source);
  const std::string name = result.contains("scenario") && result["scenario"].contains("name")
                               ? result["scenario"]["name"].get<std::string>()
                               : "uavplan";
  // The vehicle section of the scenario the result echoes; absent: VehicleSpec's defaults.
  VehicleSpec vehicle;
  if (result.contains("scenario") && result["scenario"].is_object() &&
      result["scenario"].contains("vehicle")) {
    vehicle = vehicle_from_json(result["scenario"]["vehicle"], source + ": scenario.vehicle");
  }
  check_output_file(out, "--out");
  info.marked =
      !info.refusal.empty() && format != MissionFormat::wpl && format != MissionFormat::csv;
  if (format == MissionFormat::kml || format == MissionFormat::geojson) {
    const LineLabel label{name, string_at(result, "status"), info.refusal.empty(), warning};
    if (format == MissionFormat::kml) {
      // Altitudes above mean sea level.
      write_ogr_line(nodes, out, "KML", {{"AltitudeMode", "absolute"}}, {}, label);
    } else {
      // RFC 7946: WGS 84 lon/lat order, as the standard requires.
      write_ogr_line(nodes, out, "GeoJSON", {}, {{"RFC7946", "YES"}, {"COORDINATE_PRECISION", "9"}},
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
                         info.refusal.empty(),
                         warning};
  write_file_atomic(out, format == MissionFormat::qgc   ? qgc_text(text)
                         : format == MissionFormat::wpl ? wpl_text(text)
                                                        : csv_text(text));
  return info;
}

}  // namespace uavplan
