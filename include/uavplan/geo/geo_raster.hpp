// Any geo-referenced raster GDAL reads (GeoTIFF, SRTM .hgt, also zipped through /vsizip/, DTED,
// ESRI ASCII grid, ...) brought into a GeoFrame: the part of the source that covers the planning
// region is read, its no-data cells are refused or filled by the scenario's policy, and it is
// warped (GDAL warper, bilinear) onto a square grid in the local frame, heights in km. The result
// is an ordinary RasterTerrain, so every planner, the evaluator and the certified check use it
// unchanged.
#pragma once

#include <optional>
#include <string>

#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace uavplan {

enum class NodataPolicy { error, fill_min, fill_nearest, fill_value };
const char* to_string(NodataPolicy policy);

struct GeoRasterOptions {
  NodataPolicy nodata = NodataPolicy::error;
  double fill_value_m = 0.0;      // NodataPolicy::fill_value
  std::optional<double> cell_m;   // grid step of the warped grid; unset: the source's
  bool allow_remote = false;      // terrain.allow_remote: let GDAL open URLs etc. (raster_source.hpp)
};

struct GeoRasterInfo {
  std::string opened_path;  // what GDAL opened (a .zip becomes /vsizip/...)
  std::string driver;       // GDAL driver short name
  std::string source_crs;   // the source's CRS as a PROJ string
  bool crs_assumed = false; // no CRS in the file; lon/lat WGS 84 assumed (ASCII grid rule)
  double source_cell_m = 0.0;
  double cell_m = 0.0;      // the warped grid's step
  long nodata_filled = 0;   // source cells filled by the policy
};

// region_km: the rectangle of the local frame to cover (cell centres at least span it).
// Throws InputError (field "terrain.path", value = the file) for a missing file, a file that is
// not a raster, a raster without CRS, a region the raster does not cover, or a no-data cell
// under NodataPolicy::error (naming the cell).
RasterTerrain load_geo_raster(const std::string& path, const GeoFrame& frame,
                              const Extent& region_km, const GeoRasterOptions& options,
                              GeoRasterInfo* info = nullptr);

}  // namespace uavplan
