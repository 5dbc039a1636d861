// Missions in: the files `uavplan export` writes (QGroundControl .plan, MAVLink WPL 110, GeoJSON
// LineString, lon/lat/alt CSV), and the same formats from other tools, read back into the
// trajectory of a geo problem so that the one evaluator can re-check a mission before flight.
// Every position is taken as WGS 84 lon/lat with altitude above mean sea level; home-relative
// altitudes (MAVLink frame 3) are made AMSL with the file's own home.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uavplan/model/evaluator.hpp"

namespace uavplan {

class Problem;

// What `uavplan eval` reads: xyz is the km trajectory CSV (header x,y,z, io/trajectory_csv.hpp);
// the others are missions in lon/lat/AMSL.
enum class TrackFormat { xyz, csv, qgc, wpl, geojson };

TrackFormat parse_track_format(const std::string& name);  // InputError (field "--format")
const char* to_string(TrackFormat format);
// From the extension (.plan, .waypoints / .wpl / .txt, .geojson, .csv, .json) and, where that is
// ambiguous (.csv, .json, other), the content: a header x,y,z or lon/lat columns, a QGC WPL
// first line, a JSON object with fileType "Plan" or a GeoJSON type. InputError when neither tells.
TrackFormat detect_track_format(const std::string& path);

struct MissionWaypoint {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double alt_amsl_m = 0.0;
  // MAV_CMD_NAV_WAYPOINT param 2 (0: none or the autopilot's default): judged against the
  // scenario's flight model by mission_to_local.
  double acceptance_m = 0.0;
  std::string where;  // the item as the file names it ("mission.items[3]", "line 4")
};

struct Mission {
  TrackFormat format = TrackFormat::csv;
  std::vector<MissionWaypoint> waypoints;  // the straight legs' vertices, in flight order
  std::vector<std::string> notes;          // what was read but not judged (a take-off item, ...)
  std::string source;                      // the file read
  // The altitude datum the file states ("egm96", "ellipsoid", "unstated"; a CSV's "amsl" or
  // "ellipsoid" by its column), "" when it states none (WPL, other tools' files).
  std::string stated_datum;
};

// Reads a mission file (format csv, qgc, wpl or geojson). InputError naming the file, the line
// or item, the value and the rule on anything it cannot take as straight legs between AMSL
// positions (terrain-following frames, loiters, jumps, fewer than 2 waypoints, bad numbers).
Mission read_mission(const std::string& path, TrackFormat format);

// The waypoints in the problem's local frame (km, z in the DEM's datum), for evaluate(): the
// altitudes are taken in the scenario's mission.altitude_datum (default terrain.vertical_datum) and
// converted to the DEM's (a note for `notes` says so). InputError (field "--scenario") when the
// problem is not geo-referenced, (field "mission.altitude_datum") when the file states another
// datum; InputError naming the waypoint when its acceptance radius (param 2) is not the corner the
// scenario's flight model judges (vehicle.flight: at most its acceptance radius, or a fixed wing's
// R tan(turn / 2), at each interior waypoint; none at all without a flight model); IoError when
// the geoid grid is missing (geo/vertical_datum.hpp).
Trajectory mission_to_local(const Problem& problem, const Mission& mission,
                            std::vector<std::string>* notes = nullptr);

}  // namespace uavplan
