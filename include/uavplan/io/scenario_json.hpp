// Scenario files: JSON in, JSON out, strictly. Unknown keys, missing keys and wrong types are
// InputError naming the key by its path (e.g. "constraints.max_turn_deg"); nothing is defaulted
// silently. The one optional key is lattice.n ("auto" or absent: derived from h_x).
#pragma once

#include <istream>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/model/scenario.hpp"

namespace uavplan {

// Most nesting levels (objects and arrays) a JSON input may have. A scenario nests 4 deep and a
// result file 6; refusing deeper input while parsing means no value deep enough to overflow the
// stack when printed (json::dump recurses) is ever built.
constexpr int kMaxJsonDepth = 64;

struct JsonReadOptions {
  bool reject_duplicate_keys = false;  // a duplicate key is InputError instead of "last wins"
  bool discard_syntax_errors = false;  // invalid JSON: return a discarded value, do not throw
};

// Parses JSON text. Errors are InputError(field, ...): invalid JSON with its position, nesting
// past kMaxJsonDepth, a number that overflows a double ("number out of range", naming the key
// path where it sits, e.g. "constraints.z_max_km"), and a duplicate key when asked.
nlohmann::json read_json(std::istream& in, const std::string& field,
                         const JsonReadOptions& options = {});
nlohmann::json read_json(const std::string& text, const std::string& field,
                         const JsonReadOptions& options = {});

// Keys in the order of the scenario file reference (docs/scenarios.md) (ordered_json), so that
// `uavplan scenario > my.json` reads like the documentation.
nlohmann::ordered_json scenario_to_json(const Scenario& scenario);
// Parses and validates (Scenario::validate). Relative raster paths are resolved against base_dir.
Scenario scenario_from_json(const nlohmann::json& j, const std::string& base_dir = ".");
// Reads a file; a missing file or invalid JSON is InputError with field "scenario".
Scenario load_scenario_file(const std::string& path);
// Built-in presets by name ("paper"); InputError for an unknown name.
Scenario scenario_preset(const std::string& name);

}  // namespace uavplan
