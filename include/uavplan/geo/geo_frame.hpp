// The local metric frame of a geo-referenced scenario: a transverse-Mercator projection (WGS 84,
// through GDAL/PROJ, loaded on first use) centred on the midpoint of S and T, optionally rotated
// about that centre so that the local x axis runs from S to T. Inside the model everything stays in
// km in this frame; this class is the one place where longitudes, latitudes and metres meet it
// (docs/real-terrain.md).
#pragma once

#include <memory>
#include <string>

namespace uavplan {

namespace detail {
class GdalCrs;
class GdalTransform;
}  // namespace detail

class GeoFrame {
 public:
  // Centre (lon0, lat0) in degrees; rotation_deg is the angle from projected east to the local
  // x axis, counter-clockwise (0: x = east, y = north). false_easting_m / false_northing_m shift
  // the projected origin (PROJ +x_0 / +y_0), so that the local origin need not be (lon0, lat0).
  GeoFrame(double lon0_deg, double lat0_deg, double rotation_deg, double false_easting_m = 0.0,
           double false_northing_m = 0.0);
  ~GeoFrame();
  GeoFrame(const GeoFrame&) = delete;
  GeoFrame& operator=(const GeoFrame&) = delete;

  // A frame centred on the midpoint of two lon/lat points (projection centre at their mean
  // lon/lat, origin shifted to the midpoint of their projections, so that they sit at +-x); with
  // align_x, rotated so that local x runs from a to b (their local y is then 0).
  static std::unique_ptr<GeoFrame> through(double lon_a, double lat_a, double lon_b, double lat_b,
                                           bool align_x);
  // lon/lat (degrees, WGS 84) -> local x, y in km, and back.
  void to_local_km(double lon_deg, double lat_deg, double& x_km, double& y_km) const;
  void to_geo(double x_km, double y_km, double& lon_deg, double& lat_deg) const;
  // Local km -> projected easting/northing (metres) of the unrotated transverse Mercator.
  void local_km_to_projected_m(double x_km, double y_km, double& e_m, double& n_m) const;

  double lon0_deg() const { return lon0_; }
  double lat0_deg() const { return lat0_; }
  double rotation_deg() const { return rotation_deg_; }
  double false_easting_m() const { return false_easting_m_; }    // PROJ +x_0
  double false_northing_m() const { return false_northing_m_; }  // PROJ +y_0
  // The PROJ string of the unrotated projection, e.g. "+proj=tmerc +lat_0=40.15 +lon_0=-105.5 ...".
  const std::string& proj() const { return proj_; }
  // One line for humans: the PROJ string and the rotation.
  std::string describe() const;
  // The projection as a CRS of the GDAL backend (src/terrain/detail/gdal_backend.hpp; easting,
  // northing order), to build transformations from the frame into a raster's CRS.
  const detail::GdalCrs& projected_crs() const { return *projected_; }

 private:
  double lon0_;
  double lat0_;
  double rotation_deg_;
  double false_easting_m_;
  double false_northing_m_;
  double cos_;
  double sin_;
  std::string proj_;
  std::unique_ptr<detail::GdalCrs> projected_;
  std::unique_ptr<detail::GdalTransform> to_projected_;
  std::unique_ptr<detail::GdalTransform> to_wgs84_;
};

}  // namespace uavplan
