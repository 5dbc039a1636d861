// Scenario files: JSON in, JSON out, strictly. Unknown keys, missing keys and wrong types are
// InputError naming the key by its path (e.g. "constraints.max_turn_deg"); nothing is defaulted
// silently. The one optional key is lattice.n ("auto" or absent: derived from h_x).
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "uavplan/model/scenario.hpp"

namespace uavplan {

// Keys in the order of the README's scenario file reference (ordered_json), so that
// `uavplan scenario > my.json` reads like the documentation.
nlohmann::ordered_json scenario_to_json(const Scenario& scenario);
// Parses and validates (Scenario::validate). Relative raster paths are resolved against base_dir.
Scenario scenario_from_json(const nlohmann::json& j, const std::string& base_dir = ".");
// Reads a file; a missing file or invalid JSON is InputError with field "scenario".
Scenario load_scenario_file(const std::string& path);
// Built-in presets by name ("paper"); InputError for an unknown name.
Scenario scenario_preset(const std::string& name);

}  // namespace uavplan
