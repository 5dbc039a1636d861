// Geo-referenced raster -> local-frame planning grid + source sampler. Steps: open (a .zip
// through /vsizip/, PAM off so that read-only data is never written to), find the CRS (the file's;
// else the scenario's terrain.crs; else an ESRI ASCII grid without .prj whose corners are valid
// longitudes/latitudes is taken as WGS 84 geographic), trace every planning node into source pixel
// coordinates (one batched PROJ call), read the source cells that the nodes' footprints need (per
// source row the columns under the corridor, SourceCells, a chunk of rows at a time; heights as
// GDAL defines them: offset, scale, unit, mask), label their voids and bound them by the
// user's statement (or wall them off as unknown ground), then give each node the maximum of the
// source cell-centre values whose bilinear support touches its footprint (the four planning cells
// around it, padded for the map's curvature and the track tolerance). docs/real-terrain.md proves
// that the grid's bilinear surface is then >= the source.
#include "uavplan/geo/geo_raster.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <vector>

#include "terrain/detail/band_heights.hpp"
#include "terrain/detail/gdal_backend.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/terrain/raster_source.hpp"

namespace uavplan {

const char* to_string(NodataPolicy p) {
  switch (p) {
    case NodataPolicy::error:
      return "error";
    case NodataPolicy::unknown:
      return "unknown";
  }
  return "?";
}

namespace {

// Mean radius; only used to size grid cells and to say how far a point lies off the raster.
constexpr double kEarthRadiusM = 6371008.8;

[[noreturn]] void fail(const std::string& path, const std::string& rule) {
  throw InputError("terrain.path", path, rule);
}

using detail::GdalCrs;
using detail::GdalRaster;
using CrsPtr = std::unique_ptr<GdalCrs>;
using Geotransform = std::array<double, 6>;

// The checks that need no GDAL (so a bad path is refused without loading it): no network, no
// FIFO, no huge header, an existing regular file.
void check_raster_path(const std::string& path, bool allow_remote) {
  check_raster_source(path, allow_remote);
  const bool virtual_path = path.rfind("/vsi", 0) == 0;
  if (!virtual_path && !std::filesystem::exists(path)) fail(path, "file does not exist");
  if (!virtual_path && std::filesystem::is_directory(path)) fail(path, "is a directory");
}

// Opens the raster (a .zip through /vsizip/) with PAM off, so that read-only data is never written
// to; errors (the scoped capture of the caller) give GDAL's own reason.
std::unique_ptr<GdalRaster> open_raster(const detail::GdalBackend& gdal, const std::string& path,
                                        std::string& opened, const detail::GdalErrorScope& errors,
                                        bool allow_remote) {
  std::unique_ptr<GdalRaster> ds =
      detail::open_local_raster(gdal, path, opened, false, allow_remote);
  if (!ds) fail(path, "not a raster GDAL can read: " + errors.reason());
  if (ds->band_count() < 1) fail(path, "raster has no band");
  return ds;
}

// terrain.crs parsed the way GDAL tools read a user's CRS (EPSG code, WKT, PROJ string, ...),
// without file or network access; InputError naming terrain.crs when OGR cannot read it.
CrsPtr parse_scenario_crs(const detail::GdalBackend& gdal, const std::string& text) {
  const auto errors = gdal.capture_errors();
  CrsPtr crs = gdal.crs_from_user_input(text);
  if (!crs) {
    throw InputError("terrain.crs", "\"" + text + "\"",
                     "not a coordinate reference system OGR can read (e.g. \"EPSG:4326\", WKT "
                     "or a PROJ string)" +
                         (errors->any() ? ": " + errors->reason() : ""));
  }
  return crs;
}

// The source's CRS: the file's own; else terrain.crs; else, for an ESRI ASCII grid whose corners
// are valid longitudes and latitudes, geographic WGS 84. A file CRS that differs from terrain.crs
// is refused: one of the two is wrong, and guessing which would plan over misplaced terrain.
CrsPtr source_crs(const detail::GdalBackend& gdal, const GdalRaster& ds, const Geotransform& gt,
                  const std::string& path, const GeoRasterOptions& options, GeoRasterInfo& info) {
  CrsPtr given;
  if (!options.crs.empty()) given = parse_scenario_crs(gdal, options.crs);
  CrsPtr src = ds.crs();
  if (src) {
    // Same CRS spelled another way (EPSG code, WKT, PROJ string; lat/lon or lon/lat order) is
    // the same CRS.
    if (given && !src->same_as(*given)) {
      throw InputError("terrain.crs", "\"" + options.crs + "\"",
                       "differs from the CRS the raster " + path + " declares (" + src->proj4() +
                           "); remove terrain.crs to use the file's, or correct the file");
    }
  } else if (given) {
    src = std::move(given);
    info.crs_from_scenario = true;
  } else {
    // An ESRI ASCII grid carries its CRS only in a side .prj file. Without one, corners that are
    // valid longitudes and latitudes mean geographic WGS 84 (how SRTM-derived ASCII grids are
    // distributed); anything else is refused rather than guessed.
    const double x_lo = gt[0], x_hi = gt[0] + ds.cols() * gt[1];
    const double y_a = gt[3], y_b = gt[3] + ds.rows() * gt[5];
    const bool lonlat = gt[2] == 0.0 && gt[4] == 0.0 && x_lo >= -180.0 && x_hi <= 180.0 &&
                        std::min(y_a, y_b) >= -90.0 && std::max(y_a, y_b) <= 90.0;
    if (info.driver != "AAIGrid" || !lonlat) {
      fail(path,
           "raster has no coordinate reference system; give it one with terrain.crs "
           "(e.g. \"EPSG:32613\")");
    }
    src = gdal.wgs84();
    info.crs_assumed = true;
  }
  info.source_crs = src->proj4();
  return src;
}

// A tile's cells in the mosaic's pixels.
struct TileRect {
  long x0, y0, w, h;
};

// An open raster with its geotransform and CRS, what both the endpoint check and the load start
// from. The error scope outlives the dataset (members are destroyed in reverse order), so every
// later failure can give GDAL's reason too; the host program's handler is never replaced.
struct OpenRaster {
  const detail::GdalBackend* gdal = nullptr;
  std::unique_ptr<detail::GdalErrorScope> errors;
  std::unique_ptr<GdalRaster> ds;
  Geotransform gt{};
  CrsPtr crs;
  std::string name;             // how messages name it (raster_list_name)
  std::vector<TileRect> tiles;  // a mosaic's tiles; empty for one raster
};

constexpr double kNoWrap = std::numeric_limits<double>::quiet_NaN();

// A geographic raster's centre longitude, around which longitudes into it are wrapped: a tile
// that spans the antimeridian (lon 179.9 .. 180.1, or -180.1 .. -179.9) then receives a point
// written as -179.95 at 180.05, its own longitude of it. NaN for a projected raster.
double wrap_longitude(const OpenRaster& r) {
  if (!r.crs->is_geographic()) return kNoWrap;
  const double p = 0.5 * r.ds->cols(), l = 0.5 * r.ds->rows();
  return r.gt[0] + p * r.gt[1] + l * r.gt[2];
}

OpenRaster open_one_raster(const std::string& path, const GeoRasterOptions& options,
                           GeoRasterInfo& info) {
  check_raster_path(path, options.allow_remote);
  OpenRaster r;
  r.gdal = &detail::gdal_backend();
  r.errors = r.gdal->capture_errors();
  r.ds = open_raster(*r.gdal, path, info.opened_path, *r.errors, options.allow_remote);
  info.driver = r.ds->driver();
  if (!r.ds->geotransform(r.gt)) fail(path, "raster has no geotransform (not geo-referenced)");
  r.crs = source_crs(*r.gdal, *r.ds, r.gt, path, options, info);
  r.name = path;
  return r;
}

// What a tile of a list must share with tile 0 so that one VRT grid holds its cells as they are
// (no resampling, no reprojection; docs/real-terrain.md, "Tiles"). GDALBuildVRT (GDAL 3.6), for
// comparison, leaves out, with a warning only, a tile of another CRS, band type,
// offset or scale; resamples a tile of another cell size onto an average grid; drops the band
// unit; reads the voids of a tile with a no-data value as height 0 when tile 0 has none; and
// does not carry an alpha or per-band mask.
struct TileFacts {
  bool declares_crs = false;
  std::string type;
  double unit_m = 1.0, offset = 0.0, scale = 1.0;
  bool has_nodata = false;
  std::string unit;
};

TileFacts tile_facts(const GdalRaster& ds, const std::string& path) {
  TileFacts f;
  f.declares_crs = ds.crs() != nullptr;
  f.type = ds.band_type();
  f.unit_m = detail::band_unit_m(ds, path);
  f.unit = ds.band_unit();
  f.offset = ds.offset();
  f.scale = ds.scale();
  double v = 0.0;
  f.has_nodata = ds.nodata(v);
  const int m = ds.mask_flags();
  const bool carried =
      m == detail::kMaskAllValid || (m & detail::kMaskNodata) != 0 || m == detail::kMaskPerDataset;
  if (!carried) {
    fail(path,
         "its mask is an alpha band or a per-band mask, which GDAL's mosaic of a list does not "
         "carry (its voids would read as ground); give its voids as a no-data value, or give "
         "the tile alone");
  }
  return f;
}

// The rules of a mosaic, tile i against tile 0 (see TileFacts).
void check_tile_matches(const TileFacts& f, const TileFacts& f0, const Geotransform& gt,
                        const Geotransform& gt0, const GdalCrs& crs, const GdalCrs& crs0,
                        const std::string& path) {
  const std::string redo =
      "; bring it onto tile 0's grid first (gdalwarp -t_srs, -tr, -tap) "
      "and give the result, so that the surface certified is the one given";
  if (f.declares_crs != f0.declares_crs) {
    fail(path, std::string(f.declares_crs ? "declares a CRS while tile 0 declares none"
                                          : "declares no CRS while tile 0 declares one") +
                   "; every tile of a list declares its CRS, or none does (then terrain.crs)");
  }
  if (!crs.same_as(crs0)) {
    fail(path, "its CRS (" + crs.proj4() + ") is not tile 0's (" + crs0.proj4() +
                   "): the tiles of a list share one CRS (GDAL's mosaic would leave this one "
                   "out)" +
                   redo);
  }
  if (gt[2] != 0.0 || gt[4] != 0.0) {
    fail(path, "its geotransform is rotated; the tiles of a list are north-up");
  }
  auto near = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::abs(b); };
  const double ox = (gt[0] - gt0[0]) / gt0[1], oy = (gt[3] - gt0[3]) / gt0[5];
  if (!near(gt[1], gt0[1]) || !near(gt[5], gt0[5]) || std::abs(ox - std::round(ox)) > 1e-6 ||
      std::abs(oy - std::round(oy)) > 1e-6) {
    fail(path, "its cells (" + format_number(gt[1]) + " x " + format_number(gt[5]) +
                   " from origin " + format_number(gt[0]) + ", " + format_number(gt[3]) +
                   ") are not on tile 0's grid (" + format_number(gt0[1]) + " x " +
                   format_number(gt0[5]) + " from " + format_number(gt0[0]) + ", " +
                   format_number(gt0[3]) +
                   "): the tiles of a list share one cell size and origins a whole number of "
                   "cells apart (GDAL's mosaic would resample this one, and the clearance would "
                   "be certified over the resampled cells, not this tile's)" +
                   redo);
  }
  if (f.type != f0.type || f.offset != f0.offset || f.scale != f0.scale) {
    fail(path, "band 1 is " + f.type + " with offset " + format_number(f.offset) + ", scale " +
                   format_number(f.scale) + " while tile 0's is " + f0.type + " with offset " +
                   format_number(f0.offset) + ", scale " + format_number(f0.scale) +
                   ": the tiles of a list share them (GDAL's mosaic would leave this one out); "
                   "convert it (gdal_translate -ot, -a_offset, -a_scale)");
  }
  if (f.unit_m != f0.unit_m) {
    fail(path, "band 1's height unit \"" + printable(f.unit) + "\" is not tile 0's (\"" +
                   printable(f0.unit) + "\"): the tiles of a list share one unit");
  }
  if (f.has_nodata != f0.has_nodata) {
    fail(path, std::string(f.has_nodata ? "declares a no-data value while tile 0 declares none"
                                        : "declares no no-data value while tile 0 declares one") +
                   ": every tile of a list declares one, or none does (in GDAL's mosaic the "
                   "voids of such a tile would read as height 0)");
  }
}

// InputError of a tile: "terrain.path" becomes "terrain.path[i]".
template <class F>
auto for_tile(std::size_t i, F&& f) {
  try {
    return f();
  } catch (const InputError& e) {
    if (e.field() != "terrain.path") throw;
    throw InputError("terrain.path[" + std::to_string(i) + "]", e.value(), e.rule());
  }
}

// Each tile opened and checked as a single raster would be, then against tile 0, then mosaicked
// by GDAL; the tiles' cells in the mosaic's pixels are kept for the gap check.
OpenRaster open_mosaic(const std::vector<std::string>& paths, const GeoRasterOptions& options,
                       GeoRasterInfo& info) {
  OpenRaster r;
  r.name = raster_list_name(paths);
  std::vector<std::unique_ptr<GdalRaster>> tiles;
  std::vector<Geotransform> gts;
  TileFacts f0;
  std::string opened;
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for_tile(i, [&] {
      GeoRasterInfo ti;
      OpenRaster t = open_one_raster(paths[i], options, ti);
      const TileFacts f = tile_facts(*t.ds, paths[i]);
      if (i == 0) {
        f0 = f;
        r.gdal = t.gdal;
        r.errors = std::move(t.errors);
        r.crs = std::move(t.crs);
        info = ti;
      } else {
        check_tile_matches(f, f0, t.gt, gts[0], *t.crs, *r.crs, paths[i]);
      }
      opened += (i == 0 ? "[" : ", ") + ti.opened_path;
      gts.push_back(t.gt);
      tiles.push_back(std::move(t.ds));
      return 0;
    });
  }
  info.opened_path = opened + "]";
  info.driver = "VRT of " + std::to_string(paths.size()) + " " + info.driver + " tiles";
  std::vector<std::pair<long, long>> sizes;
  for (const auto& t : tiles) sizes.emplace_back(t->cols(), t->rows());
  r.ds = r.gdal->build_mosaic(std::move(tiles), f0.unit);
  if (!r.ds) fail(r.name, "GDAL cannot mosaic the tiles: " + r.errors->reason());
  if (!r.ds->geotransform(r.gt)) fail(r.name, "GDAL's mosaic of the tiles has no geotransform");
  long cols = 0, rows = 0;
  for (std::size_t i = 0; i < gts.size(); ++i) {
    const TileRect t{std::lround((gts[i][0] - r.gt[0]) / r.gt[1]),
                     std::lround((gts[i][3] - r.gt[3]) / r.gt[5]), sizes[i].first, sizes[i].second};
    cols = std::max(cols, t.x0 + t.w), rows = std::max(rows, t.y0 + t.h);
    r.tiles.push_back(t);
  }
  // A tile GDAL left out would shrink the mosaic or leave its cells unread: refused, not planned.
  if (cols != r.ds->cols() || rows != r.ds->rows()) {
    fail(r.name, "GDAL's mosaic (" + std::to_string(r.ds->cols()) + " x " +
                     std::to_string(r.ds->rows()) + " cells) is not the tiles' union (" +
                     std::to_string(cols) + " x " + std::to_string(rows) +
                     "): GDAL left a tile out (" + r.errors->reason() + ")");
  }
  return r;
}

OpenRaster open_geo_raster(const std::vector<std::string>& paths, const GeoRasterOptions& options,
                           GeoRasterInfo& info) {
  if (paths.empty()) throw InputError("terrain.path", "[]", "must name at least one raster file");
  if (paths.size() == 1) return open_one_raster(paths[0], options, info);
  return open_mosaic(paths, options, info);
}

// A mosaic's cells read must lie in its tiles: a gap between tiles holds no cells (GDAL gives
// no-data or 0 there), so a region that reaches one is refused, naming a cell of the gap.
void check_row_in_tiles(const OpenRaster& r, long x0, long x1, long row) {
  // The row's columns x0 .. x1 - 1, cut where a tile of the row starts or ends.
  std::vector<long> xs = {x0, x1};
  for (const TileRect& t : r.tiles) {
    if (row < t.y0 || row >= t.y0 + t.h) continue;
    for (long x : {t.x0, t.x0 + t.w})
      if (x > x0 && x < x1) xs.push_back(x);
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t a = 0; a + 1 < xs.size(); ++a) {
    if (xs[a] == xs[a + 1]) continue;
    const bool in = std::any_of(r.tiles.begin(), r.tiles.end(), [&](const TileRect& t) {
      return t.x0 <= xs[a] && xs[a + 1] <= t.x0 + t.w && t.y0 <= row && row < t.y0 + t.h;
    });
    if (!in) {
      fail(r.name,
           "the planning region reaches a gap between the tiles: mosaic cells from column " +
               std::to_string(xs[a]) + ", row " + std::to_string(row) +
               " lie in no tile; add the missing tile, or keep the corridor inside the tiles "
               "given");
    }
  }
}

void check_cells_in_tiles(const OpenRaster& r, const SourceCells& cells) {
  if (r.tiles.empty()) return;
  for (int i = 0; i < cells.rows(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    check_row_in_tiles(r, cells.col_lo[u], cells.col_hi[u], cells.y0 + static_cast<long>(i));
  }
}

}  // namespace

std::string raster_list_name(const std::vector<std::string>& paths) {
  if (paths.size() == 1) return paths[0];
  std::string out = "[";
  for (std::size_t i = 0; i < paths.size(); ++i) out += (i ? ", " : "") + paths[i];
  return out + "]";
}

void check_points_on_raster(const std::string& path, const GeoRasterOptions& options,
                            const std::vector<GeoPoint>& points) {
  check_points_on_raster(std::vector<std::string>{path}, options, points);
}

void check_points_on_raster(const std::vector<std::string>& paths, const GeoRasterOptions& options,
                            const std::vector<GeoPoint>& points) {
  GeoRasterInfo info;
  const OpenRaster r = open_geo_raster(paths, options, info);
  const std::string& path = r.name;
  const CrsPtr wgs84 = r.gdal->wgs84();
  const auto to_src = r.gdal->transformation(*wgs84, *r.crs, wrap_longitude(r));
  const auto to_wgs = r.gdal->transformation(*r.crs, *wgs84, kNoWrap);
  if (!to_src || !to_wgs) fail(path, "PROJ cannot transform lon/lat into the raster's CRS");
  Geotransform inv;
  if (!r.gdal->invert_geotransform(r.gt, inv)) fail(path, "raster geotransform is not invertible");
  const Geotransform& gt = r.gt;
  const double cols = r.ds->cols(), rows = r.ds->rows();
  // Pixel (p, l) -> lon/lat; false when PROJ cannot.
  auto pixel_to_lonlat = [&](double p, double l, double& lon, double& lat) {
    lon = gt[0] + p * gt[1] + l * gt[2];
    lat = gt[3] + p * gt[4] + l * gt[5];
    return to_wgs->transform(1, &lon, &lat);
  };
  for (const GeoPoint& pt : points) {
    // Degrees to 1e-7 (about 1 cm): enough to recognise a point, without binary noise.
    auto deg = [](double v) { return format_number(std::round(v * 1e7) / 1e7); };
    const std::string where = "lon_deg = " + deg(pt.lon_deg) + ", lat_deg = " + deg(pt.lat_deg);
    double e = pt.lon_deg, n = pt.lat_deg;
    if (!to_src->transform(1, &e, &n)) {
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

SourceRaster::SourceRaster(const GeoFrame& frame, std::unique_ptr<detail::GdalTransform> to_source,
                           const double inv_geotransform[6], SourceCells cells,
                           std::vector<double> heights_km, std::vector<std::int32_t> void_id,
                           std::vector<VoidInfo> voids, double cell_area_m2, std::string source)
    : cos_(std::cos(deg_to_rad(frame.rotation_deg()))),
      sin_(std::sin(deg_to_rad(frame.rotation_deg()))),
      to_source_(std::move(to_source)),
      cells_(std::move(cells)),
      z_km_(std::move(heights_km)),
      void_id_(std::move(void_id)),
      voids_(std::move(voids)),
      unread_id_(static_cast<std::int32_t>(voids_.size())),
      cell_area_m2_(cell_area_m2),
      source_(std::move(source)) {
  if (cells_.rows() < 2 || z_km_.size() != cells_.count() || void_id_.size() != cells_.count()) {
    throw std::logic_error("SourceRaster: the heights and labels do not match the cells read");
  }
  // sample() takes a bilinear support from any two rows in a row (cells_of_boxes makes them so).
  for (std::size_t r = 0; r + 1 < cells_.col_lo.size(); ++r) {
    if (std::min(cells_.col_hi[r], cells_.col_hi[r + 1]) -
            std::max(cells_.col_lo[r], cells_.col_lo[r + 1]) <
        2) {
      throw std::logic_error("SourceRaster: source rows " + std::to_string(cells_.y0 + r) +
                             " and the next share fewer than two columns read");
    }
  }
  std::copy(inv_geotransform, inv_geotransform + 6, inv_);
  VoidInfo unread;
  unread.unread = true;
  unread.rim_complete = false;
  unread.rim_max_m = std::numeric_limits<double>::quiet_NaN();
  voids_.push_back(unread);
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
    if (n > 0 && !to_source_->transform(n, p, l)) {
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
  const SourceCells& sc = cells_;
  for (int i = 0; i < n; ++i) {
    // Cell centre (col, row) sits at pixel coordinate (col + 0.5, row + 0.5). The cells read
    // cover every footprint of the planning grid; a point beyond them is clamped onto the
    // nearest cells read, and reported as over unread (unknown) ground.
    const double gx = p[i] - 0.5, gy = l[i] - 0.5;
    const double fy = std::clamp(gy, static_cast<double>(sc.y0), sc.y0 + sc.rows() - 1.0);
    const int r = std::min(static_cast<int>(std::floor(fy)), sc.y0 + sc.rows() - 2);
    const auto ur = static_cast<std::size_t>(r - sc.y0);
    // The columns read in both rows of the support.
    const int lo = std::max(sc.col_lo[ur], sc.col_lo[ur + 1]);
    const int hi = std::min(sc.col_hi[ur], sc.col_hi[ur + 1]);
    const double fx = std::clamp(gx, static_cast<double>(lo), hi - 1.0);
    const int c = std::min(static_cast<int>(std::floor(fx)), hi - 2);
    const bool unread = fy != gy || fx != gx;
    const double tx = fx - c, ty = fy - r;
    const std::size_t k = sc.index(c, r), k1 = sc.index(c, r + 1);
    const double* z0 = &z_km_[k];
    const double* z1 = &z_km_[k1];
    const double top = z0[0] + (z0[1] - z0[0]) * tx;
    const double bottom = z1[0] + (z1[1] - z1[0]) * tx;
    z_km[i] = top + (bottom - top) * ty;
    if (void_out != nullptr) {
      std::int32_t best = unread ? unread_id_ : -1;
      const std::size_t cells[4] = {k, k + 1, k1, k1 + 1};
      const double w[4] = {(1 - tx) * (1 - ty), tx * (1 - ty), (1 - tx) * ty, tx * ty};
      for (int q = 0; q < 4; ++q) {
        const std::int32_t id = void_id_[cells[q]];
        if (id < 0 || !(w[q] > 0.0)) continue;
        // A void of unknown ground first (it decides the verdict), else the largest.
        const bool better =
            best < 0 || (void_unknown(id) && !void_unknown(best)) ||
            (void_unknown(id) == void_unknown(best) && void_cells(id) > void_cells(best));
        if (better) best = id;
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

namespace {

// Source cell size in metres (info.source_cell_m, the smaller side), and the cell's area in m^2.
double source_cell_size(const GdalCrs& crs, const Geotransform& gt, const GeoFrame& frame,
                        GeoRasterInfo& info) {
  double dx, dy;
  if (crs.is_geographic()) {
    const double m_per_deg = kEarthRadiusM * kPi / 180.0;
    dx = std::hypot(gt[1], gt[4]) * m_per_deg * std::cos(deg_to_rad(frame.lat0_deg()));
    dy = std::hypot(gt[2], gt[5]) * m_per_deg;
  } else {
    const double unit = crs.linear_units_m();
    dx = std::hypot(gt[1], gt[4]) * unit, dy = std::hypot(gt[2], gt[5]) * unit;
  }
  info.source_cell_m = std::min(dx, dy);
  return dx * dy;
}

// What makes the planning grid and the source window it reads larger.
constexpr const char* kGeoSizeKeys =
    "terrain.cell_m (coarser), frame.corridor_half_width_m, frame.margin_m or the S-T distance";

// The planning grid: nodes at x0 + c * cell, y0 + r * cell, covering the region.
struct PlanningGrid {
  double x0_km, y0_km, cell_km;
  int cols, rows;
  std::size_t nodes() const { return static_cast<std::size_t>(cols) * rows; }
};

PlanningGrid planning_grid(const Extent& region, const GeoRasterOptions& options,
                           const std::string& path, GeoRasterInfo& info) {
  // Default step: a quarter of the source cell, not below 5 m (nor the source's own cell when
  // that is finer). The envelope raises the surface by about slope x step; docs/performance.md
  // measures the raise at both steps.
  info.cell_m = options.cell_m
                    ? *options.cell_m
                    : std::max(info.source_cell_m / 4.0, std::min(info.source_cell_m, 5.0));
  if (!(info.cell_m > 0.0)) fail(path, "cannot derive a grid step from the raster's cell size");
  info.track_tolerance_m = options.track_tolerance_m;
  const double cell_km = info.cell_m * 1e-3;
  const double x0 = region.x_min_km, y0 = region.y_min_km;
  // Counted in double and checked before the cast: a tiny cell_m must not wrap to a 2 x 2 grid.
  const double cols_d = std::max(2.0, std::ceil((region.x_max_km - x0) / cell_km - 1e-9) + 1.0);
  const double rows_d = std::max(2.0, std::ceil((region.y_max_km - y0) / cell_km - 1e-9) + 1.0);
  // The memory first, so that a grid too large for the limit is refused with its size.
  check_memory(MemoryEstimate{}.add(cols_d * rows_d, kGeoGridBytesPerNode),
               options.max_memory_bytes,
               "planning grid (" + format_number(cols_d) + " x " + format_number(rows_d) +
                   " nodes at terrain.cell_m = " + format_number(info.cell_m) + " m, " +
                   format_number(kGeoGridBytesPerNode) + " B a node)",
               kGeoSizeKeys);
  // The nodes are traced in one PROJ batch, counted in int.
  constexpr double kMaxNodes = std::numeric_limits<int>::max();
  if (!(cols_d * rows_d <= kMaxNodes)) {
    fail(path, "the planning grid would have " + format_number(cols_d) + " x " +
                   format_number(rows_d) + " cells (more than " + format_number(kMaxNodes) +
                   ") at terrain.cell_m = " + format_number(info.cell_m) +
                   "; choose a coarser terrain.cell_m or a smaller corridor");
  }
  return {x0, y0, cell_km, static_cast<int>(cols_d), static_cast<int>(rows_d)};
}

// Every node in source pixel coordinates (P, L), one batched transform.
void trace_nodes(const PlanningGrid& g, const GeoFrame& frame, const detail::GdalTransform& to_src,
                 const Geotransform& inv, const std::string& path, std::vector<double>& P,
                 std::vector<double>& L) {
  P.resize(g.nodes());
  L.resize(g.nodes());
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * g.cols + c;
      frame.local_km_to_projected_m(g.x0_km + c * g.cell_km, g.y0_km + r * g.cell_km, P[i], L[i]);
    }
  }
  if (!to_src.transform(static_cast<int>(g.nodes()), P.data(), L.data())) {
    fail(path, "planning region cannot be projected into the raster's CRS");
  }
  for (std::size_t i = 0; i < g.nodes(); ++i) {
    const double e = P[i], n = L[i];
    P[i] = inv[0] + e * inv[1] + n * inv[2];
    L[i] = inv[3] + e * inv[4] + n * inv[5];
  }
}

// Pads, in pixels, that make each node's 3 x 3 neighbourhood box cover its whole footprint:
// (1) curvature: over a planning cell the map local -> pixel differs from the bilinear
// interpolant of its corner images by at most (|f_xx| + |f_yy|) cell^2 / 8; the second
// differences between neighbouring nodes measure f_xx cell^2 and f_yy cell^2, and the map is
// smooth at cell scale (its curvature is of order 1 / earth radius), so the sum of the largest
// second differences (8 times the bound) is safe. (2) track tolerance: a point within
// tolerance_m of the planned leg is at most tolerance_m * (|dp/dx| + |dp/dy|) pixels from it.
struct Pads {
  double p, l;
};

Pads footprint_pads(const PlanningGrid& g, const std::vector<double>& P,
                    const std::vector<double>& L, double cell_m, double tolerance_m) {
  double sd_p = 0.0, sd_l = 0.0, jp_x = 0.0, jp_y = 0.0, jl_x = 0.0, jl_y = 0.0;
  const int cols = g.cols, rows = g.rows;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      if (c + 1 < cols) {
        jp_x = std::max(jp_x, std::abs(P[i + 1] - P[i]) / cell_m);
        jl_x = std::max(jl_x, std::abs(L[i + 1] - L[i]) / cell_m);
      }
      if (r + 1 < rows) {
        jp_y = std::max(jp_y, std::abs(P[i + cols] - P[i]) / cell_m);
        jl_y = std::max(jl_y, std::abs(L[i + cols] - L[i]) / cell_m);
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
  return {2.0 * sd_p + 1.01 * tolerance_m * (jp_x + jp_y) + kRoundPx,
          2.0 * sd_l + 1.01 * tolerance_m * (jl_x + jl_y) + kRoundPx};
}

// Per node, its padded footprint's box in source centre coordinates (fx = p - 0.5: centre i at
// fx = i). A box needs the cells floor(fx0) .. floor(fx1) + 1 of the rows floor(fy0) ..
// floor(fy1) + 1 (fx lies between centres floor(fx) and that + 1), so every box spans at least
// two columns of two rows.
struct Box {
  double fx0, fx1, fy0, fy1;
  long col0() const { return static_cast<long>(std::floor(fx0)); }
  long col1() const { return static_cast<long>(std::floor(fx1)) + 1; }
  long row0() const { return static_cast<long>(std::floor(fy0)); }
  long row1() const { return static_cast<long>(std::floor(fy1)) + 1; }
};
// The bounding box of the cells all boxes need, in source pixels.
struct Window {
  int x0, y0, w, h;
};

// Node i's box, from the pixel coordinates of the nodes around it (computed when asked, so that
// no box is stored: a grid of 10^7 nodes would hold 320 MB of them).
class FootprintBoxes {
 public:
  FootprintBoxes(const PlanningGrid& g, const std::vector<double>& P, const std::vector<double>& L,
                 const Pads& pad)
      : g_(g), P_(P), L_(L), pad_(pad) {}
  std::size_t size() const { return g_.nodes(); }
  Box operator[](std::size_t i) const {
    const int r = static_cast<int>(i / static_cast<std::size_t>(g_.cols));
    const int c = static_cast<int>(i % static_cast<std::size_t>(g_.cols));
    double p_lo = std::numeric_limits<double>::infinity(), p_hi = -p_lo, l_lo = p_lo, l_hi = -p_lo;
    for (int rr = std::max(0, r - 1); rr <= std::min(g_.rows - 1, r + 1); ++rr) {
      for (int cc = std::max(0, c - 1); cc <= std::min(g_.cols - 1, c + 1); ++cc) {
        const std::size_t k = static_cast<std::size_t>(rr) * g_.cols + cc;
        p_lo = std::min(p_lo, P_[k]), p_hi = std::max(p_hi, P_[k]);
        l_lo = std::min(l_lo, L_[k]), l_hi = std::max(l_hi, L_[k]);
      }
    }
    return {p_lo - pad_.p - 0.5, p_hi + pad_.p - 0.5, l_lo - pad_.l - 0.5, l_hi + pad_.l - 0.5};
  }

 private:
  const PlanningGrid& g_;
  const std::vector<double>& P_;
  const std::vector<double>& L_;
  Pads pad_;
};

// The bounding window of the boxes, refused unless the raster holds it.
Window footprint_window(const FootprintBoxes& boxes, const GdalRaster& ds,
                        const GeoRasterOptions& options, const std::string& path) {
  long gi0 = std::numeric_limits<long>::max(), gj0 = gi0, gi1 = std::numeric_limits<long>::min(),
       gj1 = gi1;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box b = boxes[i];
    gi0 = std::min(gi0, b.col0()), gi1 = std::max(gi1, b.col1());
    gj0 = std::min(gj0, b.row0()), gj1 = std::max(gj1, b.row1());
  }
  const int src_cols = ds.cols(), src_rows = ds.rows();
  if (gi0 < 0 || gj0 < 0 || gi1 > src_cols - 1 || gj1 > src_rows - 1) {
    fail(path, "the planning region (the S-T corridor with its margins and the " +
                   format_number(options.track_tolerance_m) +
                   " m track tolerance) is not inside the raster: it needs source pixels " +
                   std::to_string(gi0) + ".." + std::to_string(gi1) + " x " + std::to_string(gj0) +
                   ".." + std::to_string(gj1) + " of 0.." + std::to_string(src_cols - 1) +
                   " x 0.." + std::to_string(src_rows - 1));
  }
  return {static_cast<int>(gi0), static_cast<int>(gj0), static_cast<int>(gi1 - gi0) + 1,
          static_cast<int>(gj1 - gj0) + 1};
}

// The cells the boxes need, row by row: per row of the window, from the least to the greatest
// column any box needs there. Two rows in a row always share at least two columns (a bilinear
// support spans two columns of two rows; every box gives its rows that, and a pair of rows no one
// box spans is widened to the union of the two), so SourceRaster::sample finds a support in any
// pair.
SourceCells cells_of_boxes(const FootprintBoxes& boxes, const Window& w) {
  SourceCells out;
  out.y0 = w.y0;
  const auto rows = static_cast<std::size_t>(w.h);
  out.col_lo.assign(rows, std::numeric_limits<int>::max());
  out.col_hi.assign(rows, std::numeric_limits<int>::min());
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const Box b = boxes[k];
    const auto c0 = static_cast<int>(b.col0()), c1 = static_cast<int>(b.col1()) + 1;
    for (long r = b.row0(); r <= b.row1(); ++r) {
      const auto i = static_cast<std::size_t>(r - w.y0);
      out.col_lo[i] = std::min(out.col_lo[i], c0);
      out.col_hi[i] = std::max(out.col_hi[i], c1);
    }
  }
  for (std::size_t i = 0; i + 1 < rows; ++i) {
    const int lo = std::max(out.col_lo[i], out.col_lo[i + 1]);
    const int hi = std::min(out.col_hi[i], out.col_hi[i + 1]);
    if (hi - lo >= 2) continue;
    out.col_lo[i] = out.col_lo[i + 1] = std::min(out.col_lo[i], out.col_lo[i + 1]);
    out.col_hi[i] = out.col_hi[i + 1] = std::max(out.col_hi[i], out.col_hi[i + 1]);
  }
  out.row_start.resize(rows);
  std::size_t n = 0;
  for (std::size_t i = 0; i < rows; ++i) {
    // Every row of the window lies in some box (the boxes of neighbouring nodes overlap).
    if (out.col_lo[i] >= out.col_hi[i]) {
      throw std::logic_error("source row " + std::to_string(w.y0 + static_cast<long>(i)) +
                             " lies in no footprint box");
    }
    out.row_start[i] = n;
    n += static_cast<std::size_t>(out.col_hi[i] - out.col_lo[i]);
  }
  return out;
}

[[noreturn]] void cell_not_read(long col, long row) {
  throw std::logic_error("source cell (column " + std::to_string(col) + ", row " +
                         std::to_string(row) + ") is needed but was not read");
}

// The index of a cell the construction guarantees was read (a footprint box's, or a neighbour
// in the band); a miss is a defect of this file, never a height to guess.
inline std::size_t read_index(const SourceCells& cells, long col, long row) {
  const std::size_t k = cells.index(col, row);
  if (k == SourceCells::npos) cell_not_read(col, row);
  return k;
}

// The source cells' voids: 4-connected groups of no-data cells, labelled in scan order
// (deterministic). Per void, its size, its pixel box, the highest valid cell 8-bordering it (its
// rim) and whether it borders a cell of the raster that was not read (then part of its rim may
// lie outside what was read).
struct VoidLabels {
  std::vector<std::int32_t> void_id;  // per cell read, -1 for a valid cell
  std::vector<VoidInfo> voids;
};

VoidLabels label_voids(const std::vector<double>& z, const SourceCells& cells,
                       const std::vector<std::uint8_t>& valid, int raster_cols, int raster_rows) {
  VoidLabels out;
  out.void_id.assign(z.size(), -1);
  std::vector<std::pair<int, int>> stack;  // (column, row) of the raster
  for (int r0 = 0; r0 < cells.rows(); ++r0) {
    const auto ur = static_cast<std::size_t>(r0);
    for (int c0 = cells.col_lo[ur]; c0 < cells.col_hi[ur]; ++c0) {
      const std::size_t seed =
          cells.row_start[ur] + static_cast<std::size_t>(c0 - cells.col_lo[ur]);
      if (valid[seed] || out.void_id[seed] >= 0) continue;
      const auto id = static_cast<std::int32_t>(out.voids.size());
      VoidInfo v;
      v.rim_max_m = -std::numeric_limits<double>::infinity();
      v.col_min = v.row_min = std::numeric_limits<int>::max();
      v.col_max = v.row_max = std::numeric_limits<int>::min();
      out.void_id[seed] = id;
      stack.assign(1, {c0, cells.y0 + r0});
      while (!stack.empty()) {
        const auto [c, r] = stack.back();
        stack.pop_back();
        ++v.cells;
        v.col_min = std::min(v.col_min, c), v.col_max = std::max(v.col_max, c);
        v.row_min = std::min(v.row_min, r), v.row_max = std::max(v.row_max, r);
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int nc = c + dc, nr = r + dr;
            if ((dc == 0 && dr == 0) || nc < 0 || nc >= raster_cols || nr < 0 || nr >= raster_rows)
              continue;
            const std::size_t j = cells.index(nc, nr);
            if (j == SourceCells::npos) {
              v.rim_complete = false;  // a neighbour of the raster that was not read
            } else if (valid[j]) {
              v.rim_max_m = std::max(v.rim_max_m, z[j]);
            } else if ((dc == 0 || dr == 0) && out.void_id[j] < 0) {
              out.void_id[j] = id;
              stack.emplace_back(nc, nr);
            }
          }
        }
      }
      if (!std::isfinite(v.rim_max_m)) v.rim_max_m = std::numeric_limits<double>::quiet_NaN();
      out.voids.push_back(v);
    }
  }
  return out;
}

// The user's statement applied to each void: its ground is at most void_ground_max_m, or at most
// void_rim_allowance_m above its rim when the whole rim was read; else unknown.
void bound_voids(std::vector<VoidInfo>& voids, const GeoRasterOptions& options) {
  for (VoidInfo& v : voids) {
    if (options.void_ground_max_m) {
      v.ground_max_m = *options.void_ground_max_m;
    } else if (options.void_rim_allowance_m && v.rim_complete && std::isfinite(v.rim_max_m)) {
      v.ground_max_m = v.rim_max_m + *options.void_rim_allowance_m;
    }
  }
}

// A void's cells take its stated bound; cells of unknown ground take the highest valid height
// read as a placeholder (no planning node over them is passable and the evaluator refuses a leg
// whose samples touch them, so the value is never trusted as ground).
void fill_voids(std::vector<double>& z, const VoidLabels& labels, double placeholder_m) {
  for (std::size_t i = 0; i < z.size(); ++i) {
    const std::int32_t id = labels.void_id[i];
    if (id < 0) continue;
    const VoidInfo& v = labels.voids[static_cast<std::size_t>(id)];
    z[i] = v.ground_max_m ? *v.ground_max_m : placeholder_m;
  }
}

// The lon/lat box of each void's cell centres (a description for messages; corners only).
void locate_voids(std::vector<VoidInfo>& voids, const detail::GdalBackend& gdal, const GdalCrs& crs,
                  const Geotransform& gt, double cell_area_m2) {
  if (voids.empty()) return;
  const CrsPtr wgs84 = gdal.wgs84();
  const auto to_wgs = gdal.transformation(crs, *wgs84, kNoWrap);
  for (VoidInfo& v : voids) {
    v.area_m2 = static_cast<double>(v.cells) * cell_area_m2;
    double xs[4], ys[4];
    const double ps[2] = {v.col_min + 0.5, v.col_max + 0.5},
                 ls[2] = {v.row_min + 0.5, v.row_max + 0.5};
    for (int k = 0; k < 4; ++k) {
      const double p = ps[k & 1], l = ls[k >> 1];
      xs[k] = gt[0] + p * gt[1] + l * gt[2];
      ys[k] = gt[3] + p * gt[4] + l * gt[5];
    }
    if (!to_wgs || !to_wgs->transform(4, xs, ys)) continue;
    v.lon_min_deg = std::min({xs[0], xs[1], xs[2], xs[3]});
    v.lon_max_deg = std::max({xs[0], xs[1], xs[2], xs[3]});
    v.lat_min_deg = std::min({ys[0], ys[1], ys[2], ys[3]});
    v.lat_max_deg = std::max({ys[0], ys[1], ys[2], ys[3]});
  }
}

// The source cells' heights (metres, as GDAL defines them: terrain/detail/band_heights.hpp) with
// their voids labelled and bounded by the user's statement.
struct SourceWindow {
  SourceCells cells;
  std::vector<double> z;
  VoidLabels labels;
};

// Rows per read: the cells of a chunk's bounding box (its buffer) stay within kChunkCells, and a
// chunk is at most kChunkRows high (a few GeoTIFF blocks, so a block is decoded about once).
constexpr std::size_t kChunkCells = std::size_t{1} << 22;
constexpr int kChunkRows = 256;

// A chunk of rows r0 .. r1 - 1 (of the cells read) and its bounding columns.
struct Chunk {
  int r0, r1, c0, c1;
  std::size_t cells() const { return static_cast<std::size_t>(r1 - r0) * (c1 - c0); }
};

std::vector<Chunk> read_chunks(const SourceCells& cells) {
  std::vector<Chunk> out;
  for (int r = 0; r < cells.rows();) {
    const auto ur = static_cast<std::size_t>(r);
    Chunk ch{r, r + 1, cells.col_lo[ur], cells.col_hi[ur]};
    while (ch.r1 < cells.rows() && ch.r1 - ch.r0 < kChunkRows) {
      const auto u = static_cast<std::size_t>(ch.r1);
      const int c0 = std::min(ch.c0, cells.col_lo[u]), c1 = std::max(ch.c1, cells.col_hi[u]);
      if (static_cast<std::size_t>(ch.r1 + 1 - ch.r0) * (c1 - c0) > kChunkCells) break;
      ch.c0 = c0, ch.c1 = c1, ++ch.r1;
    }
    out.push_back(ch);
    r = ch.r1;
  }
  return out;
}

// The largest chunk buffer a read holds (cells), for the memory estimate.
std::size_t largest_chunk(const std::vector<Chunk>& chunks) {
  std::size_t most = 0;
  for (const Chunk& ch : chunks) most = std::max(most, ch.cells());
  return most;
}

SourceWindow read_window(const GdalRaster& ds, SourceCells cells, const std::vector<Chunk>& chunks,
                         const GeoRasterOptions& options, const detail::GdalErrorScope& errors,
                         const std::string& path, GeoRasterInfo& info) {
  SourceWindow out{std::move(cells), {}, {}};
  const SourceCells& sc = out.cells;
  out.z.resize(sc.count());
  std::vector<std::uint8_t> valid(sc.count());
  long invalid = 0, first_bad_col = -1, first_bad_row = -1;
  for (const Chunk& ch : chunks) {
    const detail::BandWindow band = detail::read_band_window(
        ds, ch.c0, sc.y0 + ch.r0, ch.c1 - ch.c0, ch.r1 - ch.r0, errors, path);
    for (int r = ch.r0; r < ch.r1; ++r) {
      const auto ur = static_cast<std::size_t>(r);
      const std::size_t from = static_cast<std::size_t>(r - ch.r0) * (ch.c1 - ch.c0) +
                               static_cast<std::size_t>(sc.col_lo[ur] - ch.c0);
      const std::size_t width = sc.row_width(r);
      std::copy_n(band.z_m.begin() + static_cast<std::ptrdiff_t>(from), width,
                  out.z.begin() + static_cast<std::ptrdiff_t>(sc.row_start[ur]));
      std::copy_n(band.valid.begin() + static_cast<std::ptrdiff_t>(from), width,
                  valid.begin() + static_cast<std::ptrdiff_t>(sc.row_start[ur]));
      for (std::size_t k = 0; k < width; ++k) {
        if (band.valid[from + k] != 0) continue;
        if (invalid++ == 0) {
          first_bad_col = sc.col_lo[ur] + static_cast<long>(k), first_bad_row = sc.y0 + r;
        }
      }
    }
  }
  info.nodata_filled = invalid;
  if (invalid == static_cast<long>(out.z.size())) {
    fail(path, "every cell of the planning region is no-data");
  }
  if (invalid > 0 && options.nodata == NodataPolicy::error) {
    fail(path, "no-data value at cell (column " + std::to_string(first_bad_col) + ", row " +
                   std::to_string(first_bad_row) +
                   ") inside the planning region, which terrain.nodata \"error\" refuses; "
                   "without it, legs over voids are infeasible unless "
                   "terrain.void_ground_max_m or terrain.void_rim_allowance_m states an upper "
                   "bound of their ground");
  }
  out.labels = label_voids(out.z, sc, valid, ds.cols(), ds.rows());
  bound_voids(out.labels.voids, options);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < out.z.size(); ++i) {
    if (valid[i] != 0) top = std::max(top, out.z[i]);
  }
  fill_voids(out.z, out.labels, top);
  info.nodata_voids = static_cast<long>(out.labels.voids.size());
  for (const VoidInfo& v : out.labels.voids) {
    info.largest_void_cells = std::max(info.largest_void_cells, v.cells);
    if (!v.ground_max_m) ++info.unknown_voids;
  }
  return out;
}

// The extremes of the source's bilinear surface over a box, exactly: per source cell the box
// meets, the bilinear form is linear in each pixel axis separately, so its maximum and minimum
// over the clipped rectangle lie at its four corners. over_unknown: a cell of the box has a corner
// in a void of unknown ground; over_void: in any void (whose ground has no lower bound).
struct BoxExtremes {
  double top = -std::numeric_limits<double>::infinity();
  double bottom = std::numeric_limits<double>::infinity();
  bool over_unknown = false;
  bool over_void = false;
};

BoxExtremes box_extremes(const SourceWindow& src, const Box& b) {
  const SourceCells& sc = src.cells;
  const std::vector<double>& z = src.z;
  const std::vector<std::int32_t>& void_id = src.labels.void_id;
  auto unknown = [&](std::size_t q) {
    return void_id[q] >= 0 && !src.labels.voids[static_cast<std::size_t>(void_id[q])].ground_max_m;
  };
  BoxExtremes out;
  const long c0 = b.col0(), r0 = b.row0(), c1 = b.col1() - 1, r1 = b.row1() - 1;
  for (long j = r0; j <= r1; ++j) {
    const double ty0 = std::max(b.fy0, static_cast<double>(j)) - j;
    const double ty1 = std::min(b.fy1, j + 1.0) - j;
    // The cells' corners: columns c0 .. c1 + 1 of rows j and j + 1, all read (cells_of_boxes);
    // a row's cells are contiguous, so its two ends were read and so was all between.
    const std::size_t top0 = read_index(sc, c0, j), bottom0 = read_index(sc, c0, j + 1);
    read_index(sc, c1 + 1, j);
    read_index(sc, c1 + 1, j + 1);
    for (long k = c0; k <= c1; ++k) {
      const double tx0 = std::max(b.fx0, static_cast<double>(k)) - k;
      const double tx1 = std::min(b.fx1, k + 1.0) - k;
      const std::size_t q0 = top0 + static_cast<std::size_t>(k - c0);
      const std::size_t q1 = bottom0 + static_cast<std::size_t>(k - c0);
      const double z00 = z[q0], z10 = z[q0 + 1], z01 = z[q1], z11 = z[q1 + 1];
      auto at = [&](double tx, double ty) {
        return z00 + (z10 - z00) * tx + (z01 - z00) * ty + (z11 - z10 - z01 + z00) * tx * ty;
      };
      const double v[4] = {at(tx0, ty0), at(tx1, ty0), at(tx0, ty1), at(tx1, ty1)};
      out.top = std::max({out.top, v[0], v[1], v[2], v[3]});
      out.bottom = std::min({out.bottom, v[0], v[1], v[2], v[3]});
      out.over_unknown =
          out.over_unknown || unknown(q0) || unknown(q0 + 1) || unknown(q1) || unknown(q1 + 1);
      out.over_void = out.over_void || void_id[q0] >= 0 || void_id[q0 + 1] >= 0 ||
                      void_id[q1] >= 0 || void_id[q1 + 1] >= 0;
    }
  }
  return out;
}

// The source's bilinear height at source pixel coordinates (p, l) of a node, metres (inside its
// own box, so read).
double source_at(const SourceWindow& src, double p, double l) {
  const double fx = p - 0.5, fy = l - 0.5;
  const auto c = static_cast<long>(std::floor(fx)), r = static_cast<long>(std::floor(fy));
  const std::size_t q0 = read_index(src.cells, c, r), q1 = read_index(src.cells, c, r + 1);
  read_index(src.cells, c + 1, r + 1);
  const double* z0 = &src.z[q0];
  const double* z1 = &src.z[q1];
  const double tx = fx - c, ty = fy - r;
  const double a = z0[0] + (z0[1] - z0[0]) * tx, d = z1[0] + (z1[1] - z1[0]) * tx;
  return a + (d - a) * ty;
}

// The upper envelope (km): each node takes the maximum of the source over its box; with
// void_wall_m, a box whose cells touch a void of unknown ground raises the node to the wall.
// Records what the guarantee costs (the raise over the source under the node itself). With
// floor_out, also the lower envelope (the minimum over the box), negated: a node whose box touches
// any void gets kNoFloorKm below every altitude, since a void's ground has no lower bound.
constexpr double kNoFloorKm = -10.0;

std::vector<double> upper_envelope(const FootprintBoxes& boxes, const std::vector<double>& P,
                                   const std::vector<double>& L, const SourceWindow& src,
                                   const GeoRasterOptions& options, GeoRasterInfo& info,
                                   std::vector<double>* floor_out) {
  std::vector<double> z(boxes.size());
  if (floor_out != nullptr) floor_out->resize(boxes.size());
  constexpr double to_km = 1e-3;
  double raise_sum = 0.0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const BoxExtremes x = box_extremes(src, boxes[i]);
    const double raise_m = x.top - source_at(src, P[i], L[i]);
    info.envelope_raise_max_m = std::max(info.envelope_raise_max_m, raise_m);
    raise_sum += raise_m;
    if (x.over_unknown && options.void_wall_m) {
      z[i] = *options.void_wall_m * 1e-3;
      ++info.walled_nodes;
    } else {
      z[i] = x.top * to_km;
    }
    if (floor_out != nullptr) (*floor_out)[i] = -(x.over_void ? kNoFloorKm : x.bottom * to_km);
  }
  info.envelope_raise_mean_m = raise_sum / static_cast<double>(boxes.size());
  return z;
}

}  // namespace

std::string VoidInfo::describe(int id) const {
  if (unread) {
    return "source cells that were not read (outside the band of the raster under the planning "
           "region), whose ground is unknown";
  }
  auto deg = [](double d) { return format_number(std::round(d * 1e5) / 1e5); };
  std::string out = "no-data void " + std::to_string(id) + " (" + std::to_string(cells) +
                    " cells, ~" + format_fixed(area_m2, 0) + " m^2; source columns " +
                    std::to_string(col_min) + ".." + std::to_string(col_max) + ", rows " +
                    std::to_string(row_min) + ".." + std::to_string(row_max) + "; lon " +
                    deg(lon_min_deg) + " .. " + deg(lon_max_deg) + ", lat " + deg(lat_min_deg) +
                    " .. " + deg(lat_max_deg) + ")";
  return out;
}

GeoRaster load_geo_raster(const std::string& path, const GeoFrame& frame, const Extent& region,
                          const GeoRasterOptions& options) {
  return load_geo_raster(std::vector<std::string>{path}, frame, region, options);
}

GeoRaster load_geo_raster(const std::vector<std::string>& paths, const GeoFrame& frame,
                          const Extent& region, const GeoRasterOptions& options) {
  GeoRasterInfo info;
  const OpenRaster r = open_geo_raster(paths, options, info);
  const std::string& path = r.name;
  const double cell_area_m2 = source_cell_size(*r.crs, r.gt, frame, info);
  const PlanningGrid grid = planning_grid(region, options, path, info);
  std::unique_ptr<detail::GdalTransform> to_src =
      r.gdal->transformation(frame.projected_crs(), *r.crs, wrap_longitude(r));
  if (!to_src) fail(path, "PROJ cannot transform the local frame into the raster's CRS");
  Geotransform inv;
  if (!r.gdal->invert_geotransform(r.gt, inv)) fail(path, "raster geotransform is not invertible");

  std::vector<double> P, L;
  trace_nodes(grid, frame, *to_src, inv, path, P, L);
  const Pads pads = footprint_pads(grid, P, L, info.cell_m, options.track_tolerance_m);
  const FootprintBoxes boxes(grid, P, L, pads);
  const Window window = footprint_window(boxes, *r.ds, options, path);
  SourceCells cells = cells_of_boxes(boxes, window);
  check_cells_in_tiles(r, cells);
  info.source_box_cells = static_cast<long long>(window.w) * window.h;
  info.source_cells_read = static_cast<long long>(cells.count());
  const double read_cells = static_cast<double>(cells.count());
  const std::vector<Chunk> chunks = read_chunks(cells);
  // Known only now that the nodes are traced; counted with the grid, which is still held.
  check_memory(MemoryEstimate{}
                   .add(static_cast<double>(grid.nodes()), kGeoGridBytesPerNode)
                   .add(read_cells, kGeoWindowBytesPerCell)
                   .add(static_cast<double>(largest_chunk(chunks)), kGeoChunkBytesPerCell)
                   .add(static_cast<double>(cells.rows()), 2 * sizeof(int) + sizeof(std::size_t)),
               options.max_memory_bytes,
               "source cells of " +
                   (r.tiles.empty() ? path
                                    : "the mosaic of " + std::to_string(r.tiles.size()) +
                                          " tiles (terrain.path)") +
                   " (" + format_number(read_cells) + " cells in " + std::to_string(cells.rows()) +
                   " rows under the corridor, " + format_number(kGeoWindowBytesPerCell) +
                   " B a cell) with the planning grid (" + std::to_string(grid.cols) + " x " +
                   std::to_string(grid.rows) + " nodes)",
               kGeoSizeKeys);
  SourceWindow src = read_window(*r.ds, std::move(cells), chunks, options, *r.errors, path, info);
  std::vector<double> floor;
  std::vector<double> z =
      upper_envelope(boxes, P, L, src, options, info, options.lower_envelope ? &floor : nullptr);
  locate_voids(src.labels.voids, *r.gdal, *r.crs, r.gt, cell_area_m2);

  for (double& v : src.z) v *= 1e-3;
  std::shared_ptr<const RasterTerrain> negated_floor;
  if (options.lower_envelope) {
    negated_floor = std::make_shared<RasterTerrain>(grid.cols, grid.rows, grid.x0_km, grid.y0_km,
                                                    grid.cell_km, grid.cell_km, std::move(floor),
                                                    path + " (lower envelope, negated)");
  }
  return {RasterTerrain(grid.cols, grid.rows, grid.x0_km, grid.y0_km, grid.cell_km, grid.cell_km,
                        std::move(z), path),
          std::make_shared<SourceRaster>(frame, std::move(to_src), inv.data(), std::move(src.cells),
                                         std::move(src.z), std::move(src.labels.void_id),
                                         std::move(src.labels.voids), cell_area_m2, path),
          std::move(info), std::move(negated_floor)};
}

}  // namespace uavplan
