// Local transverse-Mercator frame through OGR/PROJ. Axis order is set to the traditional GIS
// order (longitude, latitude; easting, northing) on every spatial reference so that no call
// depends on the EPSG axis order of the CRS.
#include "uavplan/geo/geo_frame.hpp"

#include <ogr_spatialref.h>

#include <cmath>
#include <cstdio>

#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"

namespace uavplan {

namespace {

std::string number17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

GeoFrame::GeoFrame(double lon0_deg, double lat0_deg, double rotation_deg, double false_easting_m,
                   double false_northing_m)
    : lon0_(lon0_deg),
      lat0_(lat0_deg),
      rotation_deg_(rotation_deg),
      false_easting_m_(false_easting_m),
      false_northing_m_(false_northing_m),
      cos_(std::cos(deg_to_rad(rotation_deg))),
      sin_(std::sin(deg_to_rad(rotation_deg))),
      projected_(std::make_unique<OGRSpatialReference>()),
      wgs84_(std::make_unique<OGRSpatialReference>()) {
  if (!(std::isfinite(lon0_deg) && std::abs(lon0_deg) <= 180.0 && std::isfinite(lat0_deg) &&
        std::abs(lat0_deg) < 90.0 && std::isfinite(rotation_deg))) {
    throw InputError("frame", number17(lon0_deg) + ", " + number17(lat0_deg),
                     "frame centre must be a longitude in [-180, 180] and a latitude in "
                     "(-90, 90) degrees");
  }
  proj_ = "+proj=tmerc +lat_0=" + number17(lat0_deg) + " +lon_0=" + number17(lon0_deg) +
          " +k=1 +x_0=" + number17(false_easting_m) + " +y_0=" + number17(false_northing_m) +
          " +datum=WGS84 +units=m +no_defs";
  projected_->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs84_->SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  if (projected_->importFromProj4(proj_.c_str()) != OGRERR_NONE ||
      wgs84_->SetWellKnownGeogCS("WGS84") != OGRERR_NONE) {
    throw std::runtime_error("PROJ rejected the local frame " + proj_);
  }
  to_projected_.reset(OGRCreateCoordinateTransformation(wgs84_.get(), projected_.get()));
  to_wgs84_.reset(OGRCreateCoordinateTransformation(projected_.get(), wgs84_.get()));
  if (!to_projected_ || !to_wgs84_) {
    throw std::runtime_error("PROJ cannot transform between WGS 84 and " + proj_);
  }
}

GeoFrame::~GeoFrame() = default;

std::unique_ptr<GeoFrame> GeoFrame::through(double lon_a, double lat_a, double lon_b, double lat_b,
                                            bool align_x) {
  // The midpoint in degrees is as good a centre as any for a few hundred km: the projection is
  // exact in angle and its scale error grows with the square of the distance from lon_0.
  const double lon0 = 0.5 * (lon_a + lon_b), lat0 = 0.5 * (lat_a + lat_b);
  GeoFrame plain(lon0, lat0, 0.0);
  double xa, ya, xb, yb;
  plain.to_local_km(lon_a, lat_a, xa, ya);
  plain.to_local_km(lon_b, lat_b, xb, yb);
  // Shift the origin to the projected midpoint: S and T then sit at -x and +x exactly (after
  // the rotation), on row 0 of the lattice.
  const double fe = -500.0 * (xa + xb), fn = -500.0 * (ya + yb);
  const double rot = align_x ? rad_to_deg(std::atan2(yb - ya, xb - xa)) : 0.0;
  return std::make_unique<GeoFrame>(lon0, lat0, rot, fe, fn);
}

void GeoFrame::to_local_km(double lon, double lat, double& x_km, double& y_km) const {
  double e = lon, n = lat;
  if (!to_projected_->Transform(1, &e, &n)) {
    throw InputError("frame", number17(lon) + ", " + number17(lat), "cannot be projected");
  }
  // Rotate projected (E, N) by -rotation into the local axes.
  x_km = 1e-3 * (cos_ * e + sin_ * n);
  y_km = 1e-3 * (-sin_ * e + cos_ * n);
}

void GeoFrame::local_km_to_projected_m(double x_km, double y_km, double& e_m, double& n_m) const {
  e_m = 1e3 * (cos_ * x_km - sin_ * y_km);
  n_m = 1e3 * (sin_ * x_km + cos_ * y_km);
}

void GeoFrame::to_geo(double x_km, double y_km, double& lon, double& lat) const {
  local_km_to_projected_m(x_km, y_km, lon, lat);
  if (!to_wgs84_->Transform(1, &lon, &lat)) {
    throw InputError("frame", number17(x_km) + ", " + number17(y_km), "cannot be unprojected");
  }
}

std::string GeoFrame::describe() const {
  char buf[64];
  std::snprintf(buf, sizeof buf, ", rotated %.6g deg", rotation_deg_);
  return proj_ + buf;
}

}  // namespace uavplan
