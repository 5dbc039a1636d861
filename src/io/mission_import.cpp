// Mission readers for `uavplan eval`: QGroundControl .plan through nlohmann::json, WPL 110 and the
// lon/lat CSV by their line grammars, GeoJSON through OGR's GeoJSON driver. Only what can be
// judged as straight legs between AMSL positions is taken: MAV_CMD_NAV_WAYPOINT items in a global
// frame (AMSL, or relative to the file's home and made AMSL with it); a take-off item is noted and
// skipped (the vertical climb from home is the autopilot's, the planned legs start at S), non-
// navigation commands are skipped, and anything that changes the flown path (loiters, landings,
// jumps, repositions, terrain-following frames, complex items) is refused with its place in the
// file, rather than judged as something it is not.
#include "uavplan/io/mission_import.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/detail/csv_fields.hpp"
#include "io/detail/json_reader.hpp"
#include "io/detail/mavlink.hpp"
#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

using nlohmann::json;
using namespace detail;

namespace {

// Regular files only (a FIFO blocks, /dev/zero never ends), and a bounded size.
std::string read_all(const std::string& path) {
  std::string text = read_file_capped(path, "mission");
  if (text.starts_with("\xEF\xBB\xBF")) text.erase(0, 3);
  return text;
}

// The lines of a text file without their CR, numbered from 1; blank lines skipped.
std::vector<std::pair<long, std::string>> text_lines(const std::string& text) {
  std::vector<std::pair<long, std::string>> out;
  std::istringstream in(text);
  std::string line;
  for (long no = 1; std::getline(in, line); ++no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!trim(line).empty()) out.emplace_back(no, line);
  }
  return out;
}

void check_lon_lat(const std::string& path, const std::string& where, double lon, double lat) {
  if (!(lon >= -180.0 && lon <= 180.0)) {
    throw InputError(path, where + ": longitude " + format_number(lon), "must lie in [-180, 180]");
  }
  if (!(lat >= -90.0 && lat <= 90.0)) {
    throw InputError(path, where + ": latitude " + format_number(lat), "must lie in [-90, 90]");
  }
}

// One MAVLink mission item, as both the .plan and the WPL file state it.
struct MavItem {
  std::string where;  // "mission.items[3]" or "line 5"
  int command = 0;
  int frame = 0;
  double p1 = 0.0, p2 = 0.0, p3 = 0.0;  // NaN when the file leaves a parameter empty (null)
  double lat = 0.0, lon = 0.0, alt = 0.0;
};

// The MAVLink name of a command that does not move the vehicle, for the notes.
std::string command_name(int command) {
  switch (command) {
    case 112:
      return "CONDITION_DELAY";
    case 113:
      return "CONDITION_CHANGE_ALT";
    case 114:
      return "CONDITION_DISTANCE";
    case 115:
      return "CONDITION_YAW";
    case kMavCmdDoChangeSpeed:
      return "DO_CHANGE_SPEED";
    case 181:
      return "DO_SET_RELAY";
    case 183:
      return "DO_SET_SERVO";
    case 189:
      return "DO_LAND_START";
    case 195:
      return "DO_SET_ROI_LOCATION";
    case 197:
      return "DO_SET_ROI_NONE";
    case 201:
      return "DO_SET_ROI";
    case 203:
      return "DO_DIGICAM_CONTROL";
    case 205:
      return "DO_MOUNT_CONTROL";
    case 206:
      return "DO_SET_CAM_TRIGG_DIST";
    case 214:
      return "DO_SET_CAM_TRIGG_INTERVAL";
    case 530:
      return "SET_CAMERA_MODE";
    case 2000:
      return "IMAGE_START_CAPTURE";
    case 2001:
      return "IMAGE_STOP_CAPTURE";
    case 2500:
      return "VIDEO_START_CAPTURE";
    case 2501:
      return "VIDEO_STOP_CAPTURE";
    case 3000:
      return "DO_VTOL_TRANSITION";
    case 31000:
    case 31001:
    case 31002:
    case 31003:
    case 31004:
      return "WAYPOINT_USER_" + std::to_string(command - 30999);
    case 31010:
    case 31011:
    case 31012:
    case 31013:
    case 31014:
      return "USER_" + std::to_string(command - 31009);
    default:
      return "command " + std::to_string(command);
  }
}

// Rules for the items eval does not judge as legs (docs/real-terrain.md, "Missions in"):
// commands that change the path it judges are refused; the rest are named in the notes.
void check_unjudged(const std::string& path, const MavItem& it) {
  if (it.command == kMavCmdDoJump || it.command == kMavCmdDoReposition) {
    throw InputError(path, it.where + ": command " + std::to_string(it.command),
                     "changes the flown path (DO_JUMP / DO_REPOSITION); eval judges the "
                     "straight legs between the waypoints in file order");
  }
  if (it.command == kMavCmdDoSetHome) {
    throw InputError(path, it.where + ": command 179",
                     "DO_SET_HOME moves home, the reference of relative altitudes and of a "
                     "return; eval judges against the file's one home");
  }
}

// A waypoint's parameters that change where it is flown: an acceptance radius (param 2) lets the
// autopilot turn that far before the point, a pass radius (param 3) flies by it at that
// distance. A pass radius is refused (eval does not model it); an acceptance radius is kept and
// judged against the scenario's flight model (mission_to_local); 0 (or empty) is the
// autopilot's default, named in the notes.
void check_waypoint_params(const std::string& path, const MavItem& it) {
  if (!std::isnan(it.p3) && it.p3 != 0.0) {
    throw InputError(path, it.where + ": param 3 (pass radius) " + format_number(it.p3),
                     "the waypoint is not flown through, and eval judges legs through each "
                     "waypoint; set it to 0 (the autopilot's default) to have the mission judged");
  }
  if (!std::isnan(it.p2) && !(it.p2 >= 0.0 && std::isfinite(it.p2))) {
    throw InputError(path, it.where + ": param 2 (acceptance radius) " + format_number(it.p2),
                     "must be a finite number >= 0");
  }
}

bool is_end_command(int command) {
  return command == kMavCmdNavReturnToLaunch || command == kMavCmdNavLand ||
         command == kMavCmdNavLoiterUnlim;
}

// The altitude of an item AMSL (home-relative frames made AMSL with the file's home).
double item_amsl(const std::string& path, const MavItem& it, std::optional<double> home_amsl_m) {
  if (it.frame == kMavFrameGlobalRelativeAlt || it.frame == kMavFrameGlobalRelativeAltInt) {
    if (!home_amsl_m) {
      throw InputError(path, it.where + ": frame " + std::to_string(it.frame),
                       "altitude relative to home, but the file states no home altitude");
    }
    return it.alt + *home_amsl_m;
  }
  if (it.frame != kMavFrameGlobal && it.frame != kMavFrameGlobalInt) {
    throw InputError(
        path, it.where + ": frame " + std::to_string(it.frame),
        it.frame == kMavFrameGlobalTerrainAlt || it.frame == kMavFrameGlobalTerrainAltInt
            ? "terrain-following altitude follows the autopilot's terrain model, "
              "not a fixed path; expected frame 0 or 5 (AMSL) or 3 or 6 (relative "
              "to home)"
            : "expected frame 0 or 5 (AMSL) or 3 or 6 (relative to home)");
  }
  return it.alt;
}

// The note for the item that ends the mission after the last waypoint: what the autopilot does
// there, which eval does not model.
std::string end_note(const std::string& path, const MavItem& it, std::optional<double> home) {
  switch (it.command) {
    case kMavCmdNavReturnToLaunch:
      return it.where +
             ": return to launch (MAV_CMD_NAV_RETURN_TO_LAUNCH) not judged: the "
             "autopilot flies it at its own return altitude (PX4 RTL_RETURN_ALT, "
             "ArduPilot RTL_ALT), outside the planned legs";
    case kMavCmdNavLand:
      return it.where + ": landing (MAV_CMD_NAV_LAND) at " + format_fixed(it.lat, 7) + ", " +
             format_fixed(it.lon, 7) +
             " not judged: the descent from the last waypoint is the "
             "autopilot's";
    default:
      return it.where + ": loiter (MAV_CMD_NAV_LOITER_UNLIM) at " + format_fixed(it.lat, 7) + ", " +
             format_fixed(it.lon, 7) + ", " + format_fixed(item_amsl(path, it, home), 1) +
             " m AMSL not judged: the circle (the autopilot's loiter radius) is outside the "
             "planned legs";
  }
}

// The MAVLink item list -> waypoints, by the rules in the file comment. home_amsl_m: the file's
// home altitude (nullopt when it states none).
Mission take_items(const std::string& path, TrackFormat format, const std::vector<MavItem>& items,
                   std::optional<double> home_amsl_m) {
  Mission m;
  m.format = format;
  std::string ended;  // where the end item was ("" before it)
  for (const MavItem& it : items) {
    check_unjudged(path, it);
    if (it.command >= kMavCmdFirstNonNav) {
      m.notes.push_back(it.where + ": " + command_name(it.command) +
                        (ended.empty() ? " not judged (it does not move the vehicle; eval has "
                                         "no speed, camera or payload model)"
                                       : " after the mission's end item, never reached"));
      continue;
    }
    if (!ended.empty()) {
      throw InputError(path, it.where + ": command " + std::to_string(it.command),
                       "follows the mission's end item (" + ended +
                           "), so it is never flown; eval judges the legs up to the end");
    }
    if (is_end_command(it.command) && !m.waypoints.empty()) {
      m.notes.push_back(end_note(path, it, home_amsl_m));
      ended = it.where;
      continue;
    }
    if (it.command != kMavCmdNavWaypoint && it.command != kMavCmdNavTakeoff) {
      throw InputError(path, it.where + ": command " + std::to_string(it.command),
                       "only MAV_CMD_NAV_WAYPOINT (16) legs can be judged, with a "
                       "MAV_CMD_NAV_TAKEOFF (22) before them and a return (20), landing (21) "
                       "or unlimited loiter (17) after them; other loiters and a landing or "
                       "return before the first waypoint are not straight legs between "
                       "positions");
    }
    const double amsl = item_amsl(path, it, home_amsl_m);
    if (it.command == kMavCmdNavTakeoff) {
      if (!m.waypoints.empty()) {
        throw InputError(path, it.where + ": command 22",
                         "a take-off after the first waypoint is not a straight leg");
      }
      m.notes.push_back(it.where + ": take-off (to " + format_fixed(amsl, 1) +
                        " m AMSL) not judged: the climb from home is the autopilot's; the legs "
                        "start at the first waypoint");
      continue;
    }
    check_waypoint_params(path, it);
    if (!std::isnan(it.p1) && it.p1 > 0.0) {
      m.notes.push_back(it.where + ": hold " + format_number(it.p1) +
                        " s at the waypoint not judged (a fixed wing circles there)");
    }
    check_lon_lat(path, it.where, it.lon, it.lat);
    m.waypoints.push_back({it.lon, it.lat, amsl, std::isnan(it.p2) ? 0.0 : it.p2, it.where});
  }
  m.notes.push_back(
      "without vehicle.flight in the scenario the legs are judged as straight lines through each "
      "waypoint: the autopilot's default acceptance radius (PX4 NAV_ACC_RAD, ArduPilot "
      "WPNAV_RADIUS / WP_RADIUS) and turn radius, which round every corner, are not modelled; "
      "with it, the corners are judged as that model flies them");
  return m;
}

double json_number(const std::string& path, const json& v, const std::string& where) {
  if (!v.is_number()) {
    throw InputError(path, where + ": " + quote_value(v),
                     std::string("expected a number, got ") + v.type_name());
  }
  return v.get<double>();
}

int json_int(const std::string& path, const json& v, const std::string& where) {
  // 2^32 + 16 must not wrap to 16 (a waypoint).
  if (!v.is_number_integer() || v.get<long long>() < std::numeric_limits<int>::min() ||
      (v.is_number_unsigned() ? v.get<unsigned long long>() >
                                    static_cast<unsigned long long>(std::numeric_limits<int>::max())
                              : v.get<long long>() > std::numeric_limits<int>::max())) {
    throw InputError(path, where + ": " + quote_value(v), "expected an integer");
  }
  return v.get<int>();
}

const json& json_key(const std::string& path, const json& obj, const char* key,
                     const std::string& where) {
  if (!obj.is_object() || !obj.contains(key)) {
    throw InputError(path, where + (where.empty() ? "" : ".") + key, "required key missing");
  }
  return obj[key];
}

Mission read_qgc(const std::string& path) {
  const std::string text = read_all(path);
  // The guarded parser: bounded nesting (a deep value would overflow the stack when quoted),
  // no duplicate keys, linear time.
  JsonReadOptions read;
  read.reject_duplicate_keys = true;
  const json plan = read_json(text, printable(path), read);
  if (!plan.is_object() || plan.value("fileType", json()) != "Plan") {
    throw InputError(path, "fileType", "expected a QGroundControl plan (fileType \"Plan\")");
  }
  const json& mission = json_key(path, plan, "mission", "");
  const json& items = json_key(path, mission, "items", "mission");
  if (!items.is_array()) throw InputError(path, "mission.items", "expected an array");
  std::optional<double> home;
  if (mission.contains("plannedHomePosition")) {
    const json& h = mission["plannedHomePosition"];
    if (!h.is_array() || h.size() != 3) {
      throw InputError(path, "mission.plannedHomePosition", "expected [lat, lon, alt AMSL]");
    }
    home = json_number(path, h[2], "mission.plannedHomePosition[2]");
  }
  std::vector<MavItem> list;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string where = "mission.items[" + std::to_string(i) + "]";
    const json& it = items[i];
    const json& type = json_key(path, it, "type", where);
    if (type != "SimpleItem") {
      throw InputError(path, where + ".type: " + quote_value(type),
                       "only SimpleItem can be judged; a ComplexItem (survey, corridor scan, "
                       "landing pattern) is expanded by QGroundControl, not stated in the file");
    }
    MavItem m;
    m.where = where;
    m.command = json_int(path, json_key(path, it, "command", where), where + ".command");
    m.frame = json_int(path, json_key(path, it, "frame", where), where + ".frame");
    const json& params = json_key(path, it, "params", where);
    if (!params.is_array() || params.size() != 7) {
      throw InputError(path, where + ".params", "expected 7 parameters");
    }
    auto param = [&](int k) {
      return params[k].is_null()
                 ? std::nan("")
                 : json_number(path, params[k], where + ".params[" + std::to_string(k) + "]");
    };
    m.p1 = param(0), m.p2 = param(1), m.p3 = param(2);
    if (m.command == kMavCmdNavTakeoff || m.command == kMavCmdNavReturnToLaunch) {
      // QGroundControl writes a multirotor take-off without a position (null lat/lon): it
      // climbs over home. Only its altitude is reported; a return has no position at all.
      m.alt = params[6].is_number() ? params[6].get<double>() : std::nan("");
    } else if (m.command < kMavCmdFirstNonNav) {
      m.lat = json_number(path, params[4], where + ".params[4]");
      m.lon = json_number(path, params[5], where + ".params[5]");
      m.alt = json_number(path, params[6], where + ".params[6]");
    }
    list.push_back(m);
  }
  Mission out = take_items(path, TrackFormat::qgc, list, home);
  if (plan.contains("uavplan") && plan["uavplan"].is_object() &&
      plan["uavplan"].contains("altitude_datum") && plan["uavplan"]["altitude_datum"].is_string()) {
    out.stated_datum = plan["uavplan"]["altitude_datum"].get<std::string>();
  }
  return out;
}

Mission read_wpl(const std::string& path) {
  const auto lines = text_lines(read_all(path));
  if (lines.empty() || !lines.front().second.starts_with("QGC WPL ")) {
    throw InputError(path, "line 1", "expected the header \"QGC WPL 110\"");
  }
  std::optional<double> home;
  std::vector<MavItem> list;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto& [no, line] = lines[k];
    const std::string where = "line " + std::to_string(no);
    std::istringstream in(line);
    std::vector<std::string> f;
    for (std::string w; in >> w;) f.push_back(w);
    if (f.size() != 12) {
      throw InputError(path, where + ": " + line,
                       "expected 12 fields (INDEX CURRENT FRAME COMMAND P1..P4 LAT LON ALT "
                       "AUTOCONTINUE), got " +
                           std::to_string(f.size()));
    }
    double v[12];
    for (int c = 0; c < 12; ++c) {
      if (!parse_number(f[c], v[c]).empty()) {
        throw InputError(path, where + ": field " + std::to_string(c + 1) + " \"" + f[c] + "\"",
                         "is not a finite number");
      }
    }
    // INDEX, FRAME and COMMAND are integers (a cast of 1e300 to int is undefined).
    for (int c : {0, 2, 3}) {
      if (v[c] != std::floor(v[c]) || std::abs(v[c]) > 2147483647.0) {
        throw InputError(path, where + ": field " + std::to_string(c + 1) + " \"" + f[c] + "\"",
                         "expected an integer");
      }
    }
    MavItem m{where, static_cast<int>(v[3]), static_cast<int>(v[2]), v[4], v[5], v[6], v[8], v[9],
              v[10]};
    // Item 0 is home (QGroundControl and Mission Planner write it so), stated AMSL.
    if (static_cast<long>(v[0]) == 0) {
      home = v[10];
      continue;
    }
    list.push_back(m);
  }
  return take_items(path, TrackFormat::wpl, list, home);
}

Mission read_csv(const std::string& path) {
  const auto lines = text_lines(read_all(path));
  if (lines.empty())
    throw InputError(path, "", "empty file; expected a header with lon, lat, alt_amsl_m");
  const auto header = split_fields(lines.front().second);
  int lon = -1, lat = -1, alt = -1;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string_view h = header[c];
    int* slot = h == "lon" || h == "lon_deg" || h == "longitude"  ? &lon
                : h == "lat" || h == "lat_deg" || h == "latitude" ? &lat
                : h == kCsvAltAmsl || h == kCsvAltEllipsoid       ? &alt
                                                                  : nullptr;
    if (slot == nullptr) continue;  // agl_m, heading_deg, leg_length_m, anyone's extras
    if (*slot >= 0) {
      throw InputError(path, "line " + std::to_string(lines.front().first) + ": " + std::string(h),
                       "column given twice");
    }
    *slot = static_cast<int>(c);
  }
  if (lon < 0 || lat < 0 || alt < 0) {
    throw InputError(path,
                     "line " + std::to_string(lines.front().first) + ": " + lines.front().second,
                     "expected columns lon (or lon_deg), lat (or lat_deg) and alt_amsl_m "
                     "(metres above mean sea level) or alt_ellipsoid_m (above the WGS 84 "
                     "ellipsoid)");
  }
  Mission out;
  out.format = TrackFormat::csv;
  out.stated_datum = header[alt] == kCsvAltEllipsoid ? "ellipsoid" : "amsl";
  for (std::size_t k = 1; k < lines.size(); ++k) {
    const auto& [no, line] = lines[k];
    const std::string where = "line " + std::to_string(no);
    const auto f = split_fields(line);
    if (f.size() != header.size()) {
      throw InputError(path, where + ": " + line,
                       "expected " + std::to_string(header.size()) +
                           " columns as the header, got " + std::to_string(f.size()));
    }
    MissionWaypoint w;
    const std::pair<int, double*> cols[] = {
        {lon, &w.lon_deg}, {lat, &w.lat_deg}, {alt, &w.alt_amsl_m}};
    for (const auto& [c, dst] : cols) {
      if (!parse_number(f[c], *dst).empty()) {
        throw InputError(
            path, where + ": column " + std::string(header[c]) + " \"" + std::string(f[c]) + "\"",
            "is not a finite number");
      }
    }
    check_lon_lat(path, where, w.lon_deg, w.lat_deg);
    out.waypoints.push_back(w);
  }
  return out;
}

Mission read_geojson(const std::string& path) {
  const detail::GdalGeojsonLine file = detail::gdal_backend().read_geojson_line(path);
  if (!file.opened) {
    const std::string& why = file.open_error;
    throw InputError(path, "", "cannot read as GeoJSON" + (why.empty() ? "" : ": " + why));
  }
  const char* rule =
      "expected one Feature with a LineString of [lon, lat, alt AMSL] positions "
      "(as `uavplan export --format geojson` writes)";
  if (file.layer_count != 1) {
    throw InputError(path, std::to_string(file.layer_count) + " layers", rule);
  }
  if (!file.crs_geographic) {
    throw InputError(path, "crs", "expected WGS 84 longitude/latitude (RFC 7946)");
  }
  if (file.feature_count != 1)
    throw InputError(path, std::to_string(file.feature_count) + " features", rule);
  if (!file.has_geometry || !file.is_line_string) {
    throw InputError(path, !file.has_geometry ? "no geometry" : file.geometry_name, rule);
  }
  if (!file.is_3d)
    throw InputError(path, "LineString", "its positions have no altitude; " + std::string(rule));
  Mission out;
  out.format = TrackFormat::geojson;
  out.stated_datum = file.altitude_datum;
  for (std::size_t i = 0; i < file.points.size(); ++i) {
    MissionWaypoint w{file.points[i][0], file.points[i][1], file.points[i][2]};
    const std::string where = "coordinates[" + std::to_string(i) + "]";
    if (!std::isfinite(w.alt_amsl_m))
      throw InputError(path, where, "altitude is not a finite number");
    check_lon_lat(path, where, w.lon_deg, w.lat_deg);
    out.waypoints.push_back(w);
  }
  return out;
}

}  // namespace

TrackFormat parse_track_format(const std::string& name) {
  if (name == "xyz") return TrackFormat::xyz;
  if (name == "csv") return TrackFormat::csv;
  if (name == "qgc") return TrackFormat::qgc;
  if (name == "wpl") return TrackFormat::wpl;
  if (name == "geojson") return TrackFormat::geojson;
  throw InputError("--format", name, "expected auto, xyz, csv, qgc, wpl or geojson");
}

const char* to_string(TrackFormat format) {
  switch (format) {
    case TrackFormat::xyz:
      return "xyz";
    case TrackFormat::csv:
      return "csv";
    case TrackFormat::qgc:
      return "qgc";
    case TrackFormat::wpl:
      return "wpl";
    case TrackFormat::geojson:
      return "geojson";
  }
  return "?";
}

TrackFormat detect_track_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (ext == ".plan") return TrackFormat::qgc;
  if (ext == ".waypoints" || ext == ".wpl") return TrackFormat::wpl;
  if (ext == ".geojson") return TrackFormat::geojson;
  // The rest by content: .csv is a km trajectory or a lon/lat mission, .json and .txt may be any.
  const std::string text = read_all(path);
  const auto lines = text_lines(text);
  const std::string first = lines.empty() ? "" : std::string(trim(lines.front().second));
  if (first.starts_with("QGC WPL ")) return TrackFormat::wpl;
  if (first.starts_with("{")) {
    JsonReadOptions read;
    read.discard_syntax_errors = true;
    // Nesting too deep or a number out of range is refused here, naming the rule.
    const json j = read_json(text, printable(path), read);
    if (j.is_object() && j.value("fileType", json()) == "Plan") return TrackFormat::qgc;
    if (j.is_object() && j.contains("type")) return TrackFormat::geojson;
  } else if (!first.empty()) {
    const auto f = split_fields(first);
    if (f.size() == 3 && f[0] == "x" && f[1] == "y" && f[2] == "z") return TrackFormat::xyz;
    for (std::string_view h : f) {
      if (h == "lon" || h == "lon_deg" || h == "longitude") return TrackFormat::csv;
    }
  }
  throw InputError(path, "",
                   "cannot tell the format from the name or the content: expected a .plan, "
                   ".waypoints/.wpl or .geojson name, a first line \"QGC WPL 110\", a JSON "
                   "object, a CSV header x,y,z (km trajectory) or one with lon (lon_deg, "
                   "longitude), lat and alt_amsl_m columns; or give --format (xyz, csv, qgc, wpl "
                   "or geojson)");
}

Mission read_mission(const std::string& path, TrackFormat format) {
  require_regular_file(path, "mission");  // before OGR or a stream opens it
  Mission m;
  switch (format) {
    case TrackFormat::csv:
      m = read_csv(path);
      break;
    case TrackFormat::qgc:
      m = read_qgc(path);
      break;
    case TrackFormat::wpl:
      m = read_wpl(path);
      break;
    case TrackFormat::geojson:
      m = read_geojson(path);
      break;
    case TrackFormat::xyz:
      throw InputError("--format", "xyz",
                       "a km trajectory is read by read_trajectory_csv, not as a mission");
  }
  if (m.waypoints.size() < 2) {
    throw InputError(path, std::to_string(m.waypoints.size()) + " waypoints",
                     "a mission needs at least 2 waypoints (S and T)");
  }
  m.source = path;
  return m;
}

namespace {

// Each waypoint's acceptance radius (param 2) must be a corner the evaluator judges: none without
// a flight model; with one, at an interior waypoint at most the model's corner distance there,
// at S and T at most what export writes there (a multirotor's acceptance radius, a fixed wing's
// 0), the rounding of the file's positions allowed for (5 cm).
void check_acceptance_radii(const Problem& problem, const Mission& mission,
                            const Trajectory& nodes) {
  const std::optional<FlightModel>& flight = problem.scenario().constraints.flight;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const MissionWaypoint& w = mission.waypoints[i];
    if (w.acceptance_m == 0.0) continue;
    const std::string value =
        w.where + ": param 2 (acceptance radius) " + format_number(w.acceptance_m);
    if (!flight) {
      throw InputError(mission.source, value,
                       "the waypoint is not flown through, and without vehicle.flight in the "
                       "scenario eval judges straight legs through each waypoint; set it to 0 "
                       "(the autopilot's default) or state the flight model");
    }
    const bool end = i == 0 || i + 1 == nodes.size();
    const bool multirotor = flight->corner == CornerRule::acceptance_radius;
    const double d_m =
        end ? (multirotor ? flight->radius_km * 1e3 : 0.0)
            : corner_distance_km(*flight, turn_angle_rad(nodes[i - 1], nodes[i], nodes[i + 1])) *
                  1e3;
    if (!(w.acceptance_m <= d_m + 0.05)) {
      throw InputError(mission.source, value,
                       "exceeds the corner distance " + format_number(d_m) +
                           " m the scenario's vehicle.flight judges at this waypoint; the "
                           "autopilot would leave the leg before the certified corner");
    }
  }
}

// The datum the file states (if any) must be the one the scenario says its altitudes are in: a
// mission written for another datum would be judged tens of metres off.
void check_stated_datum(const Mission& mission, VerticalDatum datum) {
  const std::string& stated = mission.stated_datum;
  if (stated.empty()) return;
  const bool amsl = datum != VerticalDatum::ellipsoid;  // the CSV's alt_amsl_m: EGM96 or unstated
  if (stated == to_string(datum) || (stated == "amsl" && amsl)) return;
  throw InputError("mission.altitude_datum", std::string("\"") + to_string(datum) + "\"",
                   "the mission file states altitudes above \"" + stated +
                       "\", the scenario expects them above " + describe(datum) +
                       " (mission.altitude_datum, default terrain.vertical_datum); judge it "
                       "with the scenario it was exported for");
}

}  // namespace

Trajectory mission_to_local(const Problem& problem, const Mission& mission,
                            std::vector<std::string>* notes) {
  const GeoFrame* frame = problem.geo_frame();
  if (frame == nullptr) {
    throw InputError("--scenario", "",
                     std::string("a ") + to_string(mission.format) +
                         " mission is in lon/lat: it needs a geo scenario "
                         "(terrain.kind \"geo_raster\")");
  }
  // Altitudes into the DEM's datum, the model's, by the rule export used the other way.
  const GeoSpec& g = *problem.scenario().geo;
  const VerticalDatum datum = g.mission_datum();
  check_stated_datum(mission, datum);
  std::vector<double> lon, lat;
  for (const MissionWaypoint& w : mission.waypoints)
    lon.push_back(w.lon_deg), lat.push_back(w.lat_deg);
  const std::vector<double> shift = vertical_shift_m(datum, g.vertical_datum, lon, lat);
  if (datum != g.vertical_datum && notes != nullptr) {
    notes->push_back(std::string("altitudes read above ") + describe(datum) +
                     ", converted to the DEM's " + describe(g.vertical_datum) +
                     " with the geoid grid " + kEgm96Grid);
  }
  Trajectory nodes;
  for (std::size_t i = 0; i < mission.waypoints.size(); ++i) {
    const MissionWaypoint& w = mission.waypoints[i];
    Vec3 p;
    frame->to_local_km(w.lon_deg, w.lat_deg, p.x, p.y);
    p.z = (w.alt_amsl_m + shift[i]) * 1e-3;
    nodes.push_back(p);
  }
  check_acceptance_radii(problem, mission, nodes);
  return nodes;
}

}  // namespace uavplan
