// Missions out: a geo-referenced result (plan --out of a geo scenario) written as a file an
// autopilot or a map loads. The result JSON carries its frame (geo.frame), so the export inverts
// the frame itself and needs neither the scenario nor the raster.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "uavplan/model/evaluator.hpp"

namespace uavplan {

class Problem;

enum class MissionFormat { qgc, wpl, kml, geojson, csv };
// QGC plan / WPL altitudes: above mean sea level, or relative to home (the ground at S).
enum class MissionAltitude { amsl, relative };

// "geo" section of a result file: the frame, what the raster loader did, and every node as
// lon/lat with altitude AMSL, ground height and height above ground (metres).
nlohmann::json geo_result_json(const Problem& problem, const Trajectory& nodes);

struct MissionNode {
  double lon_deg, lat_deg, alt_amsl_m, ground_m;
};
// The nodes of a result JSON in WGS 84 (frame inverted). InputError (field = source) when the
// result is not geo-referenced or has no trajectory.
std::vector<MissionNode> mission_nodes(const nlohmann::json& result, const std::string& source);

MissionFormat parse_mission_format(const std::string& name);  // InputError for an unknown one
// Validates the result (validate_result_json), then writes the mission atomically
// (io/atomic_file.hpp): InputError for a bad result or an unwritable place, IoError when a
// write fails (the previous file stays).
void export_mission(const nlohmann::json& result, const std::string& source, MissionFormat format,
                    const std::string& out_path, MissionAltitude altitude = MissionAltitude::amsl);

}  // namespace uavplan
