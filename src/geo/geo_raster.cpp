// Geo-referenced raster -> local-frame planning grid + source sampler. Steps: open (a .zip
// through /vsizip/, PAM off so that read-only data is never written to), find the CRS (the file's;
// else the scenario's terrain.crs; else an ESRI ASCII grid without .prj whose corners are valid
// longitudes/latitudes is taken as WGS 84 geographic), trace every planning node into source pixel
// coordinates (one batched PROJ call), read the source window that the nodes' footprints need,
// apply the no-data policy there, then give each node the maximum of the source cell-centre values
// whose bilinear support touches its footprint (the four planning cells around it, padded for the
// map's curvature and the track tolerance). docs/real-terrain.md proves that the grid's bilinear
// surface is then >= the source.
#include "uavplan/geo/geo_raster.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include "terrain/detail/gdal_errors.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/terrain/raster_source.hpp"

namespace uavplan {

const char* to_string(NodataPolicy p) {
  switch (p) {
    case NodataPolicy::error:
      return "error";
    case NodataPolicy::fill_min:
      return "fill_min";
    case NodataPolicy::fill_nearest:
      return "fill_nearest";
    case NodataPolicy::fill_value:
      return "fill_value";
    case NodataPolicy::fill_border:
      return "fill_border";
  }
  return "?";
}

namespace {

// Mean radius; only used to size grid cells and to say how far a point lies off the raster.
constexpr double kEarthRadiusM = 6371008.8;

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

// Opens the raster; errors (the scoped capture of the caller) give GDAL's own reason.
DatasetPtr open_raster(const std::string& path, std::string& opened,
                       const detail::GdalErrorCapture& errors, bool allow_remote) {
  check_raster_source(path, allow_remote);  // before GDAL: no network, no FIFO, no huge header
  const bool virtual_path = path.rfind("/vsi", 0) == 0;
  if (!virtual_path && !std::filesystem::exists(path)) fail(path, "file does not exist");
  if (!virtual_path && std::filesystem::is_directory(path)) fail(path, "is a directory");
  opened = path;
  const bool zip =
      !virtual_path && path.size() > 4 && (path.ends_with(".zip") || path.ends_with(".ZIP"));
  if (zip) opened = "/vsizip/" + std::filesystem::absolute(path).string();
  // GDAL_OF_VERBOSE_ERROR: a file no driver recognises says so, for the error below.
  DatasetPtr ds(static_cast<GDALDataset*>(
      GDALOpenEx(opened.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY | GDAL_OF_VERBOSE_ERROR, nullptr,
                 nullptr, nullptr)));
  if (!ds && zip) {
    // A zip with several members: open the first one GDAL reads as a raster.
    char** list = VSIReadDir(opened.c_str());
    for (int i = 0; list != nullptr && list[i] != nullptr && !ds; ++i) {
      const std::string member = opened + "/" + list[i];
      ds.reset(static_cast<GDALDataset*>(GDALOpenEx(
          member.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, nullptr, nullptr, nullptr)));
      if (ds) opened = member;
    }
    CSLDestroy(list);
  }
  if (!ds) fail(path, "not a raster GDAL can read: " + errors.reason());
  if (ds->GetRasterCount() < 1) fail(path, "raster has no band");
  return ds;
}

// terrain.crs parsed the way GDAL tools read a user's CRS (EPSG code, WKT, PROJ string, ...),
// without file or network access; InputError naming terrain.crs when OGR cannot read it.
OGRSpatialReference parse_scenario_crs(const std::string& text) {
  const detail::GdalErrorCapture errors;
  OGRSpatialReference srs;
  if (srs.SetFromUserInput(text.c_str(),
                           OGRSpatialReference::SET_FROM_USER_INPUT_LIMITATIONS_get()) !=
          OGRERR_NONE ||
      srs.IsEmpty()) {
    throw InputError("terrain.crs", "\"" + text + "\"",
                     "not a coordinate reference system OGR can read (e.g. \"EPSG:4326\", WKT "
                     "or a PROJ string)" +
                         (errors.any() ? ": " + errors.reason() : ""));
  }
  return srs;
}

// The source's CRS: the file's own; else terrain.crs; else, for an ESRI ASCII grid whose corners
// are valid longitudes and latitudes, geographic WGS 84. A file CRS that differs from terrain.crs
// is refused: one of the two is wrong, and guessing which would plan over misplaced terrain.
OGRSpatialReference source_crs(GDALDataset& ds, const double* gt, const std::string& path,
                               const GeoRasterOptions& options, GeoRasterInfo& info) {
  const int src_cols = ds.GetRasterXSize();
  const int src_rows = ds.GetRasterYSize();
  OGRSpatialReference src_srs;
  std::optional<OGRSpatialReference> given;
  if (!options.crs.empty()) given = parse_scenario_crs(options.crs);
  if (const OGRSpatialReference* srs = ds.GetSpatialRef(); srs != nullptr && !srs->IsEmpty()) {
    src_srs = *srs;
    // Same CRS spelled another way (EPSG code, WKT, PROJ string; lat/lon or lon/lat order) is
    // the same CRS.
    const char* const same_options[] = {"IGNORE_DATA_AXIS_TO_SRS_AXIS_MAPPING=YES",
                                        "CRITERION=EQUIVALENT_EXCEPT_AXIS_ORDER_GEOGCRS", nullptr};
    if (given && !src_srs.IsSame(&*given, same_options)) {
      char* proj4 = nullptr;
      src_srs.exportToProj4(&proj4);
      const std::string declared = proj4 ? proj4 : "";
      CPLFree(proj4);
      throw InputError("terrain.crs", "\"" + options.crs + "\"",
                       "differs from the CRS the raster " + path + " declares (" + declared +
                           "); remove terrain.crs to use the file's, or correct the file");
    }
  } else if (given) {
    src_srs = *given;
    info.crs_from_scenario = true;
  } else {
    // An ESRI ASCII grid carries its CRS only in a side .prj file. Without one, corners that are
    // valid longitudes and latitudes mean geographic WGS 84 (how SRTM-derived ASCII grids are
    // distributed); anything else is refused rather than guessed.
    const double x_lo = gt[0], x_hi = gt[0] + src_cols * gt[1];
    const double y_a = gt[3], y_b = gt[3] + src_rows * gt[5];
    const bool lonlat = gt[2] == 0.0 && gt[4] == 0.0 && x_lo >= -180.0 && x_hi <= 180.0 &&
                        std::min(y_a, y_b) >= -90.0 && std::max(y_a, y_b) <= 90.0;
    if (info.driver != "AAIGrid" || !lonlat) {
      fail(path,
           "raster has no coordinate reference system; give it one with terrain.crs "
           "(e.g. \"EPSG:32613\")");
    }
    src_srs.SetWellKnownGeogCS("WGS84");
    info.crs_assumed = true;
  }
  src_srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  char* proj4 = nullptr;
  src_srs.exportToProj4(&proj4);
  info.source_crs = proj4 ? proj4 : "";
  CPLFree(proj4);
  return src_srs;
}

// Metres per vertical unit of the band.
double vertical_unit_m(GDALRasterBand* band, const std::string& path) {
  std::string unit = band->GetUnitType() ? band->GetUnitType() : "";
  std::transform(unit.begin(), unit.end(), unit.begin(), ::tolower);
  if (unit.empty() || unit == "m" || unit == "metre" || unit == "meter" || unit == "metres" ||
      unit == "meters") {
    return 1.0;
  }
  if (unit == "ft" || unit == "foot" || unit == "feet" || unit == "international foot")
    return 0.3048;
  if (unit == "us-ft" || unit == "us survey foot") return 1200.0 / 3937.0;
  fail(path, "height unit \"" + unit + "\" is not metres or feet");
}

// What the no-data policy did to the source window: per cell the void it belongs to (-1 for a
// valid cell; voids are 4-connected groups of no-data cells) and each void's size in cells.
struct NodataFill {
  std::vector<std::int32_t> void_id;
  std::vector<long> void_cells;
  long filled = 0;
};

// Applies the scenario's no-data policy to the window (ww x wh, origin wx0, wy0 in the raster)
// in place. Refuses the first no-data cell under NodataPolicy::error, a window of nothing but
// no-data under every policy.
NodataFill fill_nodata(std::vector<double>& win, int ww, int wh, int wx0, int wy0, bool has_nodata,
                       double nodata, const GeoRasterOptions& options, double unit_m,
                       const std::string& path) {
  NodataFill out;
  out.void_id.assign(win.size(), -1);
  std::vector<std::uint8_t> valid(win.size(), 1);
  double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
  for (std::size_t i = 0; i < win.size(); ++i) {
    const double v = win[i];
    if ((has_nodata && v == nodata) || !std::isfinite(v)) {
      valid[i] = 0;
      ++out.filled;
      if (options.nodata == NodataPolicy::error) {
        const long c = wx0 + static_cast<long>(i % ww), r = wy0 + static_cast<long>(i / ww);
        fail(path, "no-data value at cell (column " + std::to_string(c) + ", row " +
                       std::to_string(r) +
                       ") inside the planning region; set terrain.nodata to \"fill_border\", "
                       "\"fill_min\", \"fill_nearest\" or a height in metres to fill such cells");
      }
    } else {
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  }
  if (out.filled == static_cast<long>(win.size())) {
    fail(path, "every cell of the planning region is no-data");
  }
  if (out.filled == 0) return out;

  // Voids: 4-connected components of no-data cells, labelled in scan order (deterministic). The
  // highest valid cell 8-bordering each void is its conservative fill: bilinear heights inside
  // the void then never drop below the rim the data does show.
  std::vector<double> border_max;
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < win.size(); ++seed) {
    if (valid[seed] || out.void_id[seed] >= 0) continue;
    const auto id = static_cast<std::int32_t>(out.void_cells.size());
    out.void_cells.push_back(0);
    border_max.push_back(-std::numeric_limits<double>::infinity());
    out.void_id[seed] = id;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      ++out.void_cells[id];
      const int c = static_cast<int>(i % ww), r = static_cast<int>(i / ww);
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          const int nc = c + dc, nr = r + dr;
          if ((dc == 0 && dr == 0) || nc < 0 || nc >= ww || nr < 0 || nr >= wh) continue;
          const std::size_t j = static_cast<std::size_t>(nr) * ww + nc;
          if (valid[j]) {
            border_max[id] = std::max(border_max[id], win[j]);
          } else if ((dc == 0 || dr == 0) && out.void_id[j] < 0) {
            out.void_id[j] = id;
            stack.push_back(j);
          }
        }
      }
    }
  }

  if (options.nodata == NodataPolicy::fill_border) {
    for (std::size_t i = 0; i < win.size(); ++i) {
      // A void whose cells touch no valid cell inside the window (it fills a window edge) takes
      // the window's highest valid height.
      if (!valid[i]) {
        const double b = border_max[out.void_id[i]];
        win[i] = std::isfinite(b) ? b : vmax;
      }
    }
  } else if (options.nodata == NodataPolicy::fill_min ||
             options.nodata == NodataPolicy::fill_value) {
    const double fill =
        options.nodata == NodataPolicy::fill_min ? vmin : options.fill_value_m / unit_m;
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
  return out;
}

}  // namespace

void check_points_on_raster(const std::string& path, const GeoRasterOptions& options,
                            const std::vector<GeoPoint>& points) {
  const detail::GdalErrorCapture gdal_errors;
  NoPam no_pam;
  GeoRasterInfo info;
  DatasetPtr ds = open_raster(path, info.opened_path, gdal_errors, options.allow_remote);
  info.driver = ds->GetDriver() ? ds->GetDriver()->GetDescription() : "?";
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    fail(path, "raster has no geotransform (not geo-referenced)");
  const OGRSpatialReference src_srs = source_crs(*ds, gt, path, options, info);
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_src(
      OGRCreateCoordinateTransformation(&wgs84, &src_srs));
  std::unique_ptr<OGRCoordinateTransformation> to_wgs(
      OGRCreateCoordinateTransformation(&src_srs, &wgs84));
  if (!to_src || !to_wgs) fail(path, "PROJ cannot transform lon/lat into the raster's CRS");
  double inv[6];
  if (!GDALInvGeoTransform(gt, inv)) fail(path, "raster geotransform is not invertible");
  const double cols = ds->GetRasterXSize(), rows = ds->GetRasterYSize();
  // Pixel (p, l) -> lon/lat; false when PROJ cannot.
  auto pixel_to_lonlat = [&](double p, double l, double& lon, double& lat) {
    lon = gt[0] + p * gt[1] + l * gt[2];
    lat = gt[3] + p * gt[4] + l * gt[5];
    return to_wgs->Transform(1, &lon, &lat) != 0;
  };
  for (const GeoPoint& pt : points) {
    // Degrees to 1e-7 (about 1 cm): enough to recognise a point, without binary noise.
    auto deg = [](double v) { return format_number(std::round(v * 1e7) / 1e7); };
    const std::string where = "lon_deg = " + deg(pt.lon_deg) + ", lat_deg = " + deg(pt.lat_deg);
    double e = pt.lon_deg, n = pt.lat_deg;
    if (!to_src->Transform(1, &e, &n)) {
      throw InputError(pt.name, where, "cannot be projected into the CRS of the raster " + path);
    }
    const double p = inv[0] + e * inv[1] + n * inv[2];
    const double l = inv[3] + e * inv[4] + n * inv[5];
    // Bilinear heights exist between the outermost cell centres (pixel coordinates 0.5 from the
    // border), as load_geo_raster requires.
    const double pc = std::clamp(p, 0.5, cols - 0.5), lc = std::clamp(l, 0.5, rows - 0.5);
    if (pc == p && lc == l) continue;
    // Edges by the file's pixel axes: columns run east when gt[1] > 0, rows south when gt[5] < 0.
    std::string edges;
    auto add_edge = [&edges](const char* name) {
      edges += (edges.empty() ? "" : " and ") + std::string(name);
    };
    if (p < 0.5) add_edge(gt[1] > 0 ? "west" : "east");
    if (p > cols - 0.5) add_edge(gt[1] > 0 ? "east" : "west");
    if (l < 0.5) add_edge(gt[5] < 0 ? "north" : "south");
    if (l > rows - 0.5) add_edge(gt[5] < 0 ? "south" : "north");
    double lon_c, lat_c;
    std::string rule = "outside the raster " + path;
    if (pixel_to_lonlat(pc, lc, lon_c, lat_c)) {
      // Great-circle distance to the nearest covered point (mean Earth radius; metres matter
      // here, not millimetres).
      const double f1 = deg_to_rad(pt.lat_deg), f2 = deg_to_rad(lat_c);
      const double df = f2 - f1, dl = deg_to_rad(lon_c - pt.lon_deg);
      const double h = std::sin(df / 2) * std::sin(df / 2) +
                       std::cos(f1) * std::cos(f2) * std::sin(dl / 2) * std::sin(dl / 2);
      const double metres = 2.0 * kEarthRadiusM * std::asin(std::min(1.0, std::sqrt(h)));
      rule += ": " + format_fixed(metres, 0) + " m beyond its " + edges + " edge";
    } else {
      rule += ", beyond its " + edges + " edge";
    }
    double lon0, lat0, lon1, lat1;
    if (pixel_to_lonlat(0.5, 0.5, lon0, lat0) &&
        pixel_to_lonlat(cols - 0.5, rows - 0.5, lon1, lat1)) {
      rule += " (its cell centres span lon " + deg(std::min(lon0, lon1)) + " .. " +
              deg(std::max(lon0, lon1)) + ", lat " + deg(std::min(lat0, lat1)) + " .. " +
              deg(std::max(lat0, lat1)) + ")";
    }
    throw InputError(pt.name, where, rule);
  }
}

SourceRaster::SourceRaster(const GeoFrame& frame,
                           std::unique_ptr<OGRCoordinateTransformation> to_source,
                           const double inv_geotransform[6], int x0, int y0, int cols, int rows,
                           std::vector<double> heights_km, std::vector<std::int32_t> void_id,
                           std::vector<long> void_cells, double cell_area_m2, std::string source)
    : cos_(std::cos(deg_to_rad(frame.rotation_deg()))),
      sin_(std::sin(deg_to_rad(frame.rotation_deg()))),
      to_source_(std::move(to_source)),
      x0_(x0),
      y0_(y0),
      cols_(cols),
      rows_(rows),
      z_km_(std::move(heights_km)),
      void_id_(std::move(void_id)),
      void_cells_(std::move(void_cells)),
      cell_area_m2_(cell_area_m2),
      source_(std::move(source)) {
  std::copy(inv_geotransform, inv_geotransform + 6, inv_);
}

SourceRaster::~SourceRaster() = default;

void SourceRaster::to_pixel(int n, const double* x_km, const double* y_km, double* p,
                            double* l) const {
  // The same rotation as GeoFrame::local_km_to_projected_m, then PROJ into the raster's CRS.
  for (int i = 0; i < n; ++i) {
    p[i] = 1e3 * (cos_ * x_km[i] - sin_ * y_km[i]);
    l[i] = 1e3 * (sin_ * x_km[i] + cos_ * y_km[i]);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (n > 0 && !to_source_->Transform(n, p, l)) {
      throw std::runtime_error("PROJ failed to transform a point of the planning region into " +
                               source_ + "'s CRS");
    }
  }
  for (int i = 0; i < n; ++i) {
    const double e = p[i], no = l[i];
    p[i] = inv_[0] + e * inv_[1] + no * inv_[2];
    l[i] = inv_[3] + e * inv_[4] + no * inv_[5];
  }
}

void SourceRaster::sample(int n, const double* x_km, const double* y_km, double* z_km,
                          std::int32_t* void_out) const {
  std::vector<double> p(static_cast<std::size_t>(n)), l(static_cast<std::size_t>(n));
  to_pixel(n, x_km, y_km, p.data(), l.data());
  for (int i = 0; i < n; ++i) {
    // Cell centre (c, r) of the window sits at pixel coordinate (x0 + c + 0.5, y0 + r + 0.5).
    // The window covers every footprint of the planning grid, so the clamp only guards rounding.
    const double fx = std::clamp(p[i] - 0.5 - x0_, 0.0, cols_ - 1.0);
    const double fy = std::clamp(l[i] - 0.5 - y0_, 0.0, rows_ - 1.0);
    const int c = std::min(static_cast<int>(fx), cols_ - 2);
    const int r = std::min(static_cast<int>(fy), rows_ - 2);
    const double tx = fx - c, ty = fy - r;
    const std::size_t k = static_cast<std::size_t>(r) * cols_ + c;
    const double* z0 = &z_km_[k];
    const double* z1 = z0 + cols_;
    const double top = z0[0] + (z0[1] - z0[0]) * tx;
    const double bottom = z1[0] + (z1[1] - z1[0]) * tx;
    z_km[i] = top + (bottom - top) * ty;
    if (void_out != nullptr) {
      std::int32_t best = -1;
      const std::size_t cells[4] = {k, k + 1, k + cols_, k + cols_ + 1};
      const double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
      for (int q = 0; q < 4; ++q) {
        const std::int32_t id = void_id_[cells[q]];
        if (id >= 0 && w[q] > 0.0 && (best < 0 || void_cells(id) > void_cells(best))) best = id;
      }
      void_out[i] = best;
    }
  }
}

double SourceRaster::height_km(double x_km, double y_km) const {
  double z = 0.0;
  sample(1, &x_km, &y_km, &z);
  return z;
}

GeoRaster load_geo_raster(const std::string& path, const GeoFrame& frame, const Extent& region,
                          const GeoRasterOptions& options) {
  // GDAL's messages for this load, for the reasons of the errors below; the host program's own
  // handler is never replaced.
  const detail::GdalErrorCapture gdal_errors;
  NoPam no_pam;
  GeoRasterInfo info;
  DatasetPtr ds = open_raster(path, info.opened_path, gdal_errors, options.allow_remote);
  info.driver = ds->GetDriver() ? ds->GetDriver()->GetDescription() : "?";
  const int src_cols = ds->GetRasterXSize();
  const int src_rows = ds->GetRasterYSize();
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    fail(path, "raster has no geotransform (not geo-referenced)");

  const OGRSpatialReference src_srs = source_crs(*ds, gt, path, options, info);
  // Source cell size in metres, to choose the planning grid's step.
  double cell_area_m2 = 0.0;
  if (src_srs.IsGeographic()) {
    const double m_per_deg = kEarthRadiusM * kPi / 180.0;
    const double dx = std::hypot(gt[1], gt[4]) * m_per_deg * std::cos(deg_to_rad(frame.lat0_deg()));
    const double dy = std::hypot(gt[2], gt[5]) * m_per_deg;
    info.source_cell_m = std::min(dx, dy);
    cell_area_m2 = dx * dy;
  } else {
    const double unit = src_srs.GetLinearUnits();
    const double dx = std::hypot(gt[1], gt[4]) * unit, dy = std::hypot(gt[2], gt[5]) * unit;
    info.source_cell_m = std::min(dx, dy);
    cell_area_m2 = dx * dy;
  }
  // Default step: a quarter of the source cell, not below 5 m (nor the source's own cell when
  // that is finer). The envelope raises the surface by about slope x step; docs/performance.md
  // measures the raise at both steps.
  info.cell_m = options.cell_m
                    ? *options.cell_m
                    : std::max(info.source_cell_m / 4.0, std::min(info.source_cell_m, 5.0));
  if (!(info.cell_m > 0.0)) fail(path, "cannot derive a grid step from the raster's cell size");
  info.track_tolerance_m = options.track_tolerance_m;

  // Planning grid: nodes at x0 + c * cell, y0 + r * cell, covering the region.
  const double cell_km = info.cell_m * 1e-3;
  const double x0 = region.x_min_km, y0 = region.y_min_km;
  // Counted in double and checked before the cast: a tiny cell_m must not wrap to a 2 x 2 grid.
  const double cols_d = std::max(2.0, std::ceil((region.x_max_km - x0) / cell_km - 1e-9) + 1.0);
  const double rows_d = std::max(2.0, std::ceil((region.y_max_km - y0) / cell_km - 1e-9) + 1.0);
  if (!(cols_d * rows_d <= 4e7)) {
    fail(path, "the planning grid would have " + format_number(cols_d) + " x " +
                   format_number(rows_d) +
                   " cells (more than 4e7) at terrain.cell_m = " + format_number(info.cell_m) +
                   "; choose a coarser terrain.cell_m or a smaller corridor");
  }
  const int cols = static_cast<int>(cols_d), rows = static_cast<int>(rows_d);

  std::unique_ptr<OGRCoordinateTransformation> to_src(
      OGRCreateCoordinateTransformation(&frame.projected_srs(), &src_srs));
  if (!to_src) fail(path, "PROJ cannot transform the local frame into the raster's CRS");
  double inv[6];
  if (!GDALInvGeoTransform(gt, inv)) fail(path, "raster geotransform is not invertible");

  // Every node in source pixel coordinates (P, L), one batched transform.
  const std::size_t nodes = static_cast<std::size_t>(cols) * rows;
  std::vector<double> P(nodes), L(nodes);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      frame.local_km_to_projected_m(x0 + c * cell_km, y0 + r * cell_km, P[i], L[i]);
    }
  }
  if (!to_src->Transform(static_cast<int>(nodes), P.data(), L.data())) {
    fail(path, "planning region cannot be projected into the raster's CRS");
  }
  for (std::size_t i = 0; i < nodes; ++i) {
    const double e = P[i], n = L[i];
    P[i] = inv[0] + e * inv[1] + n * inv[2];
    L[i] = inv[3] + e * inv[4] + n * inv[5];
  }

  // Pads, in pixels, that make each node's 3 x 3 neighbourhood box cover its whole footprint:
  // (1) curvature: over a planning cell the map local -> pixel differs from the bilinear
  // interpolant of its corner images by at most (|f_xx| + |f_yy|) cell^2 / 8; the second
  // differences between neighbouring nodes measure f_xx cell^2 and f_yy cell^2, and the map is
  // smooth at cell scale (its curvature is of order 1 / earth radius), so the sum of the largest
  // second differences (8 times the bound) is safe. (2) track tolerance: a point within
  // tolerance_m of the planned leg is at most tolerance_m * (|dp/dx| + |dp/dy|) pixels from it.
  double sd_p = 0.0, sd_l = 0.0, jp_x = 0.0, jp_y = 0.0, jl_x = 0.0, jl_y = 0.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      if (c + 1 < cols) {
        jp_x = std::max(jp_x, std::abs(P[i + 1] - P[i]) / info.cell_m);
        jl_x = std::max(jl_x, std::abs(L[i + 1] - L[i]) / info.cell_m);
      }
      if (r + 1 < rows) {
        jp_y = std::max(jp_y, std::abs(P[i + cols] - P[i]) / info.cell_m);
        jl_y = std::max(jl_y, std::abs(L[i + cols] - L[i]) / info.cell_m);
      }
      if (c > 0 && c + 1 < cols) {
        sd_p = std::max(sd_p, std::abs(P[i - 1] - 2 * P[i] + P[i + 1]));
        sd_l = std::max(sd_l, std::abs(L[i - 1] - 2 * L[i] + L[i + 1]));
      }
      if (r > 0 && r + 1 < rows) {
        sd_p = std::max(sd_p, std::abs(P[i - cols] - 2 * P[i] + P[i + cols]));
        sd_l = std::max(sd_l, std::abs(L[i - cols] - 2 * L[i] + L[i + cols]));
      }
    }
  }
  constexpr double kRoundPx = 1e-6;
  const double pad_p = 2.0 * sd_p + 1.01 * options.track_tolerance_m * (jp_x + jp_y) + kRoundPx;
  const double pad_l = 2.0 * sd_l + 1.01 * options.track_tolerance_m * (jl_x + jl_y) + kRoundPx;

  // Per node, its padded footprint's box in source centre coordinates (fx = p - 0.5: centre i at
  // fx = i), and the centres it needs: fx lies between centres floor(fx) and that + 1.
  struct Box {
    double fx0, fx1, fy0, fy1;
  };
  std::vector<Box> boxes(nodes);
  long gi0 = std::numeric_limits<long>::max(), gj0 = gi0, gi1 = std::numeric_limits<long>::min(),
       gj1 = gi1;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      double p_lo = std::numeric_limits<double>::infinity(), p_hi = -p_lo, l_lo = p_lo,
             l_hi = -p_lo;
      for (int rr = std::max(0, r - 1); rr <= std::min(rows - 1, r + 1); ++rr) {
        for (int cc = std::max(0, c - 1); cc <= std::min(cols - 1, c + 1); ++cc) {
          const std::size_t k = static_cast<std::size_t>(rr) * cols + cc;
          p_lo = std::min(p_lo, P[k]), p_hi = std::max(p_hi, P[k]);
          l_lo = std::min(l_lo, L[k]), l_hi = std::max(l_hi, L[k]);
        }
      }
      Box& b = boxes[static_cast<std::size_t>(r) * cols + c];
      b.fx0 = p_lo - pad_p - 0.5, b.fx1 = p_hi + pad_p - 0.5;
      b.fy0 = l_lo - pad_l - 0.5, b.fy1 = l_hi + pad_l - 0.5;
      gi0 = std::min(gi0, static_cast<long>(std::floor(b.fx0)));
      gi1 = std::max(gi1, static_cast<long>(std::floor(b.fx1)) + 1);
      gj0 = std::min(gj0, static_cast<long>(std::floor(b.fy0)));
      gj1 = std::max(gj1, static_cast<long>(std::floor(b.fy1)) + 1);
    }
  }
  if (gi0 < 0 || gj0 < 0 || gi1 > src_cols - 1 || gj1 > src_rows - 1) {
    fail(path, "the planning region (the S-T corridor with its margins and the " +
                   format_number(options.track_tolerance_m) +
                   " m track tolerance) is not inside the raster: it needs source pixels " +
                   std::to_string(gi0) + ".." + std::to_string(gi1) + " x " + std::to_string(gj0) +
                   ".." + std::to_string(gj1) + " of 0.." + std::to_string(src_cols - 1) +
                   " x 0.." + std::to_string(src_rows - 1));
  }
  const int wx0 = static_cast<int>(gi0), wy0 = static_cast<int>(gj0);
  const int ww = static_cast<int>(gi1 - gi0) + 1, wh = static_cast<int>(gj1 - gj0) + 1;

  GDALRasterBand* band = ds->GetRasterBand(1);
  const double unit_m = vertical_unit_m(band, path);
  std::vector<double> win(static_cast<std::size_t>(ww) * wh);
  if (band->RasterIO(GF_Read, wx0, wy0, ww, wh, win.data(), ww, wh, GDT_Float64, 0, 0, nullptr) !=
      CE_None) {
    fail(path, "read failed: " + gdal_errors.reason());
  }
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  NodataFill fill =
      fill_nodata(win, ww, wh, wx0, wy0, has_nodata != 0, nodata, options, unit_m, path);
  info.nodata_filled = fill.filled;
  info.nodata_voids = static_cast<long>(fill.void_cells.size());
  for (const long v : fill.void_cells)
    info.largest_void_cells = std::max(info.largest_void_cells, v);

  // The upper envelope: each node takes the maximum of the source's bilinear surface over its
  // box, exactly: per source cell the box meets, the bilinear form is linear in each pixel axis
  // separately, so its maximum over the clipped rectangle lies at one of its four corners. With
  // filled_wall_m, a box whose cells touch a filled centre raises the node to the wall.
  std::vector<double> z(nodes);
  const double to_km = unit_m * 1e-3;
  double raise_sum = 0.0;
  for (std::size_t i = 0; i < nodes; ++i) {
    const Box& b = boxes[i];
    double top = -std::numeric_limits<double>::infinity();
    bool over_filled = false;
    const double ax0 = b.fx0 - wx0, ax1 = b.fx1 - wx0, ay0 = b.fy0 - wy0, ay1 = b.fy1 - wy0;
    const int c0 = static_cast<int>(std::floor(ax0)), r0 = static_cast<int>(std::floor(ay0));
    const int c1 = std::min(static_cast<int>(std::floor(ax1)), ww - 2);
    const int r1 = std::min(static_cast<int>(std::floor(ay1)), wh - 2);
    for (int j = r0; j <= r1; ++j) {
      const double ty0 = std::max(ay0, static_cast<double>(j)) - j;
      const double ty1 = std::min(ay1, j + 1.0) - j;
      for (int k = c0; k <= c1; ++k) {
        const double tx0 = std::max(ax0, static_cast<double>(k)) - k;
        const double tx1 = std::min(ax1, k + 1.0) - k;
        const std::size_t q = static_cast<std::size_t>(j) * ww + k;
        const double z00 = win[q], z10 = win[q + 1], z01 = win[q + ww], z11 = win[q + ww + 1];
        auto at = [&](double tx, double ty) {
          return z00 + (z10 - z00) * tx + (z01 - z00) * ty + (z11 - z10 - z01 + z00) * tx * ty;
        };
        top = std::max({top, at(tx0, ty0), at(tx1, ty0), at(tx0, ty1), at(tx1, ty1)});
        over_filled = over_filled || fill.void_id[q] >= 0 || fill.void_id[q + 1] >= 0 ||
                      fill.void_id[q + ww] >= 0 || fill.void_id[q + ww + 1] >= 0;
      }
    }
    // The source under the node itself, to report what the guarantee costs.
    const double fx = std::clamp(P[i] - 0.5 - wx0, 0.0, ww - 1.0);
    const double fy = std::clamp(L[i] - 0.5 - wy0, 0.0, wh - 1.0);
    const int c = std::min(static_cast<int>(fx), ww - 2),
              r = std::min(static_cast<int>(fy), wh - 2);
    const double* z0 = &win[static_cast<std::size_t>(r) * ww + c];
    const double* z1 = z0 + ww;
    const double tx = fx - c, ty = fy - r;
    const double a = z0[0] + (z0[1] - z0[0]) * tx, d = z1[0] + (z1[1] - z1[0]) * tx;
    const double raise_m = (top - (a + (d - a) * ty)) * unit_m;
    info.envelope_raise_max_m = std::max(info.envelope_raise_max_m, raise_m);
    raise_sum += raise_m;
    if (over_filled && options.filled_wall_m) {
      z[i] = *options.filled_wall_m * 1e-3;
      ++info.walled_nodes;
    } else {
      z[i] = top * to_km;
    }
  }
  info.envelope_raise_mean_m = raise_sum / static_cast<double>(nodes);

  for (double& v : win) v *= to_km;
  GeoRaster out{RasterTerrain(cols, rows, x0, y0, cell_km, cell_km, std::move(z), path),
                std::make_shared<SourceRaster>(frame, std::move(to_src), inv, wx0, wy0, ww, wh,
                                               std::move(win), std::move(fill.void_id),
                                               std::move(fill.void_cells), cell_area_m2, path),
                std::move(info)};
  return out;
}

}  // namespace uavplan
