// The geo-referenced scenario layout (terrain.kind "geo_raster"): lon/lat, metres, a raster in
// any CRS. Read as strictly as the km layout; see docs/scenarios.md, "Geo-referenced scenarios".
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/model/scenario.hpp"

namespace uavplan::detail {

// True when j is an object whose terrain.kind is "geo_raster".
bool is_geo_scenario_json(const nlohmann::json& j);
// Parses the geo layout (not yet validated; the caller validates).
Scenario geo_scenario_from_json(const nlohmann::json& j, const std::string& base_dir);
nlohmann::ordered_json geo_scenario_to_json(const Scenario& s);
// The "vehicle" section (path names it in errors, e.g. "scenario.vehicle"); not validated. Also
// read by the mission export from the scenario a result file echoes.
VehicleSpec vehicle_from_json(const nlohmann::json& j, const std::string& path);
// The DEM's datum (terrain.vertical_datum) and the mission's (mission.altitude_datum, default the
// DEM's) of a geo scenario as JSON (a result's echo); InputError under path for a bad value.
struct MissionDatums {
  VerticalDatum dem = VerticalDatum::unstated;
  VerticalDatum mission = VerticalDatum::unstated;
};
MissionDatums datums_from_json(const nlohmann::json& scenario, const std::string& path);

}  // namespace uavplan::detail
