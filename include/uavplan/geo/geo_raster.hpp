// Any geo-referenced raster GDAL reads (GeoTIFF, SRTM .hgt, also zipped through /vsizip/, DTED,
// ESRI ASCII grid, ...) brought into a GeoFrame. The part of the source that covers the planning
// region is read and its no-data cells are refused, walled off as unknown ground or bounded by the
// user's statement (GeoRasterOptions). Two things
// come out: the planning grid, a RasterTerrain in the local frame whose every node is an upper
// bound of the source surface over the planning cells around it (so its bilinear surface lies on
// or above the source everywhere: docs/real-terrain.md proves it), and a SourceRaster, the source
// itself read the standard way (bilinear between cell centres in the raster's own CRS), which the
// evaluator samples to report the clearance over the user's DEM.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace uavplan {

namespace detail {
class GdalTransform;  // src/terrain/detail/gdal_backend.hpp
}  // namespace detail

// What a no-data cell of the planning region means. error: the region must have none (the first
// is refused, naming it); unknown (the default): voids are unknown ground, so no planning node
// whose footprint touches one is passable and the evaluator refuses a leg over one, unless the
// user states an upper bound of the ground there (GeoRasterOptions::void_ground_max_m or
// void_rim_allowance_m). No fill of a void is a statement about its ground, so there is none.
enum class NodataPolicy { error, unknown };
const char* to_string(NodataPolicy policy);

struct GeoRasterOptions {
  NodataPolicy nodata = NodataPolicy::unknown;
  // The user's statement about the ground in every void (at most one of the two): it is at most
  // this height (metres, the raster's vertical datum), or at most this far above the void's
  // highest valid rim cell (metres; a void whose rim runs outside the region read stays unknown).
  std::optional<double> void_ground_max_m;
  std::optional<double> void_rim_allowance_m;
  // Step of the planning grid (metres); unset: a quarter of the source cell, not below 5 m (nor
  // the source cell when that is finer).
  std::optional<double> cell_m;
  // The planning grid bounds the source over every track within this lateral distance (metres)
  // of the planned straight leg in the local frame (geodesic vs projected line, autopilot
  // cross-track error).
  double track_tolerance_m = 2.0;
  // Set: planning nodes whose footprint touches a void of unknown ground are raised to this
  // height (metres, above the airspace), so that no edge over unknown ground is feasible.
  std::optional<double> void_wall_m;
  // Also build the lower envelope of the source (what a ceiling above ground is judged against).
  bool lower_envelope = false;
  // CRS for a raster whose file has none (terrain.crs): any string OGR's SetFromUserInput reads
  // without file or network access (EPSG:32613, WKT, a PROJ string). Empty: none given. A file
  // that declares a different CRS is refused (InputError naming terrain.crs).
  std::string crs;
  bool allow_remote = false;  // terrain.allow_remote: let GDAL open URLs etc. (raster_source.hpp)
  // The planning grid (kGeoGridBytesPerNode) is checked against this limit before it is
  // allocated, and the source window (kGeoWindowBytesPerCell) with it before it is read (0 = the
  // default, core/budget.hpp).
  std::uint64_t max_memory_bytes = 0;
};

// Bytes a planning-grid node takes while the grid is built: its source pixel coordinates (16),
// its height (8) and its lower-envelope height (8, counted whether asked for or not). Its
// footprint box is computed when needed, not stored.
constexpr double kGeoGridBytesPerNode = 32.0;
// Bytes a source cell read takes while it is read and filled: heights (8), void labels (4), the
// valid mask and its copy (2), the no-data fill's queue or stack (8) and GDAL's decoded block of
// it (8, a Float64 band at most). The rows are read a chunk at a time (SourceCells' bounding box
// of the chunk), whose buffer is counted apart (kGeoChunkBytesPerCell).
constexpr double kGeoWindowBytesPerCell = 30.0;
// A chunk's buffer: the heights as doubles (8) and GDAL's mask bytes (1).
constexpr double kGeoChunkBytesPerCell = 9.0;

struct GeoRasterInfo {
  std::string opened_path;         // what GDAL opened (a .zip becomes /vsizip/...)
  std::string driver;              // GDAL driver short name
  std::string source_crs;          // the source's CRS as a PROJ string
  bool crs_assumed = false;        // no CRS in the file; lon/lat WGS 84 assumed (ASCII grid rule)
  bool crs_from_scenario = false;  // no CRS in the file; terrain.crs used
  double source_cell_m = 0.0;
  double cell_m = 0.0;     // the planning grid's step
  long nodata_filled = 0;  // no-data cells of the source cells read (by value or GDAL's mask)
  // The source cells read (SourceCells: per row, the columns the planning grid's footprints need)
  // and the cells of their bounding box, which a corridor across the raster's axes mostly leaves
  // out.
  long long source_cells_read = 0;
  long long source_box_cells = 0;
  long nodata_voids = 0;  // connected voids among them
  long largest_void_cells = 0;
  long unknown_voids = 0;  // voids whose ground no statement bounds (walled)
  double track_tolerance_m = 0.0;
  // How far the planning grid's nodes lie above the source surface at the same point (metres):
  // the price of the guarantee, largest and mean.
  double envelope_raise_max_m = 0.0;
  double envelope_raise_mean_m = 0.0;
  long walled_nodes = 0;  // nodes raised to void_wall_m
};

// A void: a 4-connected group of no-data cells of the source window.
struct VoidInfo {
  long cells = 0;
  double area_m2 = 0.0;
  int col_min = 0, col_max = 0, row_min = 0, row_max = 0;  // source pixels of the full raster
  // Lon/lat (WGS 84) box of its cells' centres.
  double lon_min_deg = 0.0, lon_max_deg = 0.0, lat_min_deg = 0.0, lat_max_deg = 0.0;
  double rim_max_m = 0.0;    // highest valid cell 8-bordering it (NaN: none in the window)
  bool rim_complete = true;  // false: the void reaches the edge of the window read
  std::optional<double> ground_max_m;  // the stated upper bound of its ground; unset: unknown
  // Not a void of the file: the source cells that were not read (outside the planning region's
  // band, SourceCells). Their ground is unknown, so a leg over them is refused (fail closed).
  bool unread = false;
  // "no-data void 3 (12 cells, ~97200 m^2; source columns 10..13, rows 4..6; lon ... lat ...)"
  std::string describe(int id) const;
};

// The source cells read, in pixels of the full raster: rows y0 .. y0 + rows() - 1, and in row
// y0 + r the columns col_lo[r] .. col_hi[r] - 1, stored row after row (row_start[r] is the index
// of the row's first cell). The planning grid's footprints decide them, so a corridor that
// crosses the raster's axes reads a band of cells along it, not its bounding box.
struct SourceCells {
  int y0 = 0;
  std::vector<int> col_lo, col_hi;
  std::vector<std::size_t> row_start;
  int rows() const { return static_cast<int>(col_lo.size()); }
  std::size_t count() const { return rows() == 0 ? 0 : row_start.back() + row_width(rows() - 1); }
  std::size_t row_width(int r) const {
    return static_cast<std::size_t>(col_hi[static_cast<std::size_t>(r)] -
                                    col_lo[static_cast<std::size_t>(r)]);
  }
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  // Index of full-raster cell (col, row) in the stored arrays; npos when it was not read.
  std::size_t index(long col, long row) const {
    const long r = row - y0;
    if (r < 0 || r >= rows()) return npos;
    const auto ur = static_cast<std::size_t>(r);
    if (col < col_lo[ur] || col >= col_hi[ur]) return npos;
    return row_start[ur] + static_cast<std::size_t>(col - col_lo[ur]);
  }
};

// The source raster's cells read, sampled as GDAL-based tools read it: bilinear between cell
// centres in the raster's own CRS (pixel coordinate p lies between centres floor(p - 0.5) and one
// more). Local km -> projected (GeoFrame) -> raster CRS (PROJ, batched) -> pixel. Heights in km.
// Thread-safe: the PROJ transform is serialised.
class SourceRaster {
 public:
  // heights_km and void_id hold one value per cell of `cells`.
  SourceRaster(const GeoFrame& frame, std::unique_ptr<detail::GdalTransform> to_source,
               const double inv_geotransform[6], SourceCells cells, std::vector<double> heights_km,
               std::vector<std::int32_t> void_id, std::vector<VoidInfo> voids, double cell_area_m2,
               std::string source);
  ~SourceRaster();
  SourceRaster(const SourceRaster&) = delete;
  SourceRaster& operator=(const SourceRaster&) = delete;

  // Heights under n local points (a void's cells hold its stated bound, or a placeholder when its
  // ground is unknown); void_out (optional) gets, per point, the id of a void among the four
  // cells of its bilinear support (one of unknown ground first, else the largest), -1 when all
  // four are valid. A point whose support was not read (outside the planning region) gets the
  // height of the nearest cells read and the id of a void of unknown ground (VoidInfo::unread).
  void sample(int n, const double* x_km, const double* y_km, double* z_km,
              std::int32_t* void_out = nullptr) const;
  double height_km(double x_km, double y_km) const;
  // Source pixel coordinates (of the full raster) of n local points.
  void to_pixel(int n, const double* x_km, const double* y_km, double* p, double* l) const;

  long void_cells(std::int32_t id) const { return void_info(id).cells; }
  const VoidInfo& void_info(std::int32_t id) const { return voids_[static_cast<std::size_t>(id)]; }
  bool void_unknown(std::int32_t id) const { return !void_info(id).ground_max_m.has_value(); }
  double cell_area_m2() const { return cell_area_m2_; }
  bool has_voids() const { return unread_id_ > 0; }  // voids of the file among the cells read
  const std::string& source() const { return source_; }

 private:
  double cos_, sin_;  // the frame's rotation (GeoFrame::local_km_to_projected_m)
  std::unique_ptr<detail::GdalTransform> to_source_;
  mutable std::mutex mutex_;
  double inv_[6];
  SourceCells cells_;
  std::vector<double> z_km_;  // per cell read; voids as sample() says
  std::vector<std::int32_t> void_id_;
  std::vector<VoidInfo> voids_;  // the file's voids, then the unread cells' (unread_id_)
  std::int32_t unread_id_;
  double cell_area_m2_;
  std::string source_;
};

struct GeoRaster {
  RasterTerrain planning;  // the upper-envelope grid the model plans on
  std::shared_ptr<const SourceRaster> source;
  GeoRasterInfo info;
  // With GeoRasterOptions::lower_envelope: the grid whose every node is the negated minimum of
  // the source over the same footprint (so -surface <= source everywhere, by the envelope's proof
  // with min for max); nodes whose footprint touches a void stand 10 km below every altitude
  // (a void's ground has no lower bound). Negated so that "z - floor <= ceiling" is a clearance
  // check of -z over it (model/certified.hpp works unchanged).
  std::shared_ptr<const RasterTerrain> negated_floor;
};

// region_km: the rectangle of the local frame to cover (cell centres at least span it).
// Throws InputError (field "terrain.path", value = the file) for a missing file, a file that is
// not a raster, a raster without CRS or with a height unit other than metres or feet, a region
// the raster does not cover, or a no-data cell under NodataPolicy::error (naming the cell).
// Heights are band 1's as GDAL defines them: offset and scale applied, feet converted to metres,
// GDAL's mask (per-dataset, per-band, alpha or no-data value) taken as no-data.
// A named lon/lat point (WGS 84) the raster must cover, e.g. the start of a mission.
struct GeoPoint {
  std::string name;  // the scenario key it comes from: "start", "target"
  double lon_deg = 0.0;
  double lat_deg = 0.0;
};

// Throws InputError (field = the point's name, value = its lon/lat) for the first point outside
// the rectangle of the raster's cell centres (where bilinear heights exist), saying beyond which
// edge and by how many metres; also every error of opening the raster and finding its CRS that
// load_geo_raster would give. Cheap: reads the raster's header only.
void check_points_on_raster(const std::string& path, const GeoRasterOptions& options,
                            const std::vector<GeoPoint>& points);

GeoRaster load_geo_raster(const std::string& path, const GeoFrame& frame, const Extent& region_km,
                          const GeoRasterOptions& options);

// The same over tiles (terrain.path as a list; one entry is the single path above): GDAL mosaics
// them (an in-memory VRT over the tiles' open bands) once each tile has passed every rule of a
// single raster, each error naming "terrain.path[i]", and the rules of a mosaic that GDAL would
// otherwise break without an error: every tile in the CRS of tile 0, north-up, on tile 0's grid
// (the same cell size, origins a whole number of cells apart), with tile 0's band type, unit,
// offset and scale, a no-data value on every tile or on none, and no alpha or per-band mask. Where
// tiles overlap the later one is read; a planning region that reaches a gap between tiles is
// refused. docs/real-terrain.md, "Tiles".
void check_points_on_raster(const std::vector<std::string>& paths, const GeoRasterOptions& options,
                            const std::vector<GeoPoint>& points);
GeoRaster load_geo_raster(const std::vector<std::string>& paths, const GeoFrame& frame,
                          const Extent& region_km, const GeoRasterOptions& options);
// How messages name the tiles: the path itself for one, "[a, b, ...]" for several.
std::string raster_list_name(const std::vector<std::string>& paths);

}  // namespace uavplan
