// Local transverse-Mercator frame through OGR/PROJ (the GDAL backend module). Axis order is the
// traditional GIS order (longitude, latitude; easting, northing) on every CRS the backend hands
// out, so that no call depends on the EPSG axis order of the CRS.
#include "uavplan/geo/geo_frame.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "terrain/detail/gdal_backend.hpp"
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
      sin_(std::sin(deg_to_rad(rotation_deg))) {
  if (!(std::isfinite(lon0_deg) && std::abs(lon0_deg) <= 180.0 && std::isfinite(lat0_deg) &&
        std::abs(lat0_deg) < 90.0 && std::isfinite(rotation_deg))) {
    throw InputError("frame", number17(lon0_deg) + ", " + number17(lat0_deg),
                     "frame centre must be a longitude in [-180, 180] and a latitude in "
                     "(-90, 90) degrees");
  }
  proj_ = "+proj=tmerc +lat_0=" + number17(lat0_deg) + " +lon_0=" + number17(lon0_deg) +
          " +k=1 +x_0=" + number17(false_easting_m) + " +y_0=" + number17(false_northing_m) +
          " +datum=WGS84 +units=m +no_defs";
  const detail::GdalBackend& gdal = detail::gdal_backend();
  projected_ = gdal.crs_from_proj4(proj_);
  const std::unique_ptr<detail::GdalCrs> wgs84 = gdal.wgs84();
  if (!projected_) throw std::runtime_error("PROJ rejected the local frame " + proj_);
  const double no_wrap = std::numeric_limits<double>::quiet_NaN();  // lon/lat in [-180, 180]
  to_projected_ = gdal.transformation(*wgs84, *projected_, no_wrap);
  to_wgs84_ = gdal.transformation(*projected_, *wgs84, no_wrap);
  if (!to_projected_ || !to_wgs84_) {
    throw std::runtime_error("PROJ cannot transform between WGS 84 and " + proj_);
  }
}

GeoFrame::~GeoFrame() = default;

std::unique_ptr<GeoFrame> GeoFrame::through(double lon_a, double lat_a, double lon_b, double lat_b,
                                            bool align_x) {
  // The midpoint in degrees is as good a centre as any for a few hundred km: the projection is
  // exact in angle and its scale error grows with the square of the distance from lon_0. The
  // longitude midpoint is taken the short way round, so that S at 179.96 and T at -179.96 (across
  // the antimeridian) centre the frame on 180, not on 0.
  auto wrap180 = [](double lon) { return lon - 360.0 * std::round(lon / 360.0); };
  const double lon0 = std::abs(lon_b - lon_a) <= 180.0
                          ? 0.5 * (lon_a + lon_b)
                          : wrap180(lon_a + 0.5 * wrap180(lon_b - lon_a));
  const double lat0 = 0.5 * (lat_a + lat_b);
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
  if (!to_projected_->transform(1, &e, &n)) {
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
  if (!to_wgs84_->transform(1, &lon, &lat)) {
    throw InputError("frame", number17(x_km) + ", " + number17(y_km), "cannot be unprojected");
  }
}

std::string GeoFrame::describe() const {
  char buf[64];
  std::snprintf(buf, sizeof buf, ", rotated %.6g deg", rotation_deg_);
  return proj_ + buf;
}

}  // namespace uavplan
