// libuavplan_gdal.so: the GDAL/OGR/OSR/CPL implementation of GdalBackend
// (terrain/detail/gdal_backend.hpp), and its one exported entry. Built as a CMake MODULE that
// links GDAL and not libuavplan (no library code is duplicated in it, and nothing in it throws a
// library type); the library opens it with dlopen on first use, so that GDAL's dependency tree
// is loaded only by programs that read a raster, transform a CRS or write/read an OGR file. The
// calls are those the library made directly before the module existed, in the same order and
// with the same options, so results and messages are unchanged.
#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal_priv.h>
#include <gdal_vrt.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <proj.h>
#include <vrtdataset.h>
#include <zip.h>

#include <climits>
#include <cmath>
#include <memory>

#include "terrain/detail/gdal_backend.hpp"
#include "terrain/gdal_module/gdal_errors.hpp"

namespace uavplan::detail {

static_assert(kMaskAllValid == GMF_ALL_VALID && kMaskPerDataset == GMF_PER_DATASET &&
              kMaskAlpha == GMF_ALPHA && kMaskNodata == GMF_NODATA);

namespace {

class OgrCrs final : public GdalCrs {
 public:
  explicit OgrCrs(const OGRSpatialReference& srs) : srs_(srs) {
    srs_.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  }
  bool is_geographic() const override { return srs_.IsGeographic(); }
  double linear_units_m() const override { return srs_.GetLinearUnits(); }
  std::string proj4() const override {
    char* text = nullptr;
    srs_.exportToProj4(&text);
    std::string out = text ? text : "";
    CPLFree(text);
    return out;
  }
  bool same_as(const GdalCrs& other) const override {
    const char* const options[] = {"IGNORE_DATA_AXIS_TO_SRS_AXIS_MAPPING=YES",
                                   "CRITERION=EQUIVALENT_EXCEPT_AXIS_ORDER_GEOGCRS", nullptr};
    return srs_.IsSame(&static_cast<const OgrCrs&>(other).srs_, options);
  }
  const OGRSpatialReference& srs() const { return srs_; }

 private:
  OGRSpatialReference srs_;
};

class OgrTransform final : public GdalTransform {
 public:
  explicit OgrTransform(OGRCoordinateTransformation* ct) : ct_(ct) {}
  bool transform(int n, double* x, double* y) const override {
    return ct_->Transform(n, x, y) != 0;
  }

 private:
  std::unique_ptr<OGRCoordinateTransformation> ct_;
};

// Raster formats whose file holds its own cells (an ESRI or ENVI header beside its body at
// most). Not VRT, GTI, WMS, MBTiles, KMLSuperOverlay, netCDF/HDF subdatasets and the like: they
// name other files, URLs or devices, so opening them would go past every check made on the path
// (the network, a FIFO that blocks for ever, /proc/self/mem read as heights). A scenario that
// wants them sets terrain.allow_remote.
constexpr const char* const kSelfContainedRasterDrivers[] = {
    "GTiff", "COG",  "SRTMHGT", "DTED", "AAIGrid", "GRASSASCIIGrid", "EHdr",
    "ENVI",  "HFA",  "GSAG",    "GSBG", "GS7BG",   "USGSDEM",        "XYZ",
    "BT",    "SAGA", "RST",     "ISG",  "PNG",     "Terragen",       nullptr};

// After a refused open: when a driver outside the list recognises the file, say which and why it
// is not read (GDAL's own message would only say "not recognized as a supported file format").
void say_why_not_opened(const std::string& path) {
  GDALDriverH any = GDALIdentifyDriverEx(path.c_str(), GDAL_OF_RASTER, nullptr, nullptr);
  if (any == nullptr) return;
  const char* name = GDALGetDescription(any);
  for (const char* const* d = kSelfContainedRasterDrivers; *d != nullptr; ++d) {
    if (EQUAL(*d, name)) return;
  }
  CPLError(CE_Failure, CPLE_AppDefined,
           "the %s format is not read unless terrain.allow_remote is true: it can name other "
           "files, URLs or devices",
           name);
}

// Whether the file can hold the cells its header declares (band 1), so that a header that lies
// (a 3-line ESRI grid declaring 20000 x 20000 cells, a 14 KB GeoTIFF declaring 1e9 columns) is
// refused at open, before GDAL allocates for it, also inside /vsizip/ and /vsigzip/ (whose stat
// gives the uncompressed size). Text grids need 2 bytes a cell at least (a digit and a
// separator), uncompressed binary ones their sample size; compressed formats are not bounded
// here (their reads are bounded by the caller's memory check of the window).
bool declared_size_fits(GDALDataset& ds) {
  if (ds.GetRasterCount() < 1 || ds.GetDriver() == nullptr) return true;
  const std::string driver = ds.GetDriver()->GetDescription();
  const double cells = static_cast<double>(ds.GetRasterXSize()) * ds.GetRasterYSize();
  const double sample = GDALGetDataTypeSizeBytes(ds.GetRasterBand(1)->GetRasterDataType());
  const char* compression = ds.GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE");
  double need = 0.0;
  if (driver == "AAIGrid" || driver == "GRASSASCIIGrid") {
    need = 2.0 * cells - 1.0;
  } else if (((driver == "GTiff" || driver == "COG") && compression == nullptr) ||
             driver == "EHdr" || driver == "ENVI" || driver == "SRTMHGT" || driver == "BT" ||
             driver == "GS7BG" || driver == "GSBG") {
    need = cells * sample;
  } else {
    return true;
  }
  char** files = ds.GetFileList();
  VSIStatBufL st;
  const bool known = files != nullptr && files[0] != nullptr && VSIStatL(files[0], &st) == 0;
  CSLDestroy(files);
  if (!known || need <= static_cast<double>(st.st_size)) return true;
  CPLError(CE_Failure, CPLE_AppDefined,
           "the %s header declares %d x %d cells, at least %.0f bytes, but the file holds only "
           "%.0f bytes; truncated or wrong header",
           GDALGetMetadataItem(ds.GetDriver(), GDAL_DMD_LONGNAME, nullptr), ds.GetRasterXSize(),
           ds.GetRasterYSize(), need, static_cast<double>(st.st_size));
  return false;
}

// Keeps GDAL from writing .aux.xml side files next to (or into the zip of) read-only data.
struct NoPam {
  NoPam() { CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", "NO"); }
  ~NoPam() { CPLSetThreadLocalConfigOption("GDAL_PAM_ENABLED", nullptr); }
};

class Dataset final : public GdalRaster {
 public:
  // no_pam is set before the dataset opens and is released after it closes (member order).
  // tiles: the datasets a mosaic reads through, closed after it.
  Dataset(std::unique_ptr<NoPam> no_pam, GDALDataset* ds,
          std::vector<std::unique_ptr<GdalRaster>> tiles = {})
      : no_pam_(std::move(no_pam)), ds_(ds), tiles_(std::move(tiles)) {}
  ~Dataset() override {
    GDALClose(ds_);
    tiles_.clear();
    no_pam_.reset();
  }
  GDALDataset* dataset() const { return ds_; }
  std::string driver() const override {
    return ds_->GetDriver() ? ds_->GetDriver()->GetDescription() : "?";
  }
  int cols() const override { return ds_->GetRasterXSize(); }
  int rows() const override { return ds_->GetRasterYSize(); }
  int band_count() const override { return ds_->GetRasterCount(); }
  bool geotransform(std::array<double, 6>& gt) const override {
    return ds_->GetGeoTransform(gt.data()) == CE_None;
  }
  std::unique_ptr<GdalCrs> crs() const override {
    const OGRSpatialReference* srs = ds_->GetSpatialRef();
    if (srs == nullptr || srs->IsEmpty()) return nullptr;
    return std::make_unique<OgrCrs>(*srs);
  }
  std::string band_unit() const override {
    const char* unit = ds_->GetRasterBand(1)->GetUnitType();
    return unit ? unit : "";
  }
  std::string band_type() const override {
    return GDALGetDataTypeName(ds_->GetRasterBand(1)->GetRasterDataType());
  }
  bool nodata(double& value) const override {
    int has = 0;
    value = ds_->GetRasterBand(1)->GetNoDataValue(&has);
    return has != 0;
  }
  bool read(int x0, int y0, int w, int h, double* out) const override {
    return ds_->GetRasterBand(1)->RasterIO(GF_Read, x0, y0, w, h, out, w, h, GDT_Float64, 0, 0,
                                           nullptr) == CE_None;
  }
  double offset() const override { return ds_->GetRasterBand(1)->GetOffset(nullptr); }
  double scale() const override { return ds_->GetRasterBand(1)->GetScale(nullptr); }
  int mask_flags() const override { return ds_->GetRasterBand(1)->GetMaskFlags(); }
  bool read_mask(int x0, int y0, int w, int h, std::uint8_t* out) const override {
    GDALRasterBand* mask = ds_->GetRasterBand(1)->GetMaskBand();
    return mask != nullptr &&
           mask->RasterIO(GF_Read, x0, y0, w, h, out, w, h, GDT_Byte, 0, 0, nullptr) == CE_None;
  }

 private:
  std::unique_ptr<NoPam> no_pam_;
  GDALDataset* ds_;
  std::vector<std::unique_ptr<GdalRaster>> tiles_;
};

CPLStringList string_list(const GdalOptions& options) {
  CPLStringList list;
  for (const auto& [name, value] : options) list.SetNameValue(name.c_str(), value.c_str());
  return list;
}

// The feature's fields and line, into a layer created for them.
std::string write_feature(OGRLayer& layer, const GdalLineFeature& f) {
  for (const char* name : {"Name", "Description", "status"}) {
    OGRFieldDefn field(name, OFTString);
    layer.CreateField(&field);
  }
  OGRFieldDefn feasible("feasible", OFTInteger);
  feasible.SetSubType(OFSTBoolean);
  layer.CreateField(&feasible);
  if (!f.altitude_datum.empty()) {
    OGRFieldDefn datum("altitude_datum", OFTString);
    layer.CreateField(&datum);
  }
  OGRFeature feature(layer.GetLayerDefn());
  feature.SetField("Name", f.name.c_str());
  feature.SetField("Description", f.description.c_str());
  feature.SetField("status", f.status.c_str());
  feature.SetField("feasible", f.feasible ? 1 : 0);
  if (!f.altitude_datum.empty()) feature.SetField("altitude_datum", f.altitude_datum.c_str());
  OGRLineString line;
  for (const auto& p : f.points) line.addPoint(p[0], p[1], p[2]);
  feature.SetGeometry(&line);
  return layer.CreateFeature(&feature) == OGRERR_NONE ? "" : "cannot write feature";
}

// The GeoJSON reader's findings after a successful open, in the order they are checked.
void describe_layer(GDALDataset& ds, GdalGeojsonLine& out) {
  out.layer_count = ds.GetLayerCount();
  if (out.layer_count != 1) return;
  OGRLayer* layer = ds.GetLayer(0);
  const OGRSpatialReference* srs = layer->GetSpatialRef();
  out.crs_geographic = srs == nullptr || srs->IsGeographic();
  if (!out.crs_geographic) return;
  out.feature_count = layer->GetFeatureCount();
  if (out.feature_count != 1) return;
  layer->ResetReading();
  std::unique_ptr<OGRFeature> feature(layer->GetNextFeature());
  const OGRGeometry* g = feature ? feature->GetGeometryRef() : nullptr;
  out.has_geometry = g != nullptr;
  if (g == nullptr) return;
  if (const int field = feature->GetFieldIndex("altitude_datum");
      field >= 0 && feature->IsFieldSetAndNotNull(field)) {
    out.altitude_datum = feature->GetFieldAsString(field);
  }
  out.geometry_name = g->getGeometryName();
  out.is_line_string = wkbFlatten(g->getGeometryType()) == wkbLineString;
  out.is_3d = g->Is3D();
  if (!out.is_line_string || !out.is_3d) return;
  const OGRLineString* line = g->toLineString();
  for (int i = 0; i < line->getNumPoints(); ++i) {
    out.points.push_back({line->getX(i), line->getY(i), line->getZ(i)});
  }
}

class Backend final : public GdalBackend {
 public:
  std::unique_ptr<GdalErrorScope> capture_errors() const override {
    return std::make_unique<GdalErrorCapture>();
  }

  std::unique_ptr<GdalRaster> open_raster(const std::string& path, bool verbose_errors, bool pam,
                                          bool any_driver) const override {
    register_gdal_drivers_once();
    auto no_pam = pam ? nullptr : std::make_unique<NoPam>();
    const unsigned flags =
        GDAL_OF_RASTER | GDAL_OF_READONLY | (verbose_errors ? GDAL_OF_VERBOSE_ERROR : 0);
    auto* ds = static_cast<GDALDataset*>(GDALOpenEx(
        path.c_str(), flags, any_driver ? nullptr : kSelfContainedRasterDrivers, nullptr, nullptr));
    if (ds == nullptr) {
      if (!any_driver && verbose_errors) say_why_not_opened(path);
      return nullptr;
    }
    if (!declared_size_fits(*ds)) {
      GDALClose(ds);
      return nullptr;
    }
    return std::make_unique<Dataset>(std::move(no_pam), ds);
  }

  std::unique_ptr<GdalRaster> build_mosaic(std::vector<std::unique_ptr<GdalRaster>> tiles,
                                           const std::string& unit) const override;

  std::string zip_inconsistency(const std::string& archive) const override {
    int code = 0;
    if (zip_t* z = zip_open(archive.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code)) {
      zip_discard(z);
      return "";
    }
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    std::string why = zip_error_strerror(&error);
    zip_error_fini(&error);
    return why;
  }

  std::vector<std::string> read_dir(const std::string& path) const override {
    std::vector<std::string> out;
    char** list = VSIReadDir(path.c_str());
    for (int i = 0; list != nullptr && list[i] != nullptr; ++i) out.emplace_back(list[i]);
    CSLDestroy(list);
    return out;
  }

  std::unique_ptr<GdalCrs> wgs84() const override {
    OGRSpatialReference srs;
    srs.SetWellKnownGeogCS("WGS84");
    return std::make_unique<OgrCrs>(srs);
  }

  std::unique_ptr<GdalCrs> crs_from_proj4(const std::string& text) const override {
    OGRSpatialReference srs;
    if (srs.importFromProj4(text.c_str()) != OGRERR_NONE) return nullptr;
    return std::make_unique<OgrCrs>(srs);
  }

  std::unique_ptr<GdalCrs> crs_from_user_input(const std::string& text) const override {
    OGRSpatialReference srs;
    if (srs.SetFromUserInput(text.c_str(),
                             OGRSpatialReference::SET_FROM_USER_INPUT_LIMITATIONS_get()) !=
            OGRERR_NONE ||
        srs.IsEmpty()) {
      return nullptr;
    }
    return std::make_unique<OgrCrs>(srs);
  }

  std::unique_ptr<GdalTransform> transformation(const GdalCrs& from, const GdalCrs& to,
                                                double wrap_lon_deg) const override {
    OGRCoordinateTransformationOptions options;
    if (std::isfinite(wrap_lon_deg) && to.is_geographic())
      options.SetTargetCenterLong(wrap_lon_deg);
    OGRCoordinateTransformation* ct = OGRCreateCoordinateTransformation(
        &static_cast<const OgrCrs&>(from).srs(), &static_cast<const OgrCrs&>(to).srs(), options);
    if (ct == nullptr) return nullptr;
    return std::make_unique<OgrTransform>(ct);
  }

  bool invert_geotransform(const std::array<double, 6>& gt,
                           std::array<double, 6>& inv) const override {
    double in[6], out[6];
    std::copy(gt.begin(), gt.end(), in);
    if (!GDALInvGeoTransform(in, out)) return false;
    std::copy(out, out + 6, inv.begin());
    return true;
  }

  bool has_vector_driver(const std::string& driver) const override {
    register_gdal_drivers_once();
    return GetGDALDriverManager()->GetDriverByName(driver.c_str()) != nullptr;
  }

  std::string write_line(const std::string& driver_name, const std::string& path,
                         const GdalOptions& dataset_options, const GdalOptions& layer_options,
                         const GdalLineFeature& feature) const override;
  GdalGeojsonLine read_geojson_line(const std::string& path) const override;
  std::string geoid_height_m(const std::string& grid, int n, const double* lon_deg,
                             const double* lat_deg, double* n_m) const override;
};

// The mosaic as GDALBuildVRT makes it (one VRT band, a simple source per tile, a complex source
// with the tile's no-data value when it has one, a per-dataset mask band when a tile has one), but
// each source is the tile's open band, not its file name: GDALBuildVRT would reopen every tile
// by name through its dataset pool with every driver, past the driver restriction the tile was
// opened under. Tile i's cells go to its offset from tile 0 in tile 0's cells (the caller has
// checked that they lie on one grid).
std::unique_ptr<GdalRaster> Backend::build_mosaic(std::vector<std::unique_ptr<GdalRaster>> tiles,
                                                  const std::string& unit) const {
  std::vector<GDALRasterBand*> bands;
  std::vector<long> ox, oy;
  double gt0[6];
  static_cast<const Dataset&>(*tiles[0]).dataset()->GetGeoTransform(gt0);
  long x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool masks = false;
  for (const auto& t : tiles) {
    GDALDataset* ds = static_cast<const Dataset&>(*t).dataset();
    double gt[6];
    ds->GetGeoTransform(gt);
    ox.push_back(std::lround((gt[0] - gt0[0]) / gt0[1]));
    oy.push_back(std::lround((gt[3] - gt0[3]) / gt0[5]));
    x0 = std::min(x0, ox.back()), y0 = std::min(y0, oy.back());
    x1 = std::max(x1, ox.back() + ds->GetRasterXSize());
    y1 = std::max(y1, oy.back() + ds->GetRasterYSize());
    bands.push_back(ds->GetRasterBand(1));
    masks = masks || bands.back()->GetMaskFlags() == GMF_PER_DATASET;
  }
  if (x1 - x0 > INT_MAX || y1 - y0 > INT_MAX) {
    CPLError(CE_Failure, CPLE_AppDefined, "the tiles span more than 2^31 cells");
    return nullptr;
  }
  auto* vrt =
      static_cast<VRTDataset*>(VRTCreate(static_cast<int>(x1 - x0), static_cast<int>(y1 - y0)));
  double gt[6] = {gt0[0] + x0 * gt0[1], gt0[1], 0.0, gt0[3] + y0 * gt0[5], 0.0, gt0[5]};
  vrt->SetGeoTransform(gt);
  if (const OGRSpatialReference* srs = bands[0]->GetDataset()->GetSpatialRef()) {
    vrt->SetSpatialRef(srs);
  }
  vrt->AddBand(bands[0]->GetRasterDataType(), nullptr);
  auto* band = static_cast<VRTSourcedRasterBand*>(vrt->GetRasterBand(1));
  int has_nodata = 0;
  const double nodata = bands[0]->GetNoDataValue(&has_nodata);
  if (has_nodata) band->SetNoDataValue(nodata);
  band->SetOffset(bands[0]->GetOffset());
  band->SetScale(bands[0]->GetScale());
  if (!unit.empty()) band->SetUnitType(unit.c_str());
  VRTSourcedRasterBand* mask = nullptr;
  if (masks && vrt->CreateMaskBand(GMF_PER_DATASET) == CE_None) {
    mask = dynamic_cast<VRTSourcedRasterBand*>(band->GetMaskBand());
  }
  if (masks && mask == nullptr) {
    GDALClose(vrt);
    CPLError(CE_Failure, CPLE_AppDefined, "cannot give the mosaic a mask band");
    return nullptr;
  }
  for (std::size_t i = 0; i < bands.size(); ++i) {
    GDALRasterBand* src = bands[i];
    const double w = src->GetXSize(), h = src->GetYSize();
    const double dx = static_cast<double>(ox[i] - x0), dy = static_cast<double>(oy[i] - y0);
    int has = 0;
    const double v = src->GetNoDataValue(&has);
    const CPLErr e = has ? band->AddComplexSource(src, 0, 0, w, h, dx, dy, w, h, 0.0, 1.0, v)
                         : band->AddSimpleSource(src, 0, 0, w, h, dx, dy, w, h);
    if (e != CE_None || (mask && mask->AddMaskBandSource(src, 0, 0, w, h, dx, dy, w, h))) {
      GDALClose(vrt);
      return nullptr;
    }
  }
  // PAM stays off while the tiles are read through the mosaic (the tiles' own guards are
  // released with them, after the mosaic closes).
  return std::make_unique<Dataset>(std::make_unique<NoPam>(), vrt, std::move(tiles));
}

std::string Backend::geoid_height_m(const std::string& grid, int n, const double* lon_deg,
                                    const double* lat_deg, double* n_m) const {
  // A context of this call's own: PROJ contexts are not shared between threads.
  std::unique_ptr<PJ_CONTEXT, decltype(&proj_context_destroy)> ctx(proj_context_create(),
                                                                   &proj_context_destroy);
  proj_context_set_enable_network(ctx.get(), 0);
  proj_log_level(ctx.get(), PJ_LOG_NONE);
  // vgridshift forward adds multiplier x grid value to z: from z = 0 it gives N itself.
  const std::string definition =
      "+proj=pipeline +step +proj=unitconvert +xy_in=deg +xy_out=rad +step +proj=vgridshift "
      "+grids=" +
      grid + " +multiplier=1";
  std::unique_ptr<PJ, decltype(&proj_destroy)> pj(proj_create(ctx.get(), definition.c_str()),
                                                  &proj_destroy);
  if (!pj) {
    return std::string("PROJ cannot open the grid: ") +
           proj_context_errno_string(ctx.get(), proj_context_errno(ctx.get()));
  }
  for (int i = 0; i < n; ++i) {
    const PJ_COORD out = proj_trans(pj.get(), PJ_FWD, proj_coord(lon_deg[i], lat_deg[i], 0, 0));
    if (!std::isfinite(out.xyz.z) || std::abs(out.xyz.z) > 1000.0) {
      return "PROJ gives no geoid height at lon " + std::to_string(lon_deg[i]) + ", lat " +
             std::to_string(lat_deg[i]) + ": " +
             proj_context_errno_string(ctx.get(), proj_errno(pj.get()));
    }
    n_m[i] = out.xyz.z;
  }
  return "";
}

std::string Backend::write_line(const std::string& driver_name, const std::string& path,
                                const GdalOptions& dataset_options,
                                const GdalOptions& layer_options,
                                const GdalLineFeature& feature) const {
  const GdalErrorCapture errors;  // GDAL's reasons; the host's handler stays
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name.c_str());
  if (driver == nullptr) return "GDAL has no " + driver_name + " driver";
  CPLStringList dataset_list = string_list(dataset_options);
  CPLStringList layer_list = string_list(layer_options);
  std::unique_ptr<GDALDataset> ds(
      driver->Create(path.c_str(), 0, 0, 0, GDT_Unknown, dataset_list.List()));
  if (!ds) return "cannot create: " + errors.reason();
  OGRSpatialReference wgs;
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRLayer* layer = ds->CreateLayer("trajectory", &wgs, wkbLineString25D, layer_list.List());
  if (layer == nullptr) return "cannot create layer";
  if (std::string why = write_feature(*layer, feature); !why.empty()) return why;
  // GDAL 3.6 reports a failed flush only through its error state.
  CPLErrorReset();
  ds->FlushCache();
  if (CPLGetLastErrorType() >= CE_Failure) return "write failed: " + errors.reason();
  ds.reset();  // close
  return "";
}

GdalGeojsonLine Backend::read_geojson_line(const std::string& path) const {
  register_gdal_drivers_once();
  // Errors go to the message, not to stderr; the handler is this call's only.
  CPLErrorHandlerPusher quiet(CPLQuietErrorHandler);
  CPLErrorReset();
  const char* const drivers[] = {"GeoJSON", nullptr};
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, drivers, nullptr, nullptr)));
  GdalGeojsonLine out;
  if (!ds) {
    out.open_error = CPLGetLastErrorMsg();
    return out;
  }
  out.opened = true;
  describe_layer(*ds, out);
  return out;
}

}  // namespace

}  // namespace uavplan::detail

extern "C" __attribute__((visibility("default"))) const uavplan::detail::GdalBackend*
uavplan_gdal_backend(int abi) {
  static const uavplan::detail::Backend backend;
  return abi == uavplan::detail::kGdalBackendAbi ? &backend : nullptr;
}
