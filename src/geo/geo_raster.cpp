// Geo-referenced raster -> local-frame RasterTerrain. Steps: open (a .zip through /vsizip/, PAM
// off so that read-only data is never written to), find the CRS (an ESRI ASCII grid without .prj
// whose corners are valid longitudes/latitudes is taken as WGS 84 geographic), read the source
// window that covers the region plus a margin for the bilinear kernel, apply the no-data policy
// there, then warp that window with GDALReprojectImage (bilinear) onto the local grid.
#include "uavplan/geo/geo_raster.hpp"

#include <gdal_priv.h>
#include <gdalwarper.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <limits>
#include <mutex>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/terrain/raster_source.hpp"

namespace uavplan {

const char* to_string(NodataPolicy p) {
  switch (p) {
    case NodataPolicy::error: return "error";
    case NodataPolicy::fill_min: return "fill_min";
    case NodataPolicy::fill_nearest: return "fill_nearest";
    case NodataPolicy::fill_value: return "fill_value";
  }
  return "?";
}

namespace {

constexpr double kEarthRadiusM = 6371008.8;  // mean radius; only used to size grid cells
constexpr double kUnset = -1e300;            // marks destination cells the warp did not write

void register_gdal_once() {
  static std::once_flag flag;
  std::call_once(flag, [] {
    GDALAllRegister();
    CPLSetErrorHandler(CPLQuietErrorHandler);
  });
}

[[noreturn]] void fail(const std::string& path, const std::string& rule) {
  throw InputError("terrain.path", path, rule);
}

struct DatasetCloser {
  void operator()(GDALDataset* ds) const { GDALClose(ds); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// Keeps GDAL from writing .aux.xml side files next to (or into the zip of) read-only data.
struct NoPam {
  NoPam() { CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO"); }
  ~NoPam() { CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr); }
};

DatasetPtr open_raster(const std::string& path, std::string& opened, bool allow_remote) {
  check_raster_source(path, allow_remote);  // before GDAL: no network, no FIFO, no huge header
  const bool virtual_path = path.rfind("/vsi", 0) == 0;
  if (!virtual_path && !std::filesystem::exists(path)) fail(path, "file does not exist");
  if (!virtual_path && std::filesystem::is_directory(path)) fail(path, "is a directory");
  opened = path;
  const bool zip = !virtual_path && path.size() > 4 &&
                   (path.ends_with(".zip") || path.ends_with(".ZIP"));
  if (zip) opened = "/vsizip/" + std::filesystem::absolute(path).string();
  DatasetPtr ds(static_cast<GDALDataset*>(GDALOpenEx(opened.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY,
                                                     nullptr, nullptr, nullptr)));
  if (!ds && zip) {
    // A zip with several members: open the first one GDAL reads as a raster.
    char** list = VSIReadDir(opened.c_str());
    for (int i = 0; list != nullptr && list[i] != nullptr && !ds; ++i) {
      const std::string member = opened + "/" + list[i];
      ds.reset(static_cast<GDALDataset*>(GDALOpenEx(member.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY,
                                                    nullptr, nullptr, nullptr)));
      if (ds) opened = member;
    }
    CSLDestroy(list);
  }
  if (!ds) fail(path, std::string("not a raster GDAL can read: ") + CPLGetLastErrorMsg());
  if (ds->GetRasterCount() < 1) fail(path, "raster has no band");
  return ds;
}

// Metres per vertical unit of the band.
double vertical_unit_m(GDALRasterBand* band, const std::string& path) {
  std::string unit = band->GetUnitType() ? band->GetUnitType() : "";
  std::transform(unit.begin(), unit.end(), unit.begin(), ::tolower);
  if (unit.empty() || unit == "m" || unit == "metre" || unit == "meter" || unit == "metres" ||
      unit == "meters") {
    return 1.0;
  }
  if (unit == "ft" || unit == "foot" || unit == "feet" || unit == "international foot") return 0.3048;
  if (unit == "us-ft" || unit == "us survey foot") return 1200.0 / 3937.0;
  fail(path, "height unit \"" + unit + "\" is not metres or feet");
}

}  // namespace

RasterTerrain load_geo_raster(const std::string& path, const GeoFrame& frame,
                              const Extent& region, const GeoRasterOptions& options,
                              GeoRasterInfo* info_out) {
  register_gdal_once();
  NoPam no_pam;
  GeoRasterInfo info;
  DatasetPtr ds = open_raster(path, info.opened_path, options.allow_remote);
  info.driver = ds->GetDriver() ? ds->GetDriver()->GetDescription() : "?";
  const int src_cols = ds->GetRasterXSize();
  const int src_rows = ds->GetRasterYSize();
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None) fail(path, "raster has no geotransform (not geo-referenced)");

  OGRSpatialReference src_srs;
  if (const OGRSpatialReference* srs = ds->GetSpatialRef(); srs != nullptr && !srs->IsEmpty()) {
    src_srs = *srs;
  } else {
    // An ESRI ASCII grid carries its CRS only in a side .prj file. Without one, corners that are
    // valid longitudes and latitudes mean geographic WGS 84 (how SRTM-derived ASCII grids are
    // distributed); anything else is refused rather than guessed.
    const double x_lo = gt[0], x_hi = gt[0] + src_cols * gt[1];
    const double y_a = gt[3], y_b = gt[3] + src_rows * gt[5];
    const bool lonlat = gt[2] == 0.0 && gt[4] == 0.0 && x_lo >= -180.0 && x_hi <= 180.0 &&
                        std::min(y_a, y_b) >= -90.0 && std::max(y_a, y_b) <= 90.0;
    if (info.driver != "AAIGrid" || !lonlat) {
      fail(path, "raster has no coordinate reference system (a geo scenario needs one)");
    }
    src_srs.SetWellKnownGeogCS("WGS84");
    info.crs_assumed = true;
  }
  src_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  {
    char* proj4 = nullptr;
    src_srs.exportToProj4(&proj4);
    info.source_crs = proj4 ? proj4 : "";
    CPLFree(proj4);
  }

  // Source cell size in metres, to choose the warped grid's step.
  if (src_srs.IsGeographic()) {
    const double m_per_deg = kEarthRadiusM * kPi / 180.0;
    const double dx = std::hypot(gt[1], gt[4]) * m_per_deg * std::cos(deg_to_rad(frame.lat0_deg()));
    const double dy = std::hypot(gt[2], gt[5]) * m_per_deg;
    info.source_cell_m = std::min(dx, dy);
  } else {
    const double unit = src_srs.GetLinearUnits();
    info.source_cell_m = std::min(std::hypot(gt[1], gt[4]), std::hypot(gt[2], gt[5])) * unit;
  }
  info.cell_m = options.cell_m ? *options.cell_m : info.source_cell_m;
  if (!(info.cell_m > 0.0)) fail(path, "cannot derive a grid step from the raster's cell size");

  // Destination grid: cell centres at x0 + c * cell, y0 + r * cell, covering the region.
  const double cell_km = info.cell_m * 1e-3;
  const double x0 = region.x_min_km, y0 = region.y_min_km;
  const int cols = std::max(2, static_cast<int>(std::ceil((region.x_max_km - x0) / cell_km - 1e-9)) + 1);
  const int rows = std::max(2, static_cast<int>(std::ceil((region.y_max_km - y0) / cell_km - 1e-9)) + 1);
  if (static_cast<double>(cols) * rows > 4e7) {
    fail(path, "the warped grid would have " + std::to_string(cols) + " x " + std::to_string(rows) +
                   " cells; choose a coarser terrain.cell_m or a smaller corridor");
  }

  // Source window: the destination's cell-centre rectangle traced in source pixel coordinates.
  std::unique_ptr<OGRCoordinateTransformation> to_src(
      OGRCreateCoordinateTransformation(&frame.projected_srs(), &src_srs));
  if (!to_src) fail(path, "PROJ cannot transform the local frame into the raster's CRS");
  double inv[6];
  if (!GDALInvGeoTransform(gt, inv)) fail(path, "raster geotransform is not invertible");
  double p_min = std::numeric_limits<double>::infinity(), p_max = -p_min;
  double l_min = p_min, l_max = -p_min;
  const double xs[2] = {x0, x0 + (cols - 1) * cell_km}, ys[2] = {y0, y0 + (rows - 1) * cell_km};
  constexpr int kTrace = 64;
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i <= kTrace; ++i) {
      const double t = static_cast<double>(i) / kTrace;
      const double x = side < 2 ? xs[side] : xs[0] + (xs[1] - xs[0]) * t;
      const double y = side < 2 ? ys[0] + (ys[1] - ys[0]) * t : ys[side - 2];
      double e, n;
      frame.local_km_to_projected_m(x, y, e, n);
      if (!to_src->Transform(1, &e, &n)) fail(path, "planning region cannot be projected into the raster's CRS");
      const double p = inv[0] + e * inv[1] + n * inv[2];
      const double l = inv[3] + e * inv[4] + n * inv[5];
      p_min = std::min(p_min, p), p_max = std::max(p_max, p);
      l_min = std::min(l_min, l), l_max = std::max(l_max, l);
    }
  }
  // Bilinear needs the cell centres around each point: pixel coordinate p lies between centres
  // floor(p - 0.5) and that + 1, which must exist.
  if (p_min < 0.5 || l_min < 0.5 || p_max > src_cols - 0.5 || l_max > src_rows - 0.5) {
    fail(path, "the planning region (the S-T corridor with its margins) is not inside the "
               "raster: it needs source pixels " + std::to_string(static_cast<long>(std::floor(p_min))) +
                   ".." + std::to_string(static_cast<long>(std::ceil(p_max))) + " x " +
                   std::to_string(static_cast<long>(std::floor(l_min))) + ".." +
                   std::to_string(static_cast<long>(std::ceil(l_max))) + " of " +
                   std::to_string(src_cols) + " x " + std::to_string(src_rows));
  }
  const int margin = 2;
  const int wx0 = std::max(0, static_cast<int>(std::floor(p_min - 0.5)) - margin);
  const int wy0 = std::max(0, static_cast<int>(std::floor(l_min - 0.5)) - margin);
  const int wx1 = std::min(src_cols - 1, static_cast<int>(std::ceil(p_max - 0.5)) + margin);
  const int wy1 = std::min(src_rows - 1, static_cast<int>(std::ceil(l_max - 0.5)) + margin);
  const int ww = wx1 - wx0 + 1, wh = wy1 - wy0 + 1;

  GDALRasterBand* band = ds->GetRasterBand(1);
  const double unit_m = vertical_unit_m(band, path);
  std::vector<double> win(static_cast<std::size_t>(ww) * wh);
  if (band->RasterIO(GF_Read, wx0, wy0, ww, wh, win.data(), ww, wh, GDT_Float64, 0, 0, nullptr) != CE_None) {
    fail(path, std::string("read failed: ") + CPLGetLastErrorMsg());
  }
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  std::vector<std::uint8_t> valid(win.size(), 1);
  long invalid = 0;
  double vmin = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < win.size(); ++i) {
    const double v = win[i];
    if ((has_nodata && v == nodata) || !std::isfinite(v)) {
      valid[i] = 0;
      ++invalid;
      if (options.nodata == NodataPolicy::error) {
        const long c = wx0 + static_cast<long>(i % ww), r = wy0 + static_cast<long>(i / ww);
        fail(path, "no-data value at cell (column " + std::to_string(c) + ", row " + std::to_string(r) +
                       ") inside the planning region; set terrain.nodata to \"fill_min\", "
                       "\"fill_nearest\" or a height in metres to fill such cells");
      }
    } else {
      vmin = std::min(vmin, v);
    }
  }
  if (invalid == static_cast<long>(win.size())) fail(path, "every cell of the planning region is no-data");
  if (invalid > 0) {
    if (options.nodata == NodataPolicy::fill_min || options.nodata == NodataPolicy::fill_value) {
      const double fill = options.nodata == NodataPolicy::fill_min ? vmin : options.fill_value_m / unit_m;
      for (std::size_t i = 0; i < win.size(); ++i) {
        if (!valid[i]) win[i] = fill;
      }
    } else {
      // Nearest valid cell in grid steps: a breadth-first sweep from every valid cell at once
      // (4-neighbourhood); ties go to the cell reached first, so the fill is deterministic.
      std::deque<std::size_t> queue;
      for (std::size_t i = 0; i < win.size(); ++i) {
        if (valid[i]) queue.push_back(i);
      }
      while (!queue.empty()) {
        const std::size_t i = queue.front();
        queue.pop_front();
        const int c = static_cast<int>(i % ww), r = static_cast<int>(i / ww);
        const int nc[4] = {c - 1, c + 1, c, c}, nr[4] = {r, r, r - 1, r + 1};
        for (int k = 0; k < 4; ++k) {
          if (nc[k] < 0 || nc[k] >= ww || nr[k] < 0 || nr[k] >= wh) continue;
          const std::size_t j = static_cast<std::size_t>(nr[k]) * ww + nc[k];
          if (valid[j]) continue;
          valid[j] = 1;
          win[j] = win[i];
          queue.push_back(j);
        }
      }
    }
  }
  info.nodata_filled = invalid;

  // Warp: source window (in memory, no no-data left) -> local grid (rotated geotransform over the
  // unrotated transverse Mercator, rows running south-up in local y).
  GDALDriver* mem = GetGDALDriverManager()->GetDriverByName("MEM");
  if (mem == nullptr) throw std::runtime_error("GDAL MEM driver missing");
  DatasetPtr src(mem->Create("", ww, wh, 1, GDT_Float64, nullptr));
  double sgt[6] = {gt[0] + wx0 * gt[1] + wy0 * gt[2], gt[1], gt[2],
                   gt[3] + wx0 * gt[4] + wy0 * gt[5], gt[4], gt[5]};
  src->SetGeoTransform(sgt);
  src->SetSpatialRef(&src_srs);
  if (src->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, ww, wh, win.data(), ww, wh, GDT_Float64, 0, 0,
                                      nullptr) != CE_None) {
    throw std::runtime_error("GDAL MEM write failed");
  }
  DatasetPtr dst(mem->Create("", cols, rows, 1, GDT_Float64, nullptr));
  const double c = std::cos(deg_to_rad(frame.rotation_deg())), s = std::sin(deg_to_rad(frame.rotation_deg()));
  // Pixel corner (P, L) is local (x0 + (P - 0.5) cell, y0 + (L - 0.5) cell), then rotated to E, N.
  const double cm = info.cell_m;
  const double ox = x0 * 1e3 - 0.5 * cm, oy = y0 * 1e3 - 0.5 * cm;
  double dgt[6] = {c * ox - s * oy, c * cm, -s * cm, s * ox + c * oy, s * cm, c * cm};
  dst->SetGeoTransform(dgt);
  dst->SetSpatialRef(&frame.projected_srs());
  GDALRasterBand* dband = dst->GetRasterBand(1);
  dband->SetNoDataValue(kUnset);
  dband->Fill(kUnset);
  if (GDALReprojectImage(src.get(), nullptr, dst.get(), nullptr, GRA_Bilinear, 0.0, 0.0, nullptr,
                         nullptr, nullptr) != CE_None) {
    fail(path, std::string("warp into the local frame failed: ") + CPLGetLastErrorMsg());
  }
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  if (dband->RasterIO(GF_Read, 0, 0, cols, rows, z.data(), cols, rows, GDT_Float64, 0, 0, nullptr) != CE_None) {
    throw std::runtime_error("GDAL MEM read failed");
  }
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!(z[i] > 0.5 * kUnset)) {
      fail(path, "warped cell (column " + std::to_string(i % cols) + ", row " + std::to_string(i / cols) +
                     ") of the local grid got no value from the raster");
    }
    z[i] *= unit_m * 1e-3;
  }
  if (info_out) *info_out = info;
  return RasterTerrain(cols, rows, x0, y0, cell_km, cell_km, std::move(z), path);
}

}  // namespace uavplan
