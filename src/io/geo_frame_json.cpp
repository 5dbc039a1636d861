// The frame's JSON form. Numbers are written as doubles and read back exactly, so a frame
// rebuilt from a result file projects as the one that planned it.
#include "uavplan/io/geo_frame_json.hpp"

#include "uavplan/core/error.hpp"

namespace uavplan {

std::unique_ptr<GeoFrame> geo_frame_from_json(const nlohmann::json& j, const std::string& field) {
  auto num = [&](const char* key) {
    if (!j.is_object() || !j.contains(key) || !j[key].is_number()) {
      throw InputError(field + "." + key, "", "required number missing");
    }
    return j[key].get<double>();
  };
  auto frame = std::make_unique<GeoFrame>(num("lon0_deg"), num("lat0_deg"), num("rotation_deg"),
                                          num("false_easting_m"), num("false_northing_m"));
  if (j.contains("proj") && j["proj"].is_string() && j["proj"] != frame->proj()) {
    throw InputError(field + ".proj", j["proj"].get<std::string>(),
                     "does not match the frame centre (expected " + frame->proj() + ")");
  }
  return frame;
}

nlohmann::json geo_frame_to_json(const GeoFrame& frame) {
  return {{"kind", "local transverse Mercator, WGS 84"},
          {"proj", frame.proj()},
          {"lon0_deg", frame.lon0_deg()},
          {"lat0_deg", frame.lat0_deg()},
          {"rotation_deg", frame.rotation_deg()},
          {"false_easting_m", frame.false_easting_m()},
          {"false_northing_m", frame.false_northing_m()},
          {"units", "km (x, y, z); z above mean sea level"},
          {"axes",
           "x = rotation_deg counter-clockwise from projected east, y = 90 deg further; "
           "E = x cos(r) - y sin(r), N = x sin(r) + y cos(r)"}};
}

}  // namespace uavplan
