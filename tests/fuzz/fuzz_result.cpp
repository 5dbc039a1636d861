// Fuzz target: the result reader of `uavplan export` and `uavplan plot`. Any input must be
// refused with an InputError or pass validation; a result that passes must convert to mission
// nodes with finite coordinates (no NaN or inf may reach a mission file).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "uavplan/core/error.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/result_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json j = nlohmann::json::parse(data, data + size, nullptr, false);
  if (j.is_discarded()) return 0;
  try {
    uavplan::validate_result_json(j, "fuzz.json");
    if (!j.contains("geo")) return 0;
    for (const uavplan::MissionNode& n : uavplan::mission_nodes(j, "fuzz.json")) {
      if (!std::isfinite(n.lon_deg) || !std::isfinite(n.lat_deg) || !std::isfinite(n.alt_amsl_m) ||
          !std::isfinite(n.ground_m)) {
        std::abort();
      }
    }
  } catch (const uavplan::InputError&) {
  }
  return 0;
}
