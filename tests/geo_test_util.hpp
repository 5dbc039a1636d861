// Shared by the real-terrain tests: where the data folder is, a geo scenario JSON over one of its
// rasters, an independent lon/lat <-> local-frame transform (OGR from the result's PROJ string
// plus the stated rotation) and an independent reader of the source DEM (GDAL itself, bilinear),
// so that readers are not checked against the code under test.
#pragma once

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#ifndef UAVPLAN_DATA_DIR
#error "UAVPLAN_DATA_DIR must name the repository's data/dem folder"
#endif

namespace geo_test {

using nlohmann::json;

inline std::string data_file(const std::string& name) {
  return (std::filesystem::path(UAVPLAN_DATA_DIR) / name).string();
}

#define UAVPLAN_REQUIRE_DATA()                                                         \
  do {                                                                                 \
    if (!std::filesystem::is_directory(UAVPLAN_DATA_DIR)) {                            \
      FAIL() << "real elevation data not found at " << UAVPLAN_DATA_DIR                \
             << " (data/dem is part of the repository: restore it with git checkout)"; \
    }                                                                                  \
  } while (0)

// A small geo scenario: S -> T with the given corridor, steps and limits in metres.
inline json geo_scenario(const std::string& path, double lon_s, double lat_s, double lon_t,
                         double lat_t, double z_max_m, double clearance_m = 50.0) {
  return {{"name", "geo-test"},
          {"terrain", {{"kind", "geo_raster"}, {"path", path}, {"nodata", "error"}}},
          {"frame", {{"stage_axis", "s_to_t"}, {"corridor_half_width_m", 600}, {"margin_m", 100}}},
          {"threats", {{"gaussian_peaks", json::array()}, {"no_fly_cylinders", json::array()}}},
          {"start", {{"lon_deg", lon_s}, {"lat_deg", lat_s}, {"alt_m", 50}, {"alt_ref", "agl"}}},
          {"target", {{"lon_deg", lon_t}, {"lat_deg", lat_t}, {"alt_m", 50}, {"alt_ref", "agl"}}},
          {"lattice",
           {{"n", "auto"},
            {"h_x_m", 400},
            {"h_y_m", 200},
            {"h_z_m", 50},
            {"lambda_y", 2},
            {"lambda_z", 2}}},
          {"constraints",
           {{"min_segment_m", 200},
            {"max_turn_deg", 50},
            {"max_climb_deg", 30},
            {"max_dive_deg", 25},
            {"clearance_m", clearance_m},
            {"z_max_m", z_max_m},
            {"sampling_step_m", 30}}},
          {"cost", {{"w1", 0.2}, {"w2", 0.8}}}};
}

// Local frame of a result (geo.frame), rebuilt from its PROJ string with OGR.
class IndependentFrame {
 public:
  explicit IndependentFrame(const json& frame) {
    rot_ = frame.at("rotation_deg").get<double>() * M_PI / 180.0;
    proj_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    EXPECT_EQ(proj_.importFromProj4(frame.at("proj").get<std::string>().c_str()), OGRERR_NONE);
    wgs_.SetWellKnownGeogCS("WGS84");
    inv_.reset(OGRCreateCoordinateTransformation(&proj_, &wgs_));
  }
  void to_lonlat(double x_km, double y_km, double& lon, double& lat) const {
    lon = 1e3 * (std::cos(rot_) * x_km - std::sin(rot_) * y_km);
    lat = 1e3 * (std::sin(rot_) * x_km + std::cos(rot_) * y_km);
    inv_->Transform(1, &lon, &lat);
  }

 private:
  double rot_ = 0.0;
  OGRSpatialReference proj_, wgs_;
  std::unique_ptr<OGRCoordinateTransformation> inv_;
};

// Horizontal distance in metres between two nearby lon/lat points.
// WGS 84 meridional (M) and prime-vertical (N) radii at the mean latitude: good to a few mm
// over a kilometre, independent of PROJ.
inline double metres_apart(double lon1, double lat1, double lon2, double lat2) {
  const double a = 6378137.0, e2 = 6.69437999014e-3;
  const double phi = 0.5 * (lat1 + lat2) * M_PI / 180.0, s2 = std::sin(phi) * std::sin(phi);
  const double m = a * (1 - e2) / std::pow(1 - e2 * s2, 1.5), n = a / std::sqrt(1 - e2 * s2);
  const double dx = (lon2 - lon1) * M_PI / 180.0 * n * std::cos(phi);
  const double dy = (lat2 - lat1) * M_PI / 180.0 * m;
  return std::hypot(dx, dy);
}

// A 40 x 40 ESRI ASCII grid at 0.001 deg over (10.0, 45.0), geographic by the no-.prj rule,
// heights 300 + row + column metres, with one no-data cell (-9999) at row 20, column 20.
inline std::string grid_with_one_hole() {
  std::string grid =
      "ncols 40\nnrows 40\nxllcorner 10.0\nyllcorner 45.0\ncellsize 0.001\n"
      "NODATA_value -9999\n";
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      grid += (r == 20 && c == 20 ? "-9999" : std::to_string(300 + r + c)) + " ";
    }
    grid += "\n";
  }
  return grid;
}

// Lon/lat (WGS 84) of the point at fractions (fx, fy) of a projected raster's extent, read with
// GDAL directly (for placing S and T on a raster whose CRS is not geographic).
inline void lonlat_at_fraction(const std::string& path, double fx, double fy, double& lon,
                               double& lat) {
  GDALAllRegister();
  CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  ASSERT_TRUE(ds) << path;
  double gt[6];
  ds->GetGeoTransform(gt);
  OGRSpatialReference src(*ds->GetSpatialRef()), wgs;
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&src, &wgs));
  lon = gt[0] + fx * ds->GetRasterXSize() * gt[1];
  lat = gt[3] + fy * ds->GetRasterYSize() * gt[5];
  ct->Transform(1, &lon, &lat);
}

// One planning case over every DEM of the data folder: S, T, z_max and the no-data rule that
// suits it (the real-terrain tests share them so that "every DEM" means the same everywhere).

struct Case {
  const char* label;
  const char* file;
  double lon_s, lat_s, lon_t, lat_t;
  double z_max_m;
  const char* nodata;
};

inline const Case kCases[] = {
    {"srtm_hgt", "N22W160.hgt", -159.62, 22.03, -159.58, 22.06, 2300, "unknown"},
    {"srtm_hgt_zip", "N22W160v2.3a.hgt.zip", -159.62, 22.03, -159.58, 22.06, 2300, "unknown"},
    {"srtm_sea_zip", "N10W110.hgt.zip", -109.25, 10.28, -109.21, 10.31, 500, "unknown"},
    {"dted", "n00_e006_3arc_v2.dt1", 6.60, 0.22, 6.64, 0.26, 2500, "unknown"},
    {"esri_ascii", "srtmgl3_boulder_co.asc", -105.53, 40.12, -105.49, 40.15, 3800, "error"},
    {"esri_ascii_1arcsec", "west_bijou_escarpment_snippet.asc", -104.336, 39.5155, -104.312,
     39.5155, 2200, "error"},
    {"geotiff_geographic", "dem-hills.tiff", -87.500, 39.420, -87.487, 39.424, 500, "unknown"},
    // The UTM GeoTIFF: S and T are set from its corners in the test (lon/lat unknown here).
    {"geotiff_utm", "ChrismasTerrain.tif", 0, 0, 0, 0, 800, "error"},
};

inline json case_scenario(const Case& c) {
  if (std::string(c.file) != "ChrismasTerrain.tif") {
    json j = geo_scenario(data_file(c.file), c.lon_s, c.lat_s, c.lon_t, c.lat_t, c.z_max_m);
    j["terrain"]["nodata"] = c.nodata;
    return j;
  }
  const std::string path = data_file(c.file);
  double ls, as, lt, at_;
  geo_test::lonlat_at_fraction(path, 0.3, 0.35, ls, as);
  geo_test::lonlat_at_fraction(path, 0.7, 0.65, lt, at_);
  json j = geo_scenario(path, ls, as, lt, at_, c.z_max_m, 40);
  j["terrain"]["cell_m"] = 25;
  j["frame"]["corridor_half_width_m"] = 400;
  j["lattice"]["h_x_m"] = 250;
  j["lattice"]["h_y_m"] = 100;
  j["lattice"]["h_z_m"] = 25;
  j["constraints"]["min_segment_m"] = 100;
  j["constraints"]["sampling_step_m"] = 10;
  return j;
}

// ---- The independent reader of the source DEM: GDAL/OGR only. ----

struct LonLatAlt {
  double lon, lat, alt;
};

// The source raster as GDAL reads it (offset, scale, unit type and mask applied with GDAL's own
// calls). ESRI ASCII grids without .prj whose corners are longitudes
// and latitudes are geographic WGS 84 (the convention their distributors use).
class IndependentDem {
 public:
  explicit IndependentDem(const std::string& path) {
    GDALAllRegister();
    CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO");
    std::string open = path;
    if (path.size() > 4 && path.substr(path.size() - 4) == ".zip") {
      open = "/vsizip/" + path;
      char** list = VSIReadDir(open.c_str());
      EXPECT_NE(list, nullptr);
      open += std::string("/") + list[0];
      CSLDestroy(list);
    }
    ds_.reset(static_cast<GDALDataset*>(GDALOpen(open.c_str(), GA_ReadOnly)));
    EXPECT_TRUE(ds_) << open;
    cols_ = ds_->GetRasterXSize();
    rows_ = ds_->GetRasterYSize();
    ds_->GetGeoTransform(gt_);
    GDALRasterBand* band = ds_->GetRasterBand(1);
    z_.resize(static_cast<std::size_t>(cols_) * rows_);
    EXPECT_EQ(band->RasterIO(GF_Read, 0, 0, cols_, rows_, z_.data(), cols_, rows_, GDT_Float64, 0,
                             0, nullptr),
              CE_None);
    // Heights as GDAL defines them: the stored value times the band's scale plus its offset, in
    // the band's unit; no data where GDAL's mask band says so or at the no-data value.
    const std::string unit = band->GetUnitType();
    const double unit_m = unit == "ft" || unit == "foot" ? 0.3048
                          : unit == "US survey foot"     ? 1200.0 / 3937.0
                                                         : 1.0;
    const double offset = band->GetOffset(nullptr), scale = band->GetScale(nullptr);
    int has = 0;
    const double nodata = band->GetNoDataValue(&has);
    std::vector<GByte> mask(z_.size(), 255);
    if ((band->GetMaskFlags() & GMF_ALL_VALID) == 0) {
      EXPECT_EQ(band->GetMaskBand()->RasterIO(GF_Read, 0, 0, cols_, rows_, mask.data(), cols_,
                                              rows_, GDT_Byte, 0, 0, nullptr),
                CE_None);
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < z_.size(); ++i) {
      const bool void_cell = mask[i] == 0 || (has != 0 && z_[i] == nodata) || !std::isfinite(z_[i]);
      z_[i] = void_cell ? nan : (z_[i] * scale + offset) * unit_m;
    }
    const OGRSpatialReference* srs = ds_->GetSpatialRef();
    if (srs != nullptr && !srs->IsEmpty()) {
      srs_ = *srs;
    } else {
      srs_.SetWellKnownGeogCS("WGS84");
    }
    srs_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    wgs_.SetWellKnownGeogCS("WGS84");
    wgs_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    ct_.reset(OGRCreateCoordinateTransformation(&wgs_, &srs_));
    EXPECT_TRUE(ct_);
  }

  // Ground in metres at lon/lat; NaN when a cell of the bilinear support is no-data.
  double ground_m(double lon, double lat) const {
    double x = lon, y = lat;
    ct_->Transform(1, &x, &y);
    // A geographic raster across the antimeridian (lon 179.9 .. 180.1) holds -179.95 as 180.05.
    if (srs_.IsGeographic()) {
      while (x < gt_[0]) x += 360.0;
      while (x >= gt_[0] + 360.0) x -= 360.0;
    }
    // Inverse of a north-up geotransform (every DEM here has gt[2] = gt[4] = 0).
    const double p = (x - gt_[0]) / gt_[1], l = (y - gt_[3]) / gt_[5];
    const double fx = p - 0.5, fy = l - 0.5;
    const int c = static_cast<int>(std::floor(fx)), r = static_cast<int>(std::floor(fy));
    EXPECT_TRUE(c >= 0 && r >= 0 && c + 1 < cols_ && r + 1 < rows_) << lon << ", " << lat;
    const double tx = fx - c, ty = fy - r;
    auto at = [&](int cc, int rr) { return z_[static_cast<std::size_t>(rr) * cols_ + cc]; };
    const double v[4] = {at(c, r), at(c + 1, r), at(c, r + 1), at(c + 1, r + 1)};
    for (double q : v) {
      if (std::isnan(q)) return std::numeric_limits<double>::quiet_NaN();
    }
    const double a = v[0] + (v[1] - v[0]) * tx, b = v[2] + (v[3] - v[2]) * tx;
    return a + (b - a) * ty;
  }

 private:
  std::unique_ptr<GDALDataset> ds_;
  int cols_ = 0, rows_ = 0;
  double gt_[6];
  std::vector<double> z_;  // metres; NaN where there is no data
  OGRSpatialReference srs_, wgs_;
  std::unique_ptr<OGRCoordinateTransformation> ct_;
};

// Local east/north metres of b relative to a (WGS 84 radii at the mean latitude).
// The longitude difference b - a the short way round (a leg across the antimeridian).
inline double lon_step(double a, double b) {
  const double d = b - a;
  return d - 360.0 * std::round(d / 360.0);
}

inline void east_north_m(const LonLatAlt& a, const LonLatAlt& b, double& e, double& n) {
  const double ra = 6378137.0, e2 = 6.69437999014e-3;
  const double phi = 0.5 * (a.lat + b.lat) * M_PI / 180.0, s2 = std::sin(phi) * std::sin(phi);
  const double m = ra * (1 - e2) / std::pow(1 - e2 * s2, 1.5), nn = ra / std::sqrt(1 - e2 * s2);
  e = lon_step(a.lon, b.lon) * M_PI / 180.0 * nn * std::cos(phi);
  n = (b.lat - a.lat) * M_PI / 180.0 * m;
}

}  // namespace geo_test
