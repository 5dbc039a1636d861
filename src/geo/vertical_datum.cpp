// Vertical datum conversion through PROJ's geoid grid, called via the GDAL module (which links
// PROJ; terrain/detail/gdal_backend.hpp), so that the library itself links neither.
#include "uavplan/geo/vertical_datum.hpp"

#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/error.hpp"

namespace uavplan {

const char* to_string(VerticalDatum datum) {
  switch (datum) {
    case VerticalDatum::unstated:
      return "unstated";
    case VerticalDatum::egm96:
      return "egm96";
    case VerticalDatum::ellipsoid:
      return "ellipsoid";
  }
  return "?";
}

std::string describe(VerticalDatum datum) {
  switch (datum) {
    case VerticalDatum::unstated:
      return "the DEM's own vertical datum (terrain.vertical_datum not stated)";
    case VerticalDatum::egm96:
      return "the EGM96 geoid (mean sea level)";
    case VerticalDatum::ellipsoid:
      return "the WGS 84 ellipsoid";
  }
  return "?";
}

VerticalDatum parse_vertical_datum(const std::string& text, const std::string& field) {
  if (text == "egm96") return VerticalDatum::egm96;
  if (text == "ellipsoid") return VerticalDatum::ellipsoid;
  throw InputError(field, "\"" + text + "\"",
                   "expected \"egm96\" (heights above the EGM96 geoid, as SRTM and DTED state "
                   "them) or \"ellipsoid\" (heights above the WGS 84 ellipsoid); other geoids "
                   "(EGM2008, NAVD88, ...) have no grid in Debian's proj-data");
}

std::vector<double> vertical_shift_m(VerticalDatum from, VerticalDatum to,
                                     const std::vector<double>& lon_deg,
                                     const std::vector<double>& lat_deg) {
  std::vector<double> out(lon_deg.size(), 0.0);
  if (from == to || from == VerticalDatum::unstated || to == VerticalDatum::unstated ||
      out.empty()) {
    return out;
  }
  const std::string why = detail::gdal_backend().geoid_height_m(
      kEgm96Grid, static_cast<int>(out.size()), lon_deg.data(), lat_deg.data(), out.data());
  if (!why.empty()) {
    throw IoError(std::string("the geoid grid ") + kEgm96Grid +
                  " (EGM96, needed to convert between " + to_string(from) + " and " +
                  to_string(to) + " heights) could not be used: " + why +
                  "; install Debian's package " + kEgm96GridPackage + " (/usr/share/proj/" +
                  kEgm96Grid + ") or set PROJ_DATA to a directory holding the grid");
  }
  // out holds N: ellipsoid = egm96 + N.
  if (from == VerticalDatum::ellipsoid) {
    for (double& v : out) v = -v;
  }
  return out;
}

}  // namespace uavplan
