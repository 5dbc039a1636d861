// Fuzz target: the scenario reader, both layouts (terrain.kind "geo_raster" selects the geo
// one). Any input must end in a Scenario or an InputError; any other exception, a sanitizer
// report or a hang is a bug. A scenario that is accepted must print and read back.
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/core/error.hpp"
#include "uavplan/io/scenario_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    // A base directory that does not exist: relative raster paths resolve but are never opened.
    const uavplan::Scenario s = uavplan::scenario_from_json(j, "/nonexistent-fuzz-base");
    const nlohmann::json back = nlohmann::json::parse(uavplan::scenario_to_json(s).dump(
        -1, ' ', false, nlohmann::json::error_handler_t::replace));
    (void)uavplan::scenario_from_json(back, "/nonexistent-fuzz-base");
  } catch (const uavplan::InputError&) {
  }
  return 0;
}
