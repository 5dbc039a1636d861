// A cylindrical no-fly zone: a disc on the map extruded between an optional floor and ceiling
// altitude (km, same vertical datum as the terrain). Unlike the Gaussian peaks it is not part of
// the height field: a segment may pass above or below it, so it is tested per segment
// (model/segment.hpp, segment_hits_cylinder).
#pragma once

#include <limits>

namespace uavplan {

struct NoFlyCylinder {
  double x_km = 0.0;
  double y_km = 0.0;
  double radius_km = 1.0;
  double floor_km = -std::numeric_limits<double>::infinity();   // absent: from the ground
  double ceiling_km = std::numeric_limits<double>::infinity();  // absent: unlimited
};

}  // namespace uavplan
