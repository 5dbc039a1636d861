// A GeoFrame as JSON: the "frame" object of a geo result file (geo.frame), from which the
// exporter rebuilds the frame without the scenario or the raster. In io, not beside GeoFrame,
// so that the frame (and the scenario that holds one) brings no JSON into the model.
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/geo/geo_frame.hpp"

namespace uavplan {

// Centre, rotation, false easting / northing, the PROJ string, and the axes and units in words.
nlohmann::json geo_frame_to_json(const GeoFrame& frame);
// Inverse of geo_frame_to_json; InputError (field = `field`) when a key is missing or wrong,
// or when "proj" does not match the frame the numbers give.
std::unique_ptr<GeoFrame> geo_frame_from_json(const nlohmann::json& j, const std::string& field);

}  // namespace uavplan
