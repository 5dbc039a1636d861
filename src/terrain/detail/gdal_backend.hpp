// The library's one door to GDAL/OGR/OSR/CPL. Every raster read, coordinate transformation and
// OGR vector file of uavplan goes through this interface, written in plain C++ types, so that no
// object of the library includes a GDAL header or links libgdal. Its implementation is the
// separate module libuavplan_gdal.so (src/terrain/gdal_module/), which links GDAL and is opened
// with dlopen the first time gdal_backend() is called: a program that plans without a raster, a
// CRS or a geo export never loads GDAL's ~116 shared libraries (docs/performance.md,
// "Start-up"; docs/real-terrain.md, "Where GDAL is loaded").
//
// The objects handed out are owned by the caller and deleted through their virtual destructors;
// the module is never closed, so their code stays mapped. Nothing here throws on GDAL's behalf:
// failures come back as null pointers, false or a message, and the library turns them into
// InputError / IoError with the field and rule it knows.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace uavplan::detail {

// Bumped whenever a class below changes; the loader refuses a module built with another value
// (a stale build tree or install), so a mismatched vtable is never called.
inline constexpr int kGdalBackendAbi = 5;
// The module's one exported symbol: extern "C" const GdalBackend* uavplan_gdal_backend(int abi),
// null when abi differs from the module's kGdalBackendAbi.
inline constexpr const char* kGdalModuleEntry = "uavplan_gdal_backend";

// GDAL's own messages for the duration of one sequence of calls on the calling thread (a handler
// pushed with CPLPushErrorHandlerEx, popped on destruction: a host program's handler is never
// replaced, other threads are not affected). Lets an error say why GDAL refused a file.
class GdalErrorScope {
 public:
  virtual ~GdalErrorScope() = default;
  // Whether GDAL said anything (a failure or a warning) since the scope began.
  virtual bool any() const = 0;
  // GDAL's failure messages joined by "; " (its warnings when it gave no failure); a fixed text
  // when it said nothing, so that a message never ends empty.
  virtual std::string reason() const = 0;
};

// A coordinate reference system. Every one the backend hands out uses the traditional GIS axis
// order (longitude, latitude; easting, northing), so no call depends on a CRS's EPSG axis order.
class GdalCrs {
 public:
  virtual ~GdalCrs() = default;
  virtual bool is_geographic() const = 0;
  // Metres per unit of a projected CRS's axes.
  virtual double linear_units_m() const = 0;
  virtual std::string proj4() const = 0;
  // The same CRS spelled another way (EPSG code, WKT, PROJ string; lat/lon or lon/lat order).
  virtual bool same_as(const GdalCrs& other) const = 0;
};

// PROJ between two CRSs. Not safe to call from two threads at once (callers serialise).
class GdalTransform {
 public:
  virtual ~GdalTransform() = default;
  // n points in place, x and y in the axis order above; false when PROJ fails any of them.
  virtual bool transform(int n, double* x, double* y) const = 0;
};

// GDALRasterBand::GetMaskFlags bits (gdal.h), so that callers need no GDAL header.
inline constexpr int kMaskAllValid = 0x01;
inline constexpr int kMaskPerDataset = 0x02;
inline constexpr int kMaskAlpha = 0x04;
inline constexpr int kMaskNodata = 0x08;

// An open raster dataset; band 1 is the elevation band. Closed on destruction.
class GdalRaster {
 public:
  virtual ~GdalRaster() = default;
  virtual std::string driver() const = 0;  // GDAL driver short name, "?" when unknown
  virtual int cols() const = 0;
  virtual int rows() const = 0;
  virtual int band_count() const = 0;
  // GDAL's affine geotransform; false when the file has none.
  virtual bool geotransform(std::array<double, 6>& gt) const = 0;
  // The file's CRS; null when it declares none (or an empty one).
  virtual std::unique_ptr<GdalCrs> crs() const = 0;
  virtual std::string band_unit() const = 0;  // band 1's unit type, "" when unset
  virtual std::string band_type() const = 0;  // band 1's data type as GDAL names it ("Float32")
  // Band 1's no-data value; false when it has none.
  virtual bool nodata(double& value) const = 0;
  // Band 1's window (x0, y0, w, h) as doubles, row-major; false when GDAL's read fails. These are
  // the stored (raw) values: GDAL applies neither offset nor scale in RasterIO.
  virtual bool read(int x0, int y0, int w, int h, double* out) const = 0;
  // Band 1's GetOffset / GetScale (0 and 1 when unset): height = raw * scale + offset.
  virtual double offset() const = 0;
  virtual double scale() const = 0;
  // Band 1's GetMaskFlags (kMask* bits).
  virtual int mask_flags() const = 0;
  // Band 1's mask band (GetMaskBand: a per-dataset or per-band mask, the alpha band, or the one
  // GDAL derives from the no-data value) over a window as bytes, 0 where there is no data; false
  // when the read fails.
  virtual bool read_mask(int x0, int y0, int w, int h, std::uint8_t* out) const = 0;
};

// One LineString written as one feature of an OGR vector file (KML, GeoJSON).
struct GdalLineFeature {
  std::string name;         // field "Name" (KML <name>)
  std::string description;  // field "Description" (KML <description>)
  std::string status;
  bool feasible = false;
  // Field "altitude_datum" (what the altitudes are heights above), written when not empty.
  std::string altitude_datum;
  std::vector<std::array<double, 3>> points;  // lon, lat (degrees, WGS 84), altitude (m)
};

using GdalOptions = std::vector<std::pair<std::string, std::string>>;  // NAME=VALUE pairs

// What OGR's GeoJSON driver found in a file, in the order the reader checks it; each later field
// is filled only when the ones before it allow (one layer, one feature, a geometry).
struct GdalGeojsonLine {
  bool opened = false;
  std::string open_error;  // GDAL's last message when the file did not open
  int layer_count = 0;
  bool crs_geographic = true;  // false: the layer declares a CRS that is not geographic
  long long feature_count = 0;
  bool has_geometry = false;
  bool is_line_string = false;
  std::string geometry_name;  // OGR's name of the geometry type
  bool is_3d = false;
  std::vector<std::array<double, 3>> points;  // x, y, z as OGR reads them
  std::string altitude_datum;  // the feature's "altitude_datum" field, "" when it has none
};

class GdalBackend {
 public:
  virtual ~GdalBackend() = default;
  virtual std::unique_ptr<GdalErrorScope> capture_errors() const = 0;
  // Read-only raster open (GDAL_OF_RASTER; verbose_errors adds GDAL_OF_VERBOSE_ERROR so that a
  // file no driver recognises says so). Without pam, GDAL's PAM is off on this thread while the
  // dataset is open: no .aux.xml is written next to (or read from beside) read-only data.
  // Null when GDAL cannot open it (the reason is in the caller's error scope). Unless
  // any_driver, only drivers of self-contained files are tried (kSelfContainedRasterDrivers in
  // the module): VRT and its kin name other files, URLs or devices, which would bypass every
  // check made on the path.
  virtual std::unique_ptr<GdalRaster> open_raster(const std::string& path, bool verbose_errors,
                                                  bool pam, bool any_driver) const = 0;
  // The tiles as one raster, mosaicked by GDAL: an in-memory VRT (nothing written) whose
  // sources are band 1 of each tile, as GDALBuildVRT would make it, in the order given, so that
  // where tiles overlap the later one is read. The mosaic owns the tiles (the VRT reads through
  // their open bands) and states `unit` as its band unit. The caller checks first that the tiles
  // share one CRS, one grid, one band type, no-data, offset and scale (docs/real-terrain.md,
  // "Tiles"). Null, with GDAL's reason in the caller's error scope, when GDAL fails.
  virtual std::unique_ptr<GdalRaster> build_mosaic(std::vector<std::unique_ptr<GdalRaster>> tiles,
                                                   const std::string& unit) const = 0;
  // Why libzip's consistency check (ZIP_CHECKCONS) refuses the local zip file `archive`, or ""
  // when it passes. GDAL's own zip reader, handed a central directory whose lengths overrun it,
  // falls back to scanning the archive a byte at a time (six system calls a byte: a minute for a
  // 180 kB tile), so archives are checked before GDAL sees them.
  virtual std::string zip_inconsistency(const std::string& archive) const = 0;
  // The entries of a directory of GDAL's virtual file system (e.g. a /vsizip/ archive).
  virtual std::vector<std::string> read_dir(const std::string& path) const = 0;
  virtual std::unique_ptr<GdalCrs> wgs84() const = 0;
  // A PROJ string; null when OGR rejects it.
  virtual std::unique_ptr<GdalCrs> crs_from_proj4(const std::string& text) const = 0;
  // What GDAL tools accept from a user (EPSG code, WKT, PROJ string), without file or network
  // access; null when OGR cannot read it or it is empty.
  virtual std::unique_ptr<GdalCrs> crs_from_user_input(const std::string& text) const = 0;
  // Null when PROJ cannot transform between the two. When `to` is geographic and
  // wrap_lon_deg is finite, output longitudes are wrapped into wrap_lon_deg +- 180 (OGR's target
  // centre longitude): a raster that spans the antimeridian (e.g. lon 179.9 .. 180.1) is then
  // addressed by one continuous longitude. NaN: PROJ's own [-180, 180].
  virtual std::unique_ptr<GdalTransform> transformation(const GdalCrs& from, const GdalCrs& to,
                                                        double wrap_lon_deg) const = 0;
  // GDALInvGeoTransform; false when the geotransform is not invertible.
  virtual bool invert_geotransform(const std::array<double, 6>& gt,
                                   std::array<double, 6>& inv) const = 0;
  virtual bool has_vector_driver(const std::string& driver) const = 0;
  // Creates path with the driver and writes the feature into a "trajectory" layer (WGS 84,
  // LineString 2.5D). "" on success, else what failed ("cannot create: <GDAL's reason>",
  // "cannot create layer", "cannot write feature", "write failed: <GDAL's reason>").
  virtual std::string write_line(const std::string& driver, const std::string& path,
                                 const GdalOptions& dataset_options,
                                 const GdalOptions& layer_options,
                                 const GdalLineFeature& feature) const = 0;
  // Reads path with OGR's GeoJSON driver only; GDAL's messages go to open_error, not stderr.
  virtual GdalGeojsonLine read_geojson_line(const std::string& path) const = 0;
  // The height of the geoid of a PROJ vertical grid (`grid`, e.g. "egm96_15.gtx", looked up on
  // PROJ's search path; network access off) above the WGS 84 ellipsoid, N in metres (ellipsoidal
  // height = geoid height + N), at n lon/lat points (degrees, WGS 84), through PROJ's C API
  // (+proj=vgridshift with the grid required, so a missing grid is an error, never PROJ's
  // ballpark of N = 0). "" on success, else PROJ's reason.
  virtual std::string geoid_height_m(const std::string& grid, int n, const double* lon_deg,
                                     const double* lat_deg, double* n_m) const = 0;
};

// The backend, the module opened on the first call (thread-safe, once). Where it looks, in
// order: $UAVPLAN_GDAL_MODULE (a file; when set, the only place), beside the running program and
// ../lib/uavplan from it, beside the shared object the library is linked into (the Python
// module; found with dladdr), the build tree the library was built in, the configured install
// directory (<libdir>/uavplan). When none opens: IoError listing each path tried with dlerror()'s
// reason (the same error on every later call).
const GdalBackend& gdal_backend();

// Opens a local raster as both layouts do: a .zip through /vsizip/ (the first member GDAL reads
// as a raster when the zip itself is not one), PAM as asked, drivers restricted unless
// any_driver. `opened` receives the path GDAL opened. Null when nothing opened (the reason is in
// the caller's error scope). Going through /vsizip/ matters: GDAL 3.6's SRTMHGT driver, handed
// an .hgt.zip whose zip header is damaged, opens without its data file and crashes on the
// first read, while /vsizip/ reports "cpl_unzOpenCurrentFile() failed" at open.
std::unique_ptr<GdalRaster> open_local_raster(const GdalBackend& gdal, const std::string& path,
                                              std::string& opened, bool pam, bool any_driver);

}  // namespace uavplan::detail
