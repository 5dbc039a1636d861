// Missions out: a geo-referenced result (plan --out of a geo scenario) written as a file an
// autopilot or a map loads. The result JSON carries its frame (geo.frame) and the scenario with
// its vehicle section, so the export inverts the frame itself and needs neither the scenario file
// nor the raster. It writes the result's top-level (reported) nodes, and only for a result that is
// solved and feasible unless asked otherwise.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/geo_scenario.hpp"

namespace uavplan {

class Problem;

enum class MissionFormat { qgc, wpl, kml, geojson, csv };
// QGC plan / WPL altitudes: above mean sea level, or relative to home (the ground at S). KML,
// GeoJSON and CSV have no home-relative altitude: they are always AMSL and refuse relative.
enum class MissionAltitude { amsl, relative };

// What a QGC plan or WPL mission does after T: land there (multirotor), return to launch, loiter
// over T until the pilot takes over, or nothing (the autopilot's own mission-end behaviour).
// automatic: land for a multirotor, loiter for a fixed wing (docs/real-terrain.md).
enum class MissionEnd { automatic, land, rtl, loiter, none };

MissionEnd parse_mission_end(const std::string& name);  // InputError (field "--end")
const char* to_string(MissionEnd end);
// automatic made concrete for the vehicle; InputError (field "--end") for a fixed wing's land,
// whose approach the planner does not plan.
MissionEnd resolve_mission_end(MissionEnd end, VehicleType type);

struct MissionExportOptions {
  MissionAltitude altitude = MissionAltitude::amsl;
  MissionEnd end = MissionEnd::automatic;
  // Write a result that is not solved and feasible (export_refusal non-empty). The file then
  // says so where the format has a place for it (qgc: top-level "uavplan" object, geojson: the
  // feature's properties, kml: the placemark's description); wpl and csv have none.
  bool allow_infeasible = false;
};

struct MissionExportInfo {
  std::string refusal;  // export_refusal of the result ("" for a flyable one)
  bool marked = false;  // refusal non-empty and written into the file
};

// "geo" section of a result file: the frame, what the raster loader did, and every node as
// lon/lat with altitude AMSL, ground height and height above ground (metres).
nlohmann::json geo_result_json(const Problem& problem, const Trajectory& nodes);

// alt_amsl_m and ground_m are in the DEM's vertical datum as mission_nodes returns them;
// export_mission restates both in the mission's (mission.altitude_datum) before writing.
struct MissionNode {
  double lon_deg, lat_deg, alt_amsl_m, ground_m;
};
// The nodes of a result JSON in WGS 84 (frame inverted). InputError (field = source) when the
// result is not geo-referenced or has no trajectory.
std::vector<MissionNode> mission_nodes(const nlohmann::json& result, const std::string& source);

MissionFormat parse_mission_format(const std::string& name);  // InputError for an unknown one
const char* to_string(MissionFormat format);

// Why the trajectory of a result must not be flown: "" when its status is "solved" and its
// evaluation feasible, else the status, the verdict and the result's message in one sentence.
std::string export_refusal(const nlohmann::json& result);

// InputError (field "--altitude") when the format cannot state altitude that way.
void check_mission_altitude(MissionFormat format, MissionAltitude altitude);

// Validates the result (validate_result_json), then writes the mission atomically
// (io/atomic_file.hpp). InputError when the result is bad, when the altitude mode does not fit
// the format (as check_mission_altitude), when the result is refused and
// options.allow_infeasible is false (field = source), or when the place is unwritable; IoError
// when a write fails (the previous file stays).
MissionExportInfo export_mission(const nlohmann::json& result, const std::string& source,
                                 MissionFormat format, const std::string& out_path,
                                 const MissionExportOptions& options = {});

}  // namespace uavplan
