// Raster DEM through GDAL (the backend module, terrain/detail/gdal_backend.hpp): the first band is
// read once into memory (km), then interpolated bilinearly between cell centres. The extent is the
// rectangle of cell centres, so every point of it has four neighbours; no-data cells (the no-data
// value or GDAL's mask) are rejected at load time. Heights are the band's as GDAL defines them
// (terrain/detail/band_heights.hpp): offset and scale applied, feet converted to metres.
#include "uavplan/terrain/raster_terrain.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>

#include "terrain/detail/band_heights.hpp"
#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/terrain/raster_source.hpp"

namespace uavplan {

RasterTerrain::RasterTerrain(int cols, int rows, double x0_km, double y0_km, double cell_x_km,
                             double cell_y_km, std::vector<double> heights_km, std::string source)
    : cols_(cols),
      rows_(rows),
      x0_km_(x0_km),
      y0_km_(y0_km),
      cell_x_km_(cell_x_km),
      cell_y_km_(cell_y_km),
      z_km_(std::move(heights_km)),
      source_(std::move(source)) {
  if (cols_ < 2 || rows_ < 2 || z_km_.size() != static_cast<std::size_t>(cols_) * rows_ ||
      !(cell_x_km_ > 0) || !(cell_y_km_ > 0)) {
    throw InputError("terrain.path", source_,
                     "raster must be at least 2 x 2 cells with positive cell size");
  }
  // On a bilinear cell the x-derivative is a blend of its south and north edge slopes (and the
  // y-derivative of its west and east ones), so the edge slopes bound the gradient.
  double gx = 0.0, gy = 0.0;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c + 1 < cols_; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols_ + c;
      gx = std::max(gx, std::abs(z_km_[i + 1] - z_km_[i]) / cell_x_km_);
    }
  }
  for (int r = 0; r + 1 < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols_ + c;
      gy = std::max(gy, std::abs(z_km_[i + cols_] - z_km_[i]) / cell_y_km_);
    }
  }
  slope_bound_ = std::sqrt(gx * gx + gy * gy);
}

RasterTerrain RasterTerrain::load(const std::string& path, const RasterOptions& options,
                                  std::uint64_t max_memory_bytes) {
  check_raster_source(path, options.allow_remote);
  const bool virtual_path = path.rfind("/vsi", 0) == 0;
  if (!virtual_path && !std::filesystem::exists(path)) {
    throw InputError("terrain.path", path, "file does not exist");
  }
  // GDAL is loaded only now, for a raster that may be read (a bad path is refused without it).
  const detail::GdalBackend& gdal = detail::gdal_backend();
  // GDAL's messages for this file, for the reasons below (the host's handler stays in place).
  const auto gdal_errors = gdal.capture_errors();
  std::string opened;
  const std::unique_ptr<detail::GdalRaster> ds =
      detail::open_local_raster(gdal, path, opened, true, options.allow_remote);
  if (!ds) {
    throw InputError("terrain.path", path, "not a raster GDAL can read: " + gdal_errors->reason());
  }
  if (ds->band_count() < 1) throw InputError("terrain.path", path, "raster has no band");
  std::array<double, 6> gt;
  if (!ds->geotransform(gt)) {
    throw InputError("terrain.path", path, "raster has no geotransform (origin and cell size)");
  }
  if (gt[2] != 0.0 || gt[4] != 0.0) {
    throw InputError("terrain.path", path, "rotated rasters are not supported");
  }
  const int cols = ds->cols();
  const int rows = ds->rows();
  // The header's size, before the body is read: the read buffer, its mask and the heights.
  check_memory(MemoryEstimate{}.add(2.0 * cols * rows, sizeof(double)).add(1.0 * cols * rows, 1),
               max_memory_bytes,
               "terrain raster " + path + " (" + std::to_string(cols) + " x " +
                   std::to_string(rows) + " cells)",
               "the raster's size (crop it, e.g. gdal_translate -projwin)");
  // Heights as GDAL defines them (offset, scale, metres by the unit type, masks as no-data).
  const detail::BandWindow band =
      detail::read_band_window(*ds, 0, 0, cols, rows, *gdal_errors, path);
  // GDAL rows run north to south when gt[5] < 0; store south-up so that row index grows with y.
  const bool north_up = gt[5] < 0;
  std::vector<double> z(band.z_m.size());
  for (int r = 0; r < rows; ++r) {
    const int src = north_up ? rows - 1 - r : r;
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(src) * cols + c;
      if (band.valid[i] == 0) {
        throw InputError("terrain.path", path,
                         "no-data value at cell (column " + std::to_string(c) + ", row " +
                             std::to_string(src) +
                             "); the km layout needs every cell: crop the raster to data "
                             "(gdal_translate -projwin), fill it (gdal_fillnodata.py), or use "
                             "a geo_raster scenario, where voids are unknown ground that legs "
                             "avoid unless terrain.void_ground_max_m or "
                             "terrain.void_rim_allowance_m bounds it");
      }
      const double v = band.z_m[i];
      const double z_km = v * options.z_to_km;
      if (!std::isfinite(z_km)) {
        throw InputError("terrain.z_to_km", format_number(options.z_to_km),
                         "the cell value " + format_number(v) +
                             " times z_to_km is not a finite "
                             "number; the terrain must be finite everywhere in the map");
      }
      // From the deepest ocean floor to the Karman line, as result files are judged: +-1e30 or
      // an undeclared -3.4e38 sentinel is no height.
      if (!(z_km >= -12.0 && z_km <= 100.0)) {
        throw InputError("terrain.path", path,
                         "cell (column " + std::to_string(c) + ", row " + std::to_string(src) +
                             ") holds " + format_number(v) + ", " + format_number(z_km) +
                             " km with terrain.z_to_km: outside [-12, 100] km (an undeclared "
                             "no-data value, or a wrong z_to_km)");
      }
      z[static_cast<std::size_t>(r) * cols + c] = z_km;
    }
  }
  const double cell_x = std::abs(gt[1]) * options.xy_to_km;
  const double cell_y = std::abs(gt[5]) * options.xy_to_km;
  // Centre of the south-west cell.
  const double x0 = (gt[0] + 0.5 * gt[1]) * options.xy_to_km;
  const double y0 =
      (north_up ? gt[3] + (rows - 0.5) * gt[5] : gt[3] + 0.5 * gt[5]) * options.xy_to_km;
  for (const double v :
       {cell_x, cell_y, x0, y0, x0 + (cols - 1) * cell_x, y0 + (rows - 1) * cell_y}) {
    if (!std::isfinite(v)) {
      throw InputError("terrain.xy_to_km", format_number(options.xy_to_km),
                       "the raster's extent times xy_to_km is not finite");
    }
  }
  return RasterTerrain(cols, rows, x0, y0, cell_x, cell_y, std::move(z), path);
}

Extent RasterTerrain::extent() const {
  return {x0_km_, x0_km_ + (cols_ - 1) * cell_x_km_, y0_km_, y0_km_ + (rows_ - 1) * cell_y_km_};
}

RasterTerrain::Cell RasterTerrain::locate(double x, double y) const {
  // Clamped onto the extent (cell centres), so border points use the border cell.
  const double fx = std::clamp((x - x0_km_) / cell_x_km_, 0.0, static_cast<double>(cols_ - 1));
  const double fy = std::clamp((y - y0_km_) / cell_y_km_, 0.0, static_cast<double>(rows_ - 1));
  const int c = std::min(static_cast<int>(fx), cols_ - 2);
  const int r = std::min(static_cast<int>(fy), rows_ - 2);
  return {&z_km_[static_cast<std::size_t>(r) * cols_ + c], fx - c, fy - r};
}

double RasterTerrain::height_km(double x, double y) const {
  const Cell cell = locate(x, y);
  const double tx = cell.tx, ty = cell.ty;
  const double* row0 = cell.row0;
  const double* row1 = row0 + cols_;
  const double south = row0[0] + (row0[1] - row0[0]) * tx;
  const double north = row1[0] + (row1[1] - row1[0]) * tx;
  return south + (north - south) * ty;
}

std::optional<Gradient> RasterTerrain::gradient(double x, double y) const {
  // z = south + (north - south) ty with south/north linear in tx: differentiate the bilinear
  // form of the cell height_km uses.
  const Cell cell = locate(x, y);
  const double tx = cell.tx, ty = cell.ty;
  const double* row0 = cell.row0;
  const double* row1 = row0 + cols_;
  const double south = row0[0] + (row0[1] - row0[0]) * tx;
  const double north = row1[0] + (row1[1] - row1[0]) * tx;
  const double dsouth = row0[1] - row0[0];
  const double dnorth = row1[1] - row1[0];
  return Gradient{(dsouth + (dnorth - dsouth) * ty) / cell_x_km_, (north - south) / cell_y_km_};
}

}  // namespace uavplan
