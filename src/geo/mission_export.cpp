// Mission writers. JSON formats through nlohmann (QGroundControl .plan: fileType "Plan", mission
// items of MAV_CMD_NAV_WAYPOINT with the MAVLink frame stated), KML and GeoJSON through GDAL/OGR's
// drivers (3-D LineString, absolute altitudes), the MAVLink WPL 110 text and a CSV by hand.
// Heading is the initial great-circle bearing of the leg leaving a node; leg length is the
// model's 3-D segment length (the local frame is conformal and its scale error over a few tens
// of km is below 1e-5).
#include "uavplan/geo/mission_export.hpp"

#include <ogrsf_frmts.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

using nlohmann::json;

namespace {

constexpr int kMavFrameGlobal = 0;             // MAV_FRAME_GLOBAL: altitude AMSL
constexpr int kMavFrameGlobalRelativeAlt = 3;  // MAV_FRAME_GLOBAL_RELATIVE_ALT: above home
constexpr int kMavCmdNavWaypoint = 16;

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

void register_ogr_once() {
  static std::once_flag flag;
  std::call_once(flag, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

void write_ogr_line(const std::vector<MissionNode>& nodes, const std::string& out,
                    const char* driver_name, char** options, char** layer_options,
                    const std::string& name) {
  register_ogr_once();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name);
  if (driver == nullptr) throw InputError(out, "", std::string("GDAL has no ") + driver_name + " driver");
  // The driver writes a temporary of the same extension, which replaces out only when complete.
  write_file_atomic_via(out, [&](const std::string& temp) {
    std::unique_ptr<GDALDataset> ds(driver->Create(temp.c_str(), 0, 0, 0, GDT_Unknown, options));
    if (!ds) throw IoError(out + ": cannot create: " + CPLGetLastErrorMsg());
    OGRSpatialReference wgs84;
    wgs84.SetWellKnownGeogCS("WGS84");
    wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRLayer* layer = ds->CreateLayer("trajectory", &wgs84, wkbLineString25D, layer_options);
    if (layer == nullptr) throw IoError(out + ": cannot create layer");
    OGRFieldDefn field("Name", OFTString);
    layer->CreateField(&field);
    OGRFeature feature(layer->GetLayerDefn());
    feature.SetField("Name", name.c_str());
    OGRLineString line;
    for (const MissionNode& n : nodes) line.addPoint(n.lon_deg, n.lat_deg, n.alt_amsl_m);
    feature.SetGeometry(&line);
    if (layer->CreateFeature(&feature) != OGRERR_NONE) {
      throw IoError(out + ": cannot write feature");
    }
    // GDAL 3.6 reports a failed flush only through its error state.
    CPLErrorReset();
    ds->FlushCache();
    if (CPLGetLastErrorType() >= CE_Failure) {
      throw IoError(out + ": write failed: " + CPLGetLastErrorMsg());
    }
    ds.reset();  // close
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
    const double ground = problem.terrain().height_km(p.x, p.y) * 1e3;
    list.push_back({{"lon_deg", lon},
                    {"lat_deg", lat},
                    {"alt_amsl_m", p.z * 1e3},
                    {"ground_m", ground},
                    {"agl_m", p.z * 1e3 - ground}});
  }
  return {{"frame", frame.to_json()},
          {"raster",
           {{"opened", r.opened_path},
            {"driver", r.driver},
            {"source_crs", r.source_crs},
            {"crs_assumed_wgs84", r.crs_assumed},
            {"source_cell_m", r.source_cell_m},
            {"cell_m", r.cell_m},
            {"nodata_filled", r.nodata_filled}}},
          {"nodes", list}};
}

std::vector<MissionNode> mission_nodes(const json& result, const std::string& source) {
  if (!result.is_object() || !result.contains("geo") || !result["geo"].is_object()) {
    throw InputError(source, "", "not a geo-referenced result (no \"geo\" section): export needs "
                                 "a result of a geo scenario (terrain.kind \"geo_raster\")");
  }
  const json& geo = result["geo"];
  const auto frame = GeoFrame::from_json(geo.value("frame", json()), source + ": geo.frame");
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
    circles.push_back({{"circle",
                        {{"center", json::array({c["lat_deg"].get<double>(),
                                                 c["lon_deg"].get<double>()})},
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

void export_mission(const json& result, const std::string& source, MissionFormat format,
                    const std::string& out, MissionAltitude altitude) {
  // Checked whole before anything is written: types, finite numbers, plausible nodes.
  validate_result_json(result, source);
  const std::vector<MissionNode> nodes = mission_nodes(result, source);
  const std::string name = result.contains("scenario") && result["scenario"].contains("name")
                               ? result["scenario"]["name"].get<std::string>()
                               : "uavplan";
  // Home: the ground under S (where the vehicle arms), the reference of relative altitudes.
  const MissionNode home{nodes.front().lon_deg, nodes.front().lat_deg, nodes.front().ground_m,
                         nodes.front().ground_m};
  const bool relative = altitude == MissionAltitude::relative;
  auto alt = [&](const MissionNode& n) { return relative ? n.alt_amsl_m - home.ground_m : n.alt_amsl_m; };
  check_output_file(out, "--out");
  if (format == MissionFormat::kml || format == MissionFormat::geojson) {
    CPLStringList opts;
    if (format == MissionFormat::kml) {
      opts.SetNameValue("AltitudeMode", "absolute");  // altitudes above mean sea level
      write_ogr_line(nodes, out, "KML", opts.List(), nullptr, name);
    } else {
      opts.SetNameValue("RFC7946", "YES");  // WGS 84 lon/lat order, as the standard requires
      opts.SetNameValue("COORDINATE_PRECISION", "9");
      write_ogr_line(nodes, out, "GeoJSON", nullptr, opts.List(), name);
    }
    return;
  }
  std::ostringstream f;
  if (format == MissionFormat::qgc) {
    json items = json::array();
    const int frame = relative ? kMavFrameGlobalRelativeAlt : kMavFrameGlobal;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const MissionNode& n = nodes[i];
      items.push_back({{"type", "SimpleItem"},
                       {"autoContinue", true},
                       {"command", kMavCmdNavWaypoint},
                       {"doJumpId", static_cast<int>(i) + 1},
                       {"frame", frame},
                       {"params", json::array({0, 0, 0, nullptr, n.lat_deg, n.lon_deg, alt(n)})},
                       {"Altitude", alt(n)},
                       // QGC's AltitudeMode: 1 relative to home, 2 AMSL.
                       {"AltitudeMode", relative ? 1 : 2},
                       {"AMSLAltAboveTerrain", nullptr}});
    }
    json plan = {{"fileType", "Plan"},
                 {"version", 1},
                 {"groundStation", "QGroundControl"},
                 {"mission",
                  {{"version", 2},
                   {"firmwareType", 12},  // MAV_AUTOPILOT_PX4; ArduPilot reads the items alike
                   {"vehicleType", 1},    // MAV_TYPE_FIXED_WING
                   {"cruiseSpeed", 15},
                   {"hoverSpeed", 5},
                   {"globalPlanAltitudeMode", relative ? 1 : 2},
                   {"plannedHomePosition", json::array({home.lat_deg, home.lon_deg, home.ground_m})},
                   {"items", items}}},
                 {"geoFence",
                  {{"version", 2},
                   {"circles", fence_circles(result, source)},
                   {"polygons", json::array()}}},
                 {"rallyPoints", {{"version", 2}, {"points", json::array()}}}};
    f << plan.dump(4) << '\n';
  } else if (format == MissionFormat::wpl) {
    // QGC WPL 110: INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE, tab
    // separated; line 0 is home (AMSL, frame 0), the waypoints follow.
    f << "QGC WPL 110\n";
    auto line = [&](int idx, int current, int frame, const MissionNode& n, double a) {
      f << idx << '\t' << current << '\t' << frame << '\t' << kMavCmdNavWaypoint << "\t0\t0\t0\t0\t"
        << num(n.lat_deg, 9) << '\t' << num(n.lon_deg, 9) << '\t' << num(a, 3) << "\t1\n";
    };
    line(0, 1, kMavFrameGlobal, home, home.ground_m);
    const int frame = relative ? kMavFrameGlobalRelativeAlt : kMavFrameGlobal;
    for (std::size_t i = 0; i < nodes.size(); ++i) line(static_cast<int>(i) + 1, 0, frame, nodes[i], alt(nodes[i]));
  } else {
    const json& km = result["nodes"];
    f << "lon_deg,lat_deg,alt_amsl_m,agl_m,heading_deg,leg_length_m\n";
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const MissionNode& n = nodes[i];
      f << num(n.lon_deg, 9) << ',' << num(n.lat_deg, 9) << ',' << num(n.alt_amsl_m, 3) << ','
        << num(n.alt_amsl_m - n.ground_m, 3) << ',';
      if (i + 1 < nodes.size()) {
        const Vec3 a{km[i][0].get<double>(), km[i][1].get<double>(), km[i][2].get<double>()};
        const Vec3 b{km[i + 1][0].get<double>(), km[i + 1][1].get<double>(), km[i + 1][2].get<double>()};
        f << num(bearing_deg(n, nodes[i + 1]), 3) << ',' << num(distance(a, b) * 1e3, 3);
      } else {
        f << ',';  // the last node has no leg leaving it
      }
      f << '\n';
    }
  }
  write_file_atomic(out, f.str());
}

}  // namespace uavplan
