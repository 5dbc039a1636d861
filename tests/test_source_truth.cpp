// The source DEM is the truth: over every DEM in data/dem, DP, DPGA and refined results are
// exported as GeoJSON by the CLI, read back with OGR, and checked by an independent reader that
// reads the source raster with GDAL itself (bilinear between cell centres in the raster's own
// CRS, lon/lat transformed with OGR) every 1 m along each leg: no sample below the requested
// clearance, no climb, dive, turn or leg-length limit broken. The reader shares no code with
// uavplan's terrain or geo modules. A constructed narrow ridge between planning-grid nodes shows
// that the former bilinear warp copy would have let the plan cut through it, and that the
// upper-envelope planning grid does not.
#include <gdal_priv.h>
#include <gdal_utils.h>
#include <gdalwarper.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/io/geo_frame_json.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace {

using geo_test::data_file;
using geo_test::east_north_m;
using geo_test::geo_scenario;
using geo_test::IndependentDem;
using geo_test::lon_step;
using geo_test::LonLatAlt;
using nlohmann::json;
using namespace uavplan;

constexpr double kPi = 3.14159265358979323846;

// ---- The independent reader: GDAL/OGR only. ----

std::vector<LonLatAlt> read_geojson_line(const std::string& path) {
  std::vector<LonLatAlt> out;
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(
      GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
  EXPECT_TRUE(ds) << path;
  if (!ds) return out;
  OGRLayer* layer = ds->GetLayer(0);
  layer->ResetReading();
  std::unique_ptr<OGRFeature> f(layer->GetNextFeature());
  EXPECT_TRUE(f);
  const OGRGeometry* g = f->GetGeometryRef();
  EXPECT_EQ(wkbFlatten(g->getGeometryType()), wkbLineString);
  const auto* line = g->toLineString();
  for (int i = 0; i < line->getNumPoints(); ++i) {
    out.push_back({line->getX(i), line->getY(i), line->getZ(i)});
  }
  return out;
}

struct Limits {
  double clearance_m, max_climb_deg, max_dive_deg, max_turn_deg, min_segment_m;
};

struct ReaderResult {
  double min_clearance_m = std::numeric_limits<double>::infinity();
  long samples = 0;
  long void_samples = 0;         // over no-data cells: the reader has no ground there
  std::vector<double> excess_m;  // above - clearance at every sample over real cells
};

double median_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Samples every 1 m along each leg. The leg is interpolated linearly in lon/lat (altitude
// linearly along it): over legs of a few hundred metres that line is within millimetres of both
// the geodesic and the planner's straight line in its local frame, far inside the 2 m track
// tolerance the planning grid covers, and it is what a mission reader without a projection does.
// Angle limits get 0.01 deg (the local frame's scale error, 1e-5, moves a climb angle at the
// limit by under 0.001 deg), the leg length 1 cm.
ReaderResult check_mission(const std::vector<LonLatAlt>& wp, const IndependentDem& dem,
                           const Limits& lim, const std::string& what) {
  ReaderResult r;
  for (std::size_t i = 0; i + 1 < wp.size(); ++i) {
    const LonLatAlt &a = wp[i], &b = wp[i + 1];
    double e, n;
    east_north_m(a, b, e, n);
    const double h = std::hypot(e, n), dz = b.alt - a.alt;
    EXPECT_GE(std::hypot(h, dz), lim.min_segment_m - 0.01) << what << " leg " << i;
    const double angle = std::atan2(std::abs(dz), h) * 180.0 / kPi;
    EXPECT_LE(angle, (dz >= 0 ? lim.max_climb_deg : lim.max_dive_deg) + 0.01)
        << what << " leg " << i;
    if (i + 2 < wp.size()) {
      double e2, n2;
      east_north_m(b, wp[i + 2], e2, n2);
      const double turn = std::abs(std::atan2(e * n2 - n * e2, e * e2 + n * n2)) * 180.0 / kPi;
      EXPECT_LE(turn, lim.max_turn_deg + 0.01) << what << " node " << i + 1;
    }
    const int m = std::max(1, static_cast<int>(std::ceil(h / 1.0)));
    for (int k = 0; k <= m; ++k) {
      const double t = static_cast<double>(k) / m;
      const double lon = a.lon + lon_step(a.lon, b.lon) * t, lat = a.lat + (b.lat - a.lat) * t;
      const double ground = dem.ground_m(lon, lat);
      ++r.samples;
      if (std::isnan(ground)) {
        ++r.void_samples;
        continue;
      }
      const double above = a.alt + dz * t - ground;
      r.min_clearance_m = std::min(r.min_clearance_m, above);
      r.excess_m.push_back(above - lim.clearance_m);
      // 1 mm for the GeoJSON's 9 decimals of lon/lat (0.1 mm) and float rounding.
      EXPECT_GE(above, lim.clearance_m - 1e-3)
          << what << " leg " << i << " sample " << k << "/" << m;
    }
  }
  return r;
}

// ---- The cases: every DEM of the data folder (geo_test_util.hpp). ----

using geo_test::Case;
using geo_test::case_scenario;
using geo_test::kCases;

std::string export_geojson(const Problem& problem, const PlanResult& result,
                           const uavplan_test::TempDir& dir, const std::string& tag) {
  const std::string res = dir.file(tag + ".json"), out = dir.file(tag + ".geojson");
  write_json_file(res, result_to_json(problem, result));
  const std::string cmd = std::string(UAVPLAN_CLI) + " export " + res + " --format geojson --out " +
                          out + " >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  return out;
}

class SourceTruth : public ::testing::TestWithParam<Case> {};

TEST_P(SourceTruth, ExportedMissionsClearTheSourceDem) {
  UAVPLAN_REQUIRE_DATA();
  const Case& c = GetParam();
  const json j = case_scenario(c);
  const Problem problem = Problem::build(scenario_from_json(j));
  ASSERT_NE(problem.source_raster(), nullptr);
  const Limits lim{j["constraints"]["clearance_m"].get<double>(),
                   j["constraints"]["max_climb_deg"].get<double>(),
                   j["constraints"]["max_dive_deg"].get<double>(),
                   j["constraints"]["max_turn_deg"].get<double>(),
                   j["constraints"]["min_segment_m"].get<double>()};
  const IndependentDem dem(data_file(c.file));
  uavplan_test::TempDir dir("source_truth");

  PlanRequest req;
  req.seed = 11;
  const PlanResult dp = make_planner("dp")->plan(problem, req);
  ASSERT_EQ(dp.status, PlanStatus::solved) << dp.message;
  const PlanResult dpga =
      make_planner("dpga", {{"q", std::min(4, problem.n() - 1)}})->plan(problem, req);
  ASSERT_EQ(dpga.status, PlanStatus::solved) << dpga.message;
  PlanResult refined = dp;
  const RefineResult rr = refine(problem, dp.nodes);
  ASSERT_TRUE(rr.evaluation.feasible) << rr.message;
  refined.nodes = rr.nodes;
  refined.evaluation = rr.evaluation;

  for (const auto& [name, result] : {std::pair<const char*, const PlanResult*>{"dp", &dp},
                                     {"dpga", &dpga},
                                     {"refine", &refined}}) {
    const Evaluation& ev = result->evaluation;
    EXPECT_TRUE(ev.certified_rule) << name;
    ASSERT_TRUE(ev.source_checked) << name;
    EXPECT_GE(ev.source_min_clearance_km * 1e3, lim.clearance_m - 1e-6) << name;
    const std::vector<LonLatAlt> wp =
        read_geojson_line(export_geojson(problem, *result, dir, name));
    ASSERT_EQ(wp.size(), result->nodes.size()) << name;
    const ReaderResult r = check_mission(wp, dem, lim, std::string(c.label) + " " + name);
    EXPECT_GT(r.samples, 0);
    // The evaluator's source check and the independent reader measure the same minimum (1 cm),
    // where the trajectory crosses no void (the reader has no ground there).
    if (ev.void_samples == 0) {
      EXPECT_EQ(r.void_samples, 0) << name;
      EXPECT_NEAR(r.min_clearance_m, ev.source_min_clearance_km * 1e3, 0.01)
          << c.label << " " << name;
      // The excess clearance the result reports (median, max over the route) is the reader's.
      ASSERT_FALSE(r.excess_m.empty());
      EXPECT_NEAR(median_of(r.excess_m), ev.source_excess_median_km * 1e3, 0.02)
          << c.label << " " << name;
      EXPECT_NEAR(*std::max_element(r.excess_m.begin(), r.excess_m.end()),
                  ev.source_excess_max_km * 1e3, 0.02)
          << c.label << " " << name;
    } else {
      EXPECT_GE(r.min_clearance_m, ev.source_min_clearance_km * 1e3 - 0.01) << name;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(RealData, SourceTruth, ::testing::ValuesIn(kCases),
                         [](const auto& info) { return std::string(info.param.label); });

// ---- A route across a tile seam. ----

// Two geographic tiles that abut at lon 7.05 (0.05 x 0.05 degrees, 300 x 300 cells each), given
// to uavplan as a GDAL VRT mosaic. Tile A is low hills; tile B holds a 250 m ridge a few cells
// past the seam. The independent reader opens each tile on its own and joins their cells itself
// (the tiles share a grid: it checks that), so the bilinear support across the seam mixes
// cells of both tiles exactly as the mosaic defines them.
// An n x n Float32 GeoTIFF in WGS 84 lon/lat with geotransform gt, the height of cell (c, r)
// from height_m.
void write_geographic_tif(const std::string& path, int n, const std::array<double, 6>& gt,
                          const std::function<double(int, int)>& height_m) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  std::unique_ptr<GDALDataset> ds(gtiff->Create(path.c_str(), n, n, 1, GDT_Float32, nullptr));
  std::array<double, 6> g = gt;
  ds->SetGeoTransform(g.data());
  OGRSpatialReference wgs;
  wgs.SetWellKnownGeogCS("WGS84");
  ds->SetSpatialRef(&wgs);
  std::vector<float> z(static_cast<std::size_t>(n) * n);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c)
      z[static_cast<std::size_t>(r) * n + c] = static_cast<float>(height_m(c, r));
  }
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, n, n, z.data(), n, n, GDT_Float32, 0, 0,
                                           nullptr),
            CE_None);
}

void write_tile(const std::string& path, double lon0, bool ridge) {
  const int n = 300;
  write_geographic_tif(path, n, {lon0, 0.05 / n, 0.0, 46.05, 0.0, -0.05 / n},
                       [ridge](int c, int r) {
                         double h = 400.0 + 40.0 * std::sin(0.05 * c) * std::cos(0.04 * r);
                         if (ridge && c >= 3 && c < 9) h += 250.0;
                         return h;
                       });
}

// Tiles on one grid joined into one array by the reader itself, each read with GDAL on its own
// (the reader checks that they share the cell size and lie whole cells apart); cells that no
// tile holds are NaN, so a sample whose support reaches them is NaN.
class JoinedTiles {
 public:
  explicit JoinedTiles(const std::vector<std::string>& paths) {
    struct Tile {
      std::vector<double> z;
      int cols, rows;
      double gt[6];
    };
    std::vector<Tile> tiles;
    for (const std::string& path : paths) {
      std::unique_ptr<GDALDataset> ds(
          static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
      Tile t;
      ds->GetGeoTransform(t.gt);
      t.cols = ds->GetRasterXSize(), t.rows = ds->GetRasterYSize();
      t.z.resize(static_cast<std::size_t>(t.cols) * t.rows);
      EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, t.cols, t.rows, t.z.data(), t.cols,
                                               t.rows, GDT_Float64, 0, 0, nullptr),
                CE_None);
      tiles.push_back(std::move(t));
    }
    std::copy(tiles[0].gt, tiles[0].gt + 6, gt_);
    for (const Tile& t : tiles)
      gt_[0] = std::min(gt_[0], t.gt[0]), gt_[3] = std::max(gt_[3], t.gt[3]);
    std::vector<std::array<int, 2>> origin;
    for (const Tile& t : tiles) {
      EXPECT_EQ(t.gt[1], gt_[1]);
      EXPECT_EQ(t.gt[5], gt_[5]);
      const double ox = (t.gt[0] - gt_[0]) / gt_[1], oy = (t.gt[3] - gt_[3]) / gt_[5];
      EXPECT_NEAR(ox, std::round(ox), 1e-6);  // one grid
      EXPECT_NEAR(oy, std::round(oy), 1e-6);
      origin.push_back({static_cast<int>(std::lround(ox)), static_cast<int>(std::lround(oy))});
      cols_ = std::max(cols_, origin.back()[0] + t.cols);
      rows_ = std::max(rows_, origin.back()[1] + t.rows);
    }
    z_.assign(static_cast<std::size_t>(cols_) * rows_, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < tiles.size(); ++i) {
      const Tile& t = tiles[i];
      for (int r = 0; r < t.rows; ++r) {
        for (int c = 0; c < t.cols; ++c)
          at(origin[i][0] + c, origin[i][1] + r) = t.z[static_cast<std::size_t>(r) * t.cols + c];
      }
    }
  }
  double ground_m(double lon, double lat) const {
    const double fx = (lon - gt_[0]) / gt_[1] - 0.5, fy = (lat - gt_[3]) / gt_[5] - 0.5;
    const int c = static_cast<int>(std::floor(fx)), r = static_cast<int>(std::floor(fy));
    EXPECT_TRUE(c >= 0 && r >= 0 && c + 1 < cols_ && r + 1 < rows_) << lon << ", " << lat;
    const double tx = fx - c, ty = fy - r;
    const double a = at(c, r) + (at(c + 1, r) - at(c, r)) * tx;
    const double b = at(c, r + 1) + (at(c + 1, r + 1) - at(c, r + 1)) * tx;
    return a + (b - a) * ty;
  }

 private:
  double& at(int c, int r) { return z_[static_cast<std::size_t>(r) * cols_ + c]; }
  double at(int c, int r) const { return z_[static_cast<std::size_t>(r) * cols_ + c]; }
  double gt_[6];
  int cols_ = 0, rows_ = 0;
  std::vector<double> z_;
};

// f(lon, lat, altitude) every metre along each leg of the mission (lon/lat and altitude linear).
template <class F>
void walk_every_metre(const std::vector<LonLatAlt>& wp, F&& f) {
  for (std::size_t i = 0; i + 1 < wp.size(); ++i) {
    double e, n;
    east_north_m(wp[i], wp[i + 1], e, n);
    const int m = std::max(1, static_cast<int>(std::ceil(std::hypot(e, n))));
    for (int k = 0; k <= m; ++k) {
      const double t = static_cast<double>(k) / m;
      f(wp[i].lon + (wp[i + 1].lon - wp[i].lon) * t, wp[i].lat + (wp[i + 1].lat - wp[i].lat) * t,
        wp[i].alt + (wp[i + 1].alt - wp[i].alt) * t);
    }
  }
}

// The seam route planned over `path` (the VRT, or the list of the two tiles), exported and
// checked every metre by the independent reader over the two tiles joined by hand.
struct SeamRoute {
  PlanResult result;
  double lowest_m = std::numeric_limits<double>::infinity();
  double over_ridge_m = std::numeric_limits<double>::infinity();
  long samples = 0;
};

SeamRoute plan_seam_route(const json& path, bool allow_remote, const std::string& west,
                          const std::string& east, const uavplan_test::TempDir& dir) {
  json j = geo_scenario("", 7.02, 46.025, 7.08, 46.025, 1500, 50);
  j["terrain"]["path"] = path;
  if (allow_remote) j["terrain"]["allow_remote"] = true;
  const Problem problem = Problem::build(scenario_from_json(j));
  SeamRoute out;
  PlanRequest req;
  out.result = make_planner("astar")->plan(problem, req);
  if (out.result.status != PlanStatus::solved) return out;
  const std::vector<LonLatAlt> wp =
      read_geojson_line(export_geojson(problem, out.result, dir, "seam"));
  EXPECT_EQ(wp.size(), out.result.nodes.size());
  const JoinedTiles ground({west, east});
  walk_every_metre(wp, [&](double lon, double lat, double alt) {
    const double above = alt - ground.ground_m(lon, lat);
    ++out.samples;
    out.lowest_m = std::min(out.lowest_m, above);
    // The ridge: cells 3..8 of the east tile (centres 7.05 + (c + 0.5) * 0.05 / 300).
    if (lon > 7.05 + 3.5 * 0.05 / 300 && lon < 7.05 + 7.5 * 0.05 / 300) {
      out.over_ridge_m = std::min(out.over_ridge_m, above);
    }
  });
  return out;
}

void expect_clear_across_the_seam(const SeamRoute& s) {
  ASSERT_EQ(s.result.status, PlanStatus::solved) << s.result.message;
  EXPECT_GT(s.samples, 4500);  // the 4.6 km route, every metre
  EXPECT_LT(s.over_ridge_m, std::numeric_limits<double>::infinity())
      << "the route never crossed the ridge";
  EXPECT_GE(s.lowest_m, 50.0 - 1e-3);
  EXPECT_NEAR(s.lowest_m, s.result.evaluation.source_min_clearance_km * 1e3, 0.01);
}

struct SeamTiles {
  uavplan_test::TempDir dir{"seam"};
  std::string west = dir.file("west.tif"), east = dir.file("east.tif");
  SeamTiles() {
    GDALAllRegister();
    write_tile(west, 7.0, false);
    write_tile(east, 7.05, true);
  }
  // The east tile written again under `name` and changed by `edit`.
  std::string east_variant(const std::string& name,
                           const std::function<void(GDALDataset&)>& edit) const {
    const std::string path = dir.file(name);
    write_tile(path, 7.05, true);
    std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_Update)));
    edit(*ds);
    return path;
  }
  std::string vrt() const {
    const std::string out = dir.file("mosaic.vrt");
    const char* tiles[] = {west.c_str(), east.c_str()};
    GDALDatasetH v = GDALBuildVRT(out.c_str(), 2, nullptr, tiles, nullptr, nullptr);
    EXPECT_NE(v, nullptr);
    GDALClose(v);
    return out;
  }
};

TEST(TileSeam, ARouteAcrossASeamIsClearOverBothTiles) {
  const SeamTiles t;
  // A VRT names other files: opened only when allowed.
  expect_clear_across_the_seam(plan_seam_route(t.vrt(), true, t.west, t.east, t.dir));
}

// terrain.path as a list of the two tiles: GDAL mosaics them in memory, each tile passes the
// single-path rules (so no allow_remote is needed), and the plan is clear over both tiles.
TEST(TileSeam, AListOfTilesIsClearOverBothTiles) {
  const SeamTiles t;
  expect_clear_across_the_seam(
      plan_seam_route(json::array({t.west, t.east}), false, t.west, t.east, t.dir));
}

// Three tiles of an L (the south-east one missing) and a route from the north-east tile to the
// south-west one through the north-west: the bounding box of the cells under the corridor reaches
// into the missing tile, the cells themselves do not, so the route plans (the gap rule is the
// cells read, row by row) and stays clear over the three tiles by the independent reader, which
// finds no sample whose support reaches the missing tile (it would read NaN there).
TEST(TileSeam, ACorridorBesideAMissingTilePlansWhenItsCellsAreInTiles) {
  uavplan_test::TempDir dir("ltiles");
  GDALAllRegister();
  auto tile = [&](const std::string& name, double lon0, double lat_top) {
    const std::string path = dir.file(name);
    write_geographic_tif(path, 300, {lon0, 0.05 / 300, 0.0, lat_top, 0.0, -0.05 / 300},
                         [](int c, int r) { return 400.0 + 40.0 * std::sin(0.05 * c + 0.03 * r); });
    return path;
  };
  const std::vector<std::string> tiles = {tile("nw.tif", 7.0, 46.05), tile("ne.tif", 7.05, 46.05),
                                          tile("sw.tif", 7.0, 46.0)};
  json j = geo_scenario("", 7.06, 46.04, 7.01, 45.99, 1500, 50);
  j["terrain"]["path"] = tiles;
  const Problem problem = Problem::build(scenario_from_json(j));
  const GeoRasterInfo& info = problem.geo_raster_info();
  EXPECT_LT(info.source_cells_read * 2, info.source_box_cells);
  const PlanResult r = make_planner("astar")->plan(problem, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  const JoinedTiles ground(tiles);
  double lowest = std::numeric_limits<double>::infinity();
  long samples = 0;
  walk_every_metre(read_geojson_line(export_geojson(problem, r, dir, "l")),
                   [&](double lon, double lat, double alt) {
                     const double g = ground.ground_m(lon, lat);
                     ASSERT_FALSE(std::isnan(g))
                         << "a sample over the missing tile at " << lon << ", " << lat;
                     lowest = std::min(lowest, alt - g);
                     ++samples;
                   });
  EXPECT_GT(samples, 6000);  // the 6.8 km route, every metre
  EXPECT_GE(lowest, 50.0 - 1e-3);
  EXPECT_NEAR(lowest, r.evaluation.source_min_clearance_km * 1e3, 0.01);
}

TEST(TileSeam, TheListPlansWhatTheEquivalentVrtPlans) {
  const SeamTiles t;
  const SeamRoute list =
      plan_seam_route(json::array({t.west, t.east}), false, t.west, t.east, t.dir);
  const SeamRoute vrt = plan_seam_route(t.vrt(), true, t.west, t.east, t.dir);
  ASSERT_EQ(list.result.status, PlanStatus::solved) << list.result.message;
  ASSERT_EQ(vrt.result.status, PlanStatus::solved) << vrt.result.message;
  EXPECT_EQ(list.result.evaluation.cost, vrt.result.evaluation.cost);
  ASSERT_EQ(list.result.nodes.size(), vrt.result.nodes.size());
  for (std::size_t i = 0; i < list.result.nodes.size(); ++i) {
    EXPECT_EQ(list.result.nodes[i].x, vrt.result.nodes[i].x) << i;
    EXPECT_EQ(list.result.nodes[i].y, vrt.result.nodes[i].y) << i;
    EXPECT_EQ(list.result.nodes[i].z, vrt.result.nodes[i].z) << i;
  }
  EXPECT_EQ(list.result.evaluation.source_min_clearance_km,
            vrt.result.evaluation.source_min_clearance_km);
}

// The scenario writer gives the list back as a list (a list of one as its path), so that
// `uavplan scenario` of a tiled scenario is a scenario file that reads the same tiles.
TEST(TileSeam, AListRoundTripsThroughTheScenarioWriter) {
  json j = geo_scenario("", 7.02, 46.025, 7.08, 46.025, 1500, 50);
  j["terrain"]["path"] = json::array({"/a/west.tif", "/a/east.tif"});
  const Scenario s = scenario_from_json(j);
  ASSERT_TRUE(s.geo.has_value());
  EXPECT_EQ(s.geo->raster_tiles, (std::vector<std::string>{"/a/west.tif", "/a/east.tif"}));
  EXPECT_EQ(scenario_to_json(s)["terrain"]["path"].dump(), j["terrain"]["path"].dump());
  j["terrain"]["path"] = json::array({"/a/west.tif"});
  EXPECT_EQ(scenario_to_json(scenario_from_json(j))["terrain"]["path"].dump(), "\"/a/west.tif\"");
}

// The InputError of building the seam scenario over terrain.path = list.
InputError seam_list_error(const json& list) {
  json j = geo_scenario("", 7.02, 46.025, 7.08, 46.025, 1500, 50);
  j["terrain"]["path"] = list;
  try {
    Problem::build(scenario_from_json(j));
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted " << list.dump();
  return InputError("", "", "");
}

// Every tile of a list is held to the single-path rules, and to the rules that keep GDAL's
// mosaic the tiles themselves (GDALBuildVRT would leave such a tile out or resample it without
// an error): each refusal names the entry, its value and the rule.
TEST(TileSeam, BadEntriesOfAListAreRefusedByIndex) {
  const SeamTiles t;
  auto variant = [&t](const std::string& name, const std::function<void(GDALDataset&)>& edit) {
    return t.east_variant(name, edit);
  };
  // The east tile moved east by `cells` of its own cells.
  auto shifted = [&](const std::string& name, double cells) {
    return variant(name, [cells](GDALDataset& d) {
      double g[6];
      d.GetGeoTransform(g);
      g[0] += cells * g[1];
      d.SetGeoTransform(g);
    });
  };
  struct Case {
    json list;
    std::string field, rule;
  };
  const std::vector<Case> cases = {
      {json::array({t.west, 3}), "terrain.path[1]", "expected a string"},
      {json::array({t.west, ""}), "terrain.path[1]", "must name a raster file"},
      {json::array(), "terrain.path", "at least one raster"},
      {json::array({t.west, t.dir.file("missing.tif")}), "terrain.path[1]", "does not exist"},
      {json::array({t.west, "/vsicurl/http://127.0.0.1/x.tif"}), "terrain.path[1]",
       "not a local file"},
      {json::array({t.west, variant("etrs.tif",
                                    [](GDALDataset& d) {
                                      OGRSpatialReference s;
                                      s.importFromEPSG(4258);
                                      d.SetSpatialRef(&s);
                                    })}),
       "terrain.path[1]", "share one CRS"},
      {json::array({t.west, shifted("shifted.tif", 0.3)}), "terrain.path[1]",
       "not on tile 0's grid"},
      {json::array(
           {t.west, variant("void.tif",
                            [](GDALDataset& d) { d.GetRasterBand(1)->SetNoDataValue(-9999); })}),
       "terrain.path[1]", "declares a no-data value while tile 0 declares none"},
      {json::array(
           {t.west,
            variant("feet.tif", [](GDALDataset& d) { d.GetRasterBand(1)->SetUnitType("ft"); })}),
       "terrain.path[1]", "share one unit"},
      {json::array({t.west, variant("scaled.tif",
                                    [](GDALDataset& d) { d.GetRasterBand(1)->SetScale(0.5); })}),
       "terrain.path[1]", "share them"},
      {json::array({t.west, shifted("gap.tif", 30)}), "terrain.path", "gap between the tiles"},
  };
  for (const Case& c : cases) {
    const InputError e = seam_list_error(c.list);
    EXPECT_EQ(e.field(), c.field) << e.what();
    EXPECT_NE(e.rule().find(c.rule), std::string::npos) << e.what();
  }
}

// The voids of a tile stay voids in the list's mosaic, whether a no-data value (the tiles'
// values differ) or a per-dataset mask says so: under terrain.nodata "error" each is refused
// (had the mosaic read them as ground, the plan would pass). An alpha band or a per-band mask,
// which the mosaic would not carry, is refused naming the tile.
TEST(TileSeam, VoidsOfEveryTileAreVoidsOfTheList) {
  const SeamTiles t;
  // Cells 145..155 x 55..65 of the east tile lie under the route (lon 7.06, lat 46.025).
  auto void_block = [](GDALRasterBand& band, double value) {
    std::vector<double> v(11 * 11, value);
    ASSERT_EQ(
        band.RasterIO(GF_Write, 55, 145, 11, 11, v.data(), 11, 11, GDT_Float64, 0, 0, nullptr),
        CE_None);
  };
  const std::string masked = t.east_variant("masked.tif", [&](GDALDataset& d) {
    ASSERT_EQ(d.CreateMaskBand(GMF_PER_DATASET), CE_None);
    std::vector<std::uint8_t> all(300 * 300, 255);
    GDALRasterBand* mask = d.GetRasterBand(1)->GetMaskBand();
    ASSERT_EQ(
        mask->RasterIO(GF_Write, 0, 0, 300, 300, all.data(), 300, 300, GDT_Byte, 0, 0, nullptr),
        CE_None);
    void_block(*mask, 0.0);
  });
  const InputError by_mask = seam_list_error(json::array({t.west, masked}));
  EXPECT_NE(by_mask.rule().find("no-data"), std::string::npos) << by_mask.what();

  const std::string west_nd = t.dir.file("west_nd.tif");
  write_tile(west_nd, 7.0, false);
  {
    std::unique_ptr<GDALDataset> w(static_cast<GDALDataset*>(GDALOpen(west_nd.c_str(), GA_Update)));
    w->GetRasterBand(1)->SetNoDataValue(-9999);
  }
  const std::string east_nd = t.east_variant("east_nd.tif", [&](GDALDataset& d) {
    d.GetRasterBand(1)->SetNoDataValue(-32768);
    void_block(*d.GetRasterBand(1), -32768);
  });
  const InputError by_value = seam_list_error(json::array({west_nd, east_nd}));
  EXPECT_NE(by_value.rule().find("no-data"), std::string::npos) << by_value.what();

  // Both tiles as UInt16 (GDAL takes an alpha band as a mask only for Byte and UInt16 bands), the
  // east one with a copy of band 1 as an alpha band 2.
  auto translate = [&](const std::string& from, const std::string& to,
                       std::vector<const char*> args) {
    args.push_back(nullptr);
    GDALTranslateOptions* o = GDALTranslateOptionsNew(const_cast<char**>(args.data()), nullptr);
    std::unique_ptr<GDALDataset> src(
        static_cast<GDALDataset*>(GDALOpen(from.c_str(), GA_ReadOnly)));
    GDALDatasetH out = GDALTranslate(to.c_str(), src.get(), o, nullptr);
    GDALTranslateOptionsFree(o);
    ASSERT_NE(out, nullptr);
    GDALClose(out);
  };
  const std::string west16 = t.dir.file("west16.tif"), alpha = t.dir.file("alpha.tif");
  translate(t.west, west16, {"-ot", "UInt16"});
  translate(t.east, alpha, {"-ot", "UInt16", "-b", "1", "-b", "1", "-colorinterp_2", "alpha"});
  const InputError by_alpha = seam_list_error(json::array({west16, alpha}));
  EXPECT_EQ(by_alpha.field(), "terrain.path[1]") << by_alpha.what();
  EXPECT_NE(by_alpha.rule().find("alpha band"), std::string::npos) << by_alpha.what();

  // A per-band mask (GDAL keeps it in a .msk file beside the tile), which the mosaic would not
  // carry either.
  const std::string per_band = t.east_variant("per_band.tif", [&](GDALDataset& d) {
    ASSERT_EQ(d.GetRasterBand(1)->CreateMaskBand(0), CE_None);
    void_block(*d.GetRasterBand(1)->GetMaskBand(), 0.0);
  });
  {
    std::unique_ptr<GDALDataset> d(
        static_cast<GDALDataset*>(GDALOpen(per_band.c_str(), GA_ReadOnly)));
    ASSERT_EQ(d->GetRasterBand(1)->GetMaskFlags(), 0) << "the tile has no per-band mask";
  }
  const InputError by_band = seam_list_error(json::array({t.west, per_band}));
  EXPECT_EQ(by_band.field(), "terrain.path[1]") << by_band.what();
  EXPECT_NE(by_band.rule().find("per-band mask"), std::string::npos) << by_band.what();
}

// ---- A route across the antimeridian. ----

// A geographic GeoTIFF from lon 179.9 to 180.1 (as GDAL allows: one continuous longitude), smooth
// hills of 0-150 m. A route written as the user would, S at 179.96 and T at -179.96, 8.5 km
// apart, used to be refused ("14861 m beyond its west edge"); it must plan, export and clear the
// source for the independent reader, which wraps longitudes itself.
TEST(Antimeridian, ARouteAcrossItPlansAndClearsTheSource) {
  uavplan_test::TempDir dir("antimeridian");
  const std::string tif = dir.file("dateline.tif");
  const int n = 400;
  write_geographic_tif(tif, n, {179.9, 0.2 / n, 0.0, -16.9, 0.0, -0.2 / n}, [n](int c, int r) {
    const double u = static_cast<double>(c) / n, v = static_cast<double>(r) / n;
    return 75.0 + 75.0 * std::sin(9.0 * u) * std::cos(7.0 * v);
  });
  const json j = geo_scenario(tif, 179.96, -17.0, -179.96, -17.0, 1000, 50);
  const Problem problem = Problem::build(scenario_from_json(j));
  PlanRequest req;
  const PlanResult r = make_planner("astar")->plan(problem, req);
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  ASSERT_TRUE(r.evaluation.source_checked);
  const std::vector<LonLatAlt> wp = read_geojson_line(export_geojson(problem, r, dir, "am"));
  ASSERT_EQ(wp.size(), r.nodes.size());
  // The route does cross: some waypoints east of 180 (written as negative longitudes).
  int west = 0, east = 0;
  for (const LonLatAlt& p : wp) (p.lon > 0 ? west : east) += 1;
  EXPECT_GT(west, 0);
  EXPECT_GT(east, 0);
  const Limits lim{50, 30, 25, 50, 200};
  const ReaderResult rr = check_mission(wp, IndependentDem(tif), lim, "antimeridian");
  EXPECT_GT(rr.samples, 8000);  // every metre of the 8.5 km route
  EXPECT_NEAR(rr.min_clearance_m, r.evaluation.source_min_clearance_km * 1e3, 0.01);
}

// ---- Refinement on real terrain. ----

// The docs' Boulder example on its default planning grid. With the raster's steepest cell as
// every segment's curvature margin the refinement found nothing to verify (0.00 %); with the
// cells each segment can reach in a round it must lower the lattice optimum, certified, and the
// refined mission must clear the source DEM for an independent reader.
TEST(RefineOnRealTerrain, BoulderExampleImprovesAndStaysClear) {
  UAVPLAN_REQUIRE_DATA();
  const std::string example =
      (std::filesystem::path(UAVPLAN_DATA_DIR) / ".." / ".." / "examples" / "boulder_geo.json")
          .string();
  const Problem problem = Problem::build(load_scenario_file(example));
  const json j = read_json(uavplan_test::read_text(example), "scenario");
  const Limits lim{j["constraints"]["clearance_m"].get<double>(),
                   j["constraints"]["max_climb_deg"].get<double>(),
                   j["constraints"]["max_dive_deg"].get<double>(),
                   j["constraints"]["max_turn_deg"].get<double>(),
                   j["constraints"]["min_segment_m"].get<double>()};
  PlanRequest req;
  PlanResult start = make_planner("astar")->plan(problem, req);
  ASSERT_EQ(start.status, PlanStatus::solved) << start.message;
  const RefineResult rr = refine(problem, start.nodes);
  ASSERT_TRUE(rr.evaluation.feasible) << rr.message;
  EXPECT_EQ(rr.certified_verdict, CertifiedVerdict::clear) << rr.message;
  EXPECT_GT(rr.improvement_percent, 0.0) << rr.message;
  EXPECT_LT(rr.refined_cost, start.evaluation.cost) << rr.message;
  // Against the global bound (a trust radius that covers the map) nothing verifies: the local
  // bound is what makes the difference.
  RefineOptions global;
  global.trust_radius_km = 1e6;
  EXPECT_EQ(refine(problem, start.nodes, global).improvement, 0.0);

  PlanResult refined = start;
  refined.nodes = rr.nodes;
  refined.evaluation = rr.evaluation;
  uavplan_test::TempDir dir("refine_boulder");
  const std::vector<LonLatAlt> wp = read_geojson_line(export_geojson(problem, refined, dir, "r"));
  ASSERT_EQ(wp.size(), refined.nodes.size());
  const IndependentDem dem(data_file("srtmgl3_boulder_co.asc"));
  const ReaderResult r = check_mission(wp, dem, lim, "boulder refined");
  EXPECT_GT(r.samples, 0);
  EXPECT_EQ(r.void_samples, 0);
}

// ---- A narrow ridge between planning-grid nodes. ----

// A UTM 32N GeoTIFF, 5 m cells, flat at 100 m, with (optionally) a ridge 10 m thick and 300 m
// high across the corridor at easting ridge_e (two cell columns).
void write_ridge_tif(const std::string& path, double ridge_e) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  const int cols = 400, rows = 200;
  std::unique_ptr<GDALDataset> ds(gtiff->Create(path.c_str(), cols, rows, 1, GDT_Float32, nullptr));
  double gt[6] = {500000.0, 5.0, 0.0, 5001000.0, 0.0, -5.0};
  ds->SetGeoTransform(gt);
  OGRSpatialReference utm;
  utm.importFromEPSG(32632);
  ds->SetSpatialRef(&utm);
  std::vector<float> z(static_cast<std::size_t>(cols) * rows, 100.0f);
  const int col = static_cast<int>(std::floor((ridge_e - gt[0]) / gt[1]));
  for (int r = 0; r < rows; ++r) {
    for (int c = col; c < col + 2 && ridge_e > 0; ++c)
      z[static_cast<std::size_t>(r) * cols + c] = 400.0f;
  }
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, cols, rows, z.data(), cols, rows,
                                           GDT_Float32, 0, 0, nullptr),
            CE_None);
}

TEST(NarrowRidge, WarpedCopyCutsThroughItEnvelopeDoesNot) {
  uavplan_test::TempDir dir("ridge");
  const std::string tif = dir.file("ridge.tif");
  // S and T on the same northing, 1.6 km apart, converted to lon/lat with OGR.
  OGRSpatialReference utm, wgs;
  utm.importFromEPSG(32632);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_wgs(
      OGRCreateCoordinateTransformation(&utm, &wgs));
  std::unique_ptr<OGRCoordinateTransformation> to_utm(
      OGRCreateCoordinateTransformation(&wgs, &utm));
  double se = 500200, sn = 5000500, te = 501800, tn = 5000500;
  to_wgs->Transform(1, &se, &sn);
  to_wgs->Transform(1, &te, &tn);
  json j = geo_scenario(tif, se, sn, te, tn, 800, 50);
  j["terrain"]["cell_m"] = 50;  // ten source cells per planning cell
  j["frame"]["stage_axis"] = "east";
  j["frame"]["corridor_half_width_m"] = 300;
  j["lattice"]["h_x_m"] = 100;
  j["lattice"]["h_y_m"] = 100;
  j["constraints"]["min_segment_m"] = 100;
  j["constraints"]["max_climb_deg"] = 40;
  j["constraints"]["max_dive_deg"] = 40;

  // Where the planning nodes fall: from a flat raster (the frame depends on S and T only).
  write_ridge_tif(tif, -1.0);
  const Problem flat = Problem::build(scenario_from_json(j), ProblemOptions{1, false});
  const auto* grid = dynamic_cast<const RasterTerrain*>(&flat.terrain());
  ASSERT_NE(grid, nullptr);
  const json frame_json = geo_frame_to_json(*flat.geo_frame());
  const geo_test::IndependentFrame frame(frame_json);
  // The ridge halfway between two node columns near the middle of S-T (local x = 0).
  const double x_mid_km =
      grid->x0_km() +
      (std::floor((0.0 - grid->x0_km()) / grid->cell_x_km()) + 0.5) * grid->cell_x_km();
  double lon, lat, ridge_e, ridge_n;
  frame.to_lonlat(x_mid_km, 0.0, lon, lat);
  ridge_e = lon, ridge_n = lat;
  to_utm->Transform(1, &ridge_e, &ridge_n);
  write_ridge_tif(tif, ridge_e - 5.0);
  const IndependentDem dem(tif);

  // The former model: GDALReprojectImage (bilinear) of the source onto the planning nodes.
  const std::string warped = dir.file("warped.tif");
  {
    std::unique_ptr<GDALDataset> src(static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly)));
    GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
    std::unique_ptr<GDALDataset> dst(
        gtiff->Create(warped.c_str(), grid->cols(), grid->rows(), 1, GDT_Float64, nullptr));
    const double cm = grid->cell_x_km() * 1e3;
    // Pixel centres on the nodes; rows south-up, as the former warp wrote them.
    double dgt[6] = {grid->x0_km() * 1e3 - 0.5 * cm, cm,  0.0,
                     grid->y0_km() * 1e3 - 0.5 * cm, 0.0, cm};
    dst->SetGeoTransform(dgt);
    OGRSpatialReference local;
    local.importFromProj4(frame_json["proj"].get<std::string>().c_str());
    dst->SetSpatialRef(&local);
    ASSERT_EQ(GDALReprojectImage(src.get(), nullptr, dst.get(), nullptr, GRA_Bilinear, 0.0, 0.0,
                                 nullptr, nullptr, nullptr),
              CE_None);
  }
  Scenario old = flat.scenario();
  old.geo.reset();
  old.name = "warped copy";
  old.terrain.kind = TerrainKind::raster;
  old.terrain.raster_path = warped;
  old.terrain.raster = {1e-3, 1e-3};
  old.constraints.certified_clearance = false;
  const Problem old_problem = Problem::build(old);
  // The ridge as the warped copy has it under the S-T line: shaved far below its 400 m.
  double old_top = 0.0;
  for (double x = old_problem.start().x; x <= old_problem.target().x; x += 0.001) {
    old_top = std::max(old_top, old_problem.terrain().height_km(x, 0.0) * 1e3);
  }
  EXPECT_LT(old_top, 300.0);
  const PlanResult old_plan = make_planner("dp")->plan(old_problem, PlanRequest{});
  ASSERT_EQ(old_plan.status, PlanStatus::solved) << old_plan.message;
  std::vector<LonLatAlt> old_wp;
  for (const Vec3& p : old_plan.nodes) {
    double lo, la;
    frame.to_lonlat(p.x, p.y, lo, la);
    old_wp.push_back({lo, la, p.z * 1e3});
  }
  const Limits lim{50, 40, 40, 50, 100};
  ReaderResult old_r;
  {
    // The violation is the point of this half: measured here without the failing checks.
    double worst = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i + 1 < old_wp.size(); ++i) {
      for (int k = 0; k <= 400; ++k) {
        const double t = k / 400.0;
        const double g = dem.ground_m(old_wp[i].lon + (old_wp[i + 1].lon - old_wp[i].lon) * t,
                                      old_wp[i].lat + (old_wp[i + 1].lat - old_wp[i].lat) * t);
        worst = std::min(worst, old_wp[i].alt + (old_wp[i + 1].alt - old_wp[i].alt) * t - g);
      }
    }
    old_r.min_clearance_m = worst;
  }
  EXPECT_LT(old_r.min_clearance_m, lim.clearance_m - 100.0)
      << "the plan over the warped copy should pass well below the ridge's clearance";

  // The upper-envelope planning grid: the same scenario plans over the ridge, clear of it.
  const Problem problem = Problem::build(scenario_from_json(j));
  EXPECT_GT(problem.terrain().height_km(x_mid_km, 0.0), 0.399);
  const PlanResult plan = make_planner("dp")->plan(problem, PlanRequest{});
  ASSERT_EQ(plan.status, PlanStatus::solved) << plan.message;
  EXPECT_GE(plan.evaluation.source_min_clearance_km * 1e3, 50.0 - 1e-6);
  const ReaderResult r = check_mission(
      read_geojson_line(export_geojson(problem, plan, dir, "ridge")), dem, lim, "ridge");
  EXPECT_NEAR(r.min_clearance_m, plan.evaluation.source_min_clearance_km * 1e3, 0.01);
  // And the evaluator's source check catches the former plan too (the km path in this frame).
  const Evaluation old_in_new = evaluate(problem, old_plan.nodes);
  EXPECT_FALSE(old_in_new.feasible);
  EXPECT_NEAR(old_in_new.source_min_clearance_km * 1e3, old_r.min_clearance_m, 1.0);
}

// ---- The planning grid is an upper envelope of the source. ----

// At random points of the region (seeded), at the source's cell size and at a coarser grid, the
// planning surface is never below the source surface. The source sampler is checked against the
// independent reader at the same points (1 mm).
TEST(Envelope, PlanningGridIsAboveTheSourceEverywhere) {
  UAVPLAN_REQUIRE_DATA();
  const IndependentDem dem(data_file("srtmgl3_boulder_co.asc"));
  for (const double cell_m : {0.0, 150.0}) {
    json j =
        geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 3800);
    if (cell_m > 0) j["terrain"]["cell_m"] = cell_m;
    const Problem problem = Problem::build(scenario_from_json(j), ProblemOptions{1, false});
    const json frame_json = geo_frame_to_json(*problem.geo_frame());
    const geo_test::IndependentFrame frame(frame_json);
    const Extent e = problem.terrain().extent();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> ux(e.x_min_km, e.x_max_km), uy(e.y_min_km, e.y_max_km);
    double worst = std::numeric_limits<double>::infinity(), raise = 0.0;
    for (int i = 0; i < 5000; ++i) {
      const double x = ux(rng), y = uy(rng);
      double lon, lat;
      frame.to_lonlat(x, y, lon, lat);
      const double truth_m = dem.ground_m(lon, lat);
      ASSERT_NEAR(problem.source_raster()->height_km(x, y) * 1e3, truth_m, 1e-3);
      const double gap = problem.terrain().height_km(x, y) * 1e3 - truth_m;
      worst = std::min(worst, gap);
      raise += gap;
    }
    EXPECT_GE(worst, -1e-6) << "cell_m " << cell_m;
    // The envelope costs something but not absurdly much (mean raise in metres).
    EXPECT_LT(raise / 5000, cell_m > 0 ? 150.0 : 60.0) << "cell_m " << cell_m;
  }
}

// ---- The source cells read: a band along the corridor, not its bounding box. ----

// A diagonal corridor reads a band of the source, far fewer cells than their bounding box, and
// still every point of the planning region samples the source as the independent reader does
// (1 mm) with the planning grid above it; a point of the box outside the band is reported as
// unread ground of unknown height (which the evaluator refuses a leg over), never as a height.
TEST(SourceBand, ADiagonalCorridorReadsABandAndEveryPointOfItIsTheSource) {
  UAVPLAN_REQUIRE_DATA();
  const std::string file = data_file("srtmgl3_boulder_co.asc");
  const IndependentDem dem(file);
  json j = geo_scenario(file, -105.54, 40.10, -105.46, 40.20, 3800);
  j["frame"]["corridor_half_width_m"] = 300;
  const Problem problem = Problem::build(scenario_from_json(j), ProblemOptions{1, false});
  const GeoRasterInfo& info = problem.geo_raster_info();
  EXPECT_GT(info.source_cells_read, 0);
  EXPECT_LT(info.source_cells_read * 2, info.source_box_cells)
      << info.source_cells_read << " of " << info.source_box_cells;
  const geo_test::IndependentFrame frame(geo_frame_to_json(*problem.geo_frame()));
  const SourceRaster& src = *problem.source_raster();
  const Extent e = problem.terrain().extent();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(e.x_min_km, e.x_max_km), uy(e.y_min_km, e.y_max_km);
  for (int i = 0; i < 5000; ++i) {
    double x = ux(rng), y = uy(rng), z = 0.0, lon, lat;
    // The region's border too, where the band is narrowest.
    if (i % 4 == 1) y = i % 8 == 1 ? e.y_min_km : e.y_max_km;
    std::int32_t id = 0;
    src.sample(1, &x, &y, &z, &id);
    frame.to_lonlat(x, y, lon, lat);
    const double truth_m = dem.ground_m(lon, lat);
    ASSERT_EQ(id, -1) << "x " << x << " y " << y;
    ASSERT_NEAR(z * 1e3, truth_m, 1e-3) << "x " << x << " y " << y;
    ASSERT_GE(problem.terrain().height_km(x, y) * 1e3 - truth_m, -1e-6);
  }
  // Beside the corridor's middle, inside the bounding box of what was read (the corridor runs
  // at about 45 degrees to the raster's axes) but outside the band.
  double x = 0.5 * (e.x_min_km + e.x_max_km), y = e.y_max_km + 1.5, z = 0.0;
  std::int32_t id = -1;
  src.sample(1, &x, &y, &z, &id);
  ASSERT_GE(id, 0);
  EXPECT_TRUE(src.void_unknown(id));
  EXPECT_TRUE(src.void_info(id).unread);
  EXPECT_NE(src.void_info(id).describe(id).find("not read"), std::string::npos);
  EXPECT_FALSE(src.has_voids());
}

// ---- No-data: unknown ground by default, a stated bound to fly over it. ----

// 40 x 40 cells at 0.001 deg over (10.0, 45.0), heights 300 + row + column metres, with a void
// of three cells in row 20, columns 20..22 (rows counted from the north, as the file is written).
std::string grid_with_void() {
  std::string grid =
      "ncols 40\nnrows 40\nxllcorner 10.0\nyllcorner 45.0\ncellsize 0.001\n"
      "NODATA_value -9999\n";
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      grid += (r == 20 && c >= 20 && c <= 22 ? "-9999" : std::to_string(300 + r + c)) + " ";
    }
    grid += "\n";
  }
  return grid;
}

bool has_violation(const Evaluation& ev, ConstraintKind kind, const std::string& text = "") {
  for (const Violation& v : ev.violations) {
    if (v.kind == kind && v.message.find(text) != std::string::npos) return true;
  }
  return false;
}

std::string input_error_field(const json& j, std::string* what = nullptr) {
  try {
    Problem::build(scenario_from_json(j));
  } catch (const InputError& e) {
    if (what != nullptr) *what = e.what();
    return e.field();
  }
  return "";
}

TEST(Nodata, VoidsAreUnknownGroundUnlessARimAllowanceIsStated) {
  uavplan_test::TempDir dir("nodata");
  const std::string path = dir.file("void.asc");
  uavplan_test::write_text(path, grid_with_void());
  // Row 20's centres lie at latitude 45.0 + (40 - 20 - 0.5) * 0.001; S and T on that line.
  const double lat = 45.0195;
  json j = geo_scenario(path, 10.005, lat, 10.035, lat, 800);
  j["lattice"]["h_x_m"] = 300;
  j["terrain"].erase("nodata");  // the default: voids are unknown ground
  const Problem problem = Problem::build(scenario_from_json(j));
  EXPECT_EQ(problem.geo_raster_info().nodata_filled, 3);
  EXPECT_EQ(problem.geo_raster_info().nodata_voids, 1);
  EXPECT_EQ(problem.geo_raster_info().unknown_voids, 1);
  EXPECT_EQ(problem.geo_raster_info().largest_void_cells, 3);
  EXPECT_GT(problem.geo_raster_info().walled_nodes, 0);
  // The direct line S -> T crosses the void: infeasible, the violation names the void.
  const Trajectory line{problem.start(), problem.target()};
  const Evaluation ev = evaluate(problem, line);
  EXPECT_FALSE(ev.feasible);
  EXPECT_TRUE(has_violation(ev, ConstraintKind::over_void, "no-data void 0 (3 cells"));
  EXPECT_EQ(ev.void_legs, 1);
  EXPECT_GT(ev.void_samples, 100);  // three cells of ~85 m plus the bilinear support
  EXPECT_EQ(ev.largest_void_cells, 3);
  EXPECT_GT(ev.largest_void_m2, 3 * 7000.0);
  EXPECT_EQ(evaluation_to_json(ev)["nodata"]["void_ground"], "unknown");
  // The DP goes around it.
  const PlanResult r = make_planner("dp")->plan(problem, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_EQ(r.evaluation.void_legs, 0);
  EXPECT_EQ(r.evaluation.void_samples, 0);

  // A stated rim allowance: the void's ground is at most its highest rim cell (row 21, column
  // 23 = 344 m) + 5 m, and the line may cross it, relying on that statement.
  json stated = j;
  stated["terrain"]["void_rim_allowance_m"] = 5;
  const Problem over = Problem::build(scenario_from_json(stated));
  EXPECT_EQ(over.geo_raster_info().unknown_voids, 0);
  EXPECT_EQ(over.geo_raster_info().walled_nodes, 0);
  double x, y;
  over.geo_frame()->to_local_km(10.0215, lat, x, y);
  EXPECT_NEAR(over.source_raster()->height_km(x, y) * 1e3, 349.0, 1e-6);
  const Evaluation ev2 = evaluate(over, line);
  EXPECT_FALSE(has_violation(ev2, ConstraintKind::over_void));
  EXPECT_EQ(ev2.void_legs, 1);
  EXPECT_EQ(ev2.void_statement, "terrain.void_rim_allowance_m = 5 m");
  const json ej = evaluation_to_json(ev2);
  EXPECT_EQ(ej["nodata"]["void_legs"], 1);
  EXPECT_EQ(ej["nodata"]["void_ground"], "terrain.void_rim_allowance_m = 5 m");
  // The clearance over the stated ground, against the line's own height over 349 m at the void's
  // centre (one of the void samples, up to the 1 m sample step).
  const Vec3 &s0 = over.start(), &t0 = over.target();
  const double tc = (x - s0.x) / (t0.x - s0.x);
  const double over_centre_m = (s0.z + (t0.z - s0.z) * tc) * 1e3 - 349.0;
  EXPECT_LE(ej["nodata"]["void_min_clearance_m"].get<double>(), over_centre_m + 0.1);
  EXPECT_GT(ej["nodata"]["void_min_clearance_m"].get<double>(), over_centre_m - 10.0);

  // S on the void with unknown ground: an input error naming the endpoint and the keys.
  json bad = j;
  bad["start"]["lon_deg"] = 10.0215;
  bad["target"]["lon_deg"] = 10.036;
  std::string what;
  EXPECT_EQ(input_error_field(bad, &what), "start");
  EXPECT_NE(what.find("terrain.void_ground_max_m"), std::string::npos) << what;

  // The former fills and avoid_filled are refused, naming what replaces them.
  for (const json& old : {json("fill_border"), json("fill_min"), json("fill_nearest"), json(250)}) {
    json k = j;
    k["terrain"]["nodata"] = old;
    EXPECT_EQ(input_error_field(k, &what), "terrain.nodata") << old;
    EXPECT_NE(what.find("terrain.void_ground_max_m"), std::string::npos) << what;
  }
  json k = j;
  k["terrain"]["avoid_filled"] = true;
  EXPECT_EQ(input_error_field(k, &what), "terrain.avoid_filled");
  EXPECT_NE(what.find("by default"), std::string::npos) << what;
  // One statement at a time, and none beside "error".
  k = stated;
  k["terrain"]["void_ground_max_m"] = 400;
  EXPECT_EQ(input_error_field(k), "terrain.void_rim_allowance_m");
  k = stated;
  k["terrain"]["nodata"] = "error";
  EXPECT_EQ(input_error_field(k), "terrain.void_rim_allowance_m");
  k = j;
  k["terrain"]["void_rim_allowance_m"] = -1;
  EXPECT_EQ(input_error_field(k), "terrain.void_rim_allowance_m");
}

// ---- Rasters written with GDAL: offset, scale, unit type, masks. ----

// A UTM 32N GeoTIFF of cols x rows cells of cell_m, north-up from (500000, 5001000), band 1 the
// given stored values; optionally an offset, scale, unit type, no-data value, a per-dataset mask
// or an alpha band that is 0 over the cells where hole(c, r).
struct TifBand {
  GDALDataType type = GDT_Float32;
  double offset = 0.0, scale = 1.0;
  std::string unit;
  std::optional<double> nodata;
  enum class Mask { none, per_dataset, alpha } mask = Mask::none;
};

void write_tif(const std::string& path, int cols, int rows, double cell_m,
               const std::function<double(int, int)>& stored, const TifBand& band,
               const std::function<bool(int, int)>& hole = nullptr) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  const int bands = band.mask == TifBand::Mask::alpha ? 2 : 1;
  std::unique_ptr<GDALDataset> ds(
      gtiff->Create(path.c_str(), cols, rows, bands, band.type, nullptr));
  ASSERT_TRUE(ds);
  double gt[6] = {500000.0, cell_m, 0.0, 5001000.0, 0.0, -cell_m};
  ds->SetGeoTransform(gt);
  OGRSpatialReference utm;
  utm.importFromEPSG(32632);
  ds->SetSpatialRef(&utm);
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (band.offset != 0.0) b->SetOffset(band.offset);
  if (band.scale != 1.0) b->SetScale(band.scale);
  if (!band.unit.empty()) b->SetUnitType(band.unit.c_str());
  if (band.nodata) b->SetNoDataValue(*band.nodata);
  std::vector<double> z(static_cast<std::size_t>(cols) * rows);
  std::vector<double> valid(z.size(), 255.0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      z[i] = stored(c, r);
      if (hole && hole(c, r)) {
        valid[i] = 0.0;
        if (band.nodata) z[i] = *band.nodata;
      }
    }
  }
  ASSERT_EQ(
      b->RasterIO(GF_Write, 0, 0, cols, rows, z.data(), cols, rows, GDT_Float64, 0, 0, nullptr),
      CE_None);
  GDALRasterBand* m = nullptr;
  if (band.mask == TifBand::Mask::per_dataset) {
    ASSERT_EQ(ds->CreateMaskBand(GMF_PER_DATASET), CE_None);
    m = b->GetMaskBand();
  } else if (band.mask == TifBand::Mask::alpha) {
    m = ds->GetRasterBand(2);
    m->SetColorInterpretation(GCI_AlphaBand);
  }
  if (m != nullptr) {
    ASSERT_EQ(m->RasterIO(GF_Write, 0, 0, cols, rows, valid.data(), cols, rows, GDT_Float64, 0, 0,
                          nullptr),
              CE_None);
  }
}

// Lon/lat of a UTM 32N point, with OGR.
void utm_to_lonlat(double e, double n, double& lon, double& lat) {
  OGRSpatialReference utm, wgs;
  utm.importFromEPSG(32632);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&utm, &wgs));
  lon = e, lat = n;
  ct->Transform(1, &lon, &lat);
}

// Hills between 1100 and 1300 m, whole metres (so that every encoding below holds them exactly).
double hills_m(int c, int r) {
  return 1000.0 + std::round(200.0 + 80.0 * std::sin(c / 9.0) * std::cos(r / 7.0) + 0.3 * c);
}

// 150 x 100 cells of 20 m; S and T 2 km apart along northing 5000000.
json hills_scenario(const std::string& path) {
  double ls, as, lt, at;
  utm_to_lonlat(500500, 5000000, ls, as);
  utm_to_lonlat(502500, 5000000, lt, at);
  json j = geo_scenario(path, ls, as, lt, at, 1800, 50);
  j["frame"]["corridor_half_width_m"] = 400;
  j["lattice"]["h_z_m"] = 25;
  return j;
}

// Every encoding GDAL defines for the same heights plans the same mission, and the independent
// reader (GDAL's own offset, scale, unit and mask calls) finds it clear of the source everywhere.
TEST(BandSemantics, OffsetScaleAndFeetAreReadAsHeights) {
  uavplan_test::TempDir dir("band_semantics");
  struct Encoding {
    const char* name;
    TifBand band;
    std::function<double(int, int)> stored;
  };
  const std::vector<Encoding> encodings = {
      {"plain", {GDT_Float32}, hills_m},
      // Compact Int16 + 1000 m: the stored numbers are 100..300.
      {"offset", {GDT_Int16, 1000.0}, [](int c, int r) { return hills_m(c, r) - 1000.0; }},
      {"scale", {GDT_Int16, 0.0, 0.1}, [](int c, int r) { return hills_m(c, r) * 10.0; }},
      {"feet", {GDT_Float64, 0.0, 1.0, "ft"}, [](int c, int r) { return hills_m(c, r) / 0.3048; }},
      {"us_feet",
       {GDT_Float64, 0.0, 1.0, "US survey foot"},
       [](int c, int r) { return hills_m(c, r) * 3937.0 / 1200.0; }},
  };
  std::optional<PlanResult> plain;
  for (const Encoding& enc : encodings) {
    const std::string tif = dir.file(std::string(enc.name) + ".tif");
    write_tif(tif, 150, 100, 20.0, enc.stored, enc.band);
    const IndependentDem dem(tif);
    const json j = hills_scenario(tif);
    const Problem problem = Problem::build(scenario_from_json(j));
    // The source sampler against the independent reader at random points (1 mm).
    const json frame_json = geo_frame_to_json(*problem.geo_frame());
    const geo_test::IndependentFrame frame(frame_json);
    const Extent e = problem.terrain().extent();
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> ux(e.x_min_km, e.x_max_km), uy(e.y_min_km, e.y_max_km);
    for (int i = 0; i < 300; ++i) {
      const double x = ux(rng), y = uy(rng);
      double lon, lat;
      frame.to_lonlat(x, y, lon, lat);
      const double truth = dem.ground_m(lon, lat);
      ASSERT_GT(truth, 1099.0) << enc.name;
      ASSERT_NEAR(problem.source_raster()->height_km(x, y) * 1e3, truth, 1e-3) << enc.name;
      ASSERT_GE(problem.terrain().height_km(x, y) * 1e3, truth - 1e-6) << enc.name;
    }
    const PlanResult r = make_planner("dp")->plan(problem, PlanRequest{});
    ASSERT_EQ(r.status, PlanStatus::solved) << enc.name << ": " << r.message;
    const ReaderResult rr =
        check_mission(read_geojson_line(export_geojson(problem, r, dir, enc.name)), dem,
                      {50, 30, 25, 50, 200}, enc.name);
    EXPECT_EQ(rr.void_samples, 0);
    EXPECT_NEAR(rr.min_clearance_m, r.evaluation.source_min_clearance_km * 1e3, 0.01) << enc.name;
    if (!plain) {
      plain = r;
      continue;
    }
    // The same heights, so the same mission (the Int16 offset bit for bit; the others up to the
    // rounding of scale and feet, far below a lattice step).
    ASSERT_EQ(r.nodes.size(), plain->nodes.size()) << enc.name;
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
      EXPECT_NEAR(distance(r.nodes[i], plain->nodes[i]), 0.0, 1e-9) << enc.name << " node " << i;
    }
    EXPECT_NEAR(r.evaluation.cost, plain->evaluation.cost, 1e-9 * plain->evaluation.cost);
  }
}

// A unit that is neither metres nor feet is refused, naming terrain.path, the unit and the rule,
// in both layouts.
TEST(BandSemantics, UnknownHeightUnitIsRefused) {
  uavplan_test::TempDir dir("band_unit");
  const std::string tif = dir.file("furlong.tif");
  write_tif(tif, 150, 100, 20.0, hills_m, {GDT_Float32, 0.0, 1.0, "furlong"});
  std::string what;
  EXPECT_EQ(input_error_field(hills_scenario(tif), &what), "terrain.path");
  EXPECT_NE(what.find("\"furlong\""), std::string::npos) << what;
  EXPECT_NE(what.find("metres"), std::string::npos) << what;
  try {
    RasterTerrain::load(tif, {1e-3, 1e-3});
    FAIL() << "furlong accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "terrain.path");
    EXPECT_NE(std::string(e.what()).find("furlong"), std::string::npos) << e.what();
  }
}

// The km layout reads the same heights as the geo layout: offset, scale and feet applied.
TEST(BandSemantics, KmLayoutAppliesOffsetScaleAndUnit) {
  uavplan_test::TempDir dir("band_km");
  const std::string plain = dir.file("plain.tif"), offset = dir.file("offset.tif"),
                    feet = dir.file("feet.tif"), scale = dir.file("scale.tif");
  write_tif(plain, 30, 20, 20.0, hills_m, {GDT_Float32});
  write_tif(offset, 30, 20, 20.0, [](int c, int r) { return hills_m(c, r) - 1000.0; },
            {GDT_Int16, 1000.0});
  write_tif(scale, 30, 20, 20.0, [](int c, int r) { return hills_m(c, r) * 10.0; },
            {GDT_Int16, 0.0, 0.1});
  write_tif(feet, 30, 20, 20.0, [](int c, int r) { return hills_m(c, r) / 0.3048; },
            {GDT_Float64, 0.0, 1.0, "foot"});
  const RasterTerrain a = RasterTerrain::load(plain, {1e-3, 1e-3});
  for (const std::string& other : {offset, scale, feet}) {
    const RasterTerrain b = RasterTerrain::load(other, {1e-3, 1e-3});
    for (int r = 0; r < a.rows(); ++r) {
      for (int c = 0; c < a.cols(); ++c) {
        // Row r counts from the south; the file's row from the north.
        ASSERT_NEAR(b.value(c, r) * 1e3, hills_m(c, a.rows() - 1 - r), 1e-9) << other;
        ASSERT_NEAR(b.value(c, r), a.value(c, r), 1e-12) << other;
      }
    }
  }
}

// A void given by GDAL's mask (a per-dataset mask, an alpha band) is no-data like one given by a
// no-data value: refused under "error" (and always in the km layout), unknown ground by default.
TEST(BandSemantics, MaskBandsAndAlphaAreNoData) {
  uavplan_test::TempDir dir("band_mask");
  // Across the whole corridor (northings 4999200..5000800), so no plan can go around it.
  auto hole = [](int c, int r) { return c >= 70 && c <= 74 && r >= 10 && r <= 90; };
  for (const TifBand::Mask mask : {TifBand::Mask::per_dataset, TifBand::Mask::alpha}) {
    const bool alpha = mask == TifBand::Mask::alpha;
    const std::string tif = dir.file(alpha ? "alpha.tif" : "mask.tif");
    TifBand band{alpha ? GDT_UInt16 : GDT_Float32};
    band.mask = mask;
    write_tif(tif, 150, 100, 20.0, hills_m, band, hole);
    {
      // What GDAL itself says of the file.
      std::unique_ptr<GDALDataset> ds(
          static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly)));
      const int flags = ds->GetRasterBand(1)->GetMaskFlags();
      EXPECT_TRUE(flags & GMF_PER_DATASET) << flags;
      EXPECT_EQ((flags & GMF_ALPHA) != 0, alpha) << flags;
    }
    json j = hills_scenario(tif);
    std::string what;
    EXPECT_EQ(input_error_field(j, &what), "terrain.path") << tif;  // "error" in geo_scenario
    EXPECT_NE(what.find("no-data value at cell (column 70"), std::string::npos) << what;
    EXPECT_THROW(RasterTerrain::load(tif, {1e-3, 1e-3}), InputError);
    j["terrain"]["nodata"] = "unknown";
    const Problem problem = Problem::build(scenario_from_json(j));
    EXPECT_EQ(problem.geo_raster_info().nodata_voids, 1);
    EXPECT_EQ(problem.geo_raster_info().unknown_voids, 1);
    const Evaluation ev = evaluate(problem, Trajectory{problem.start(), problem.target()});
    EXPECT_TRUE(has_violation(ev, ConstraintKind::over_void, "no-data void 0")) << tif;
    EXPECT_GT(ev.void_samples, 0);
    // The plan cannot go around (the void spans the corridor): infeasible, naming the void.
    const PlanResult r = make_planner("dp")->plan(problem, PlanRequest{});
    EXPECT_NE(r.status, PlanStatus::solved);
    EXPECT_NE(r.message.find("no-data void 0"), std::string::npos) << r.message;
  }
}

// ---- The crest void: a ridge whose real crest stands 34 m above the rim of a 120 m void. ----

// 30 m cells, 120 x 40; a ridge across the corridor with a flat top at 190 m around easting
// 501800, and on it a summit block of 224 m over columns 58..61 (120 m) and rows 15..24, which
// the voided copy marks no-data: its rim is the flat top, 190 m.
double crest_m(int c, int) {
  const double dx = std::abs(500000.0 + (c + 0.5) * 30.0 - 501800.0);
  return 100.0 + 90.0 * std::clamp((300.0 - dx) / 195.0, 0.0, 1.0);
}
bool crest_void(int c, int r) { return c >= 58 && c <= 61 && r >= 15 && r <= 24; }
double crest_real_m(int c, int r) { return crest_void(c, r) ? 224.0 : crest_m(c, r); }

TEST(Voids, CrestVoidIsInfeasibleUntilABoundIsStatedAndThenClearOfTheRealCrest) {
  uavplan_test::TempDir dir("crest_void");
  const std::string real = dir.file("real.tif"), voided = dir.file("voided.tif");
  write_tif(real, 120, 40, 30.0, crest_real_m, {GDT_Float32});
  TifBand nd{GDT_Float32};
  nd.nodata = -9999.0;
  write_tif(voided, 120, 40, 30.0, crest_real_m, nd, crest_void);
  double ls, as, lt, at;
  utm_to_lonlat(500900, 5000400, ls, as);
  utm_to_lonlat(502700, 5000400, lt, at);
  json j = geo_scenario(voided, ls, as, lt, at, 800, 30);
  j["terrain"].erase("nodata");
  j["frame"]["corridor_half_width_m"] = 60;
  j["lattice"]["h_x_m"] = 300;
  j["lattice"]["h_z_m"] = 10;
  j["lattice"]["lambda_z"] = 10;

  // Default: unknown ground across the whole corridor; no mission, and the message names the void.
  const Problem unknown = Problem::build(scenario_from_json(j));
  const PlanResult none = make_planner("dp")->plan(unknown, PlanRequest{});
  EXPECT_NE(none.status, PlanStatus::solved);
  EXPECT_NE(none.message.find("no-data void 0 ("), std::string::npos) << none.message;
  EXPECT_NE(none.message.find("terrain.void_ground_max_m"), std::string::npos) << none.message;

  // A stated bound at the real crest: the mission relies on it and clears the REAL crest.
  j["terrain"]["void_ground_max_m"] = 224;
  const Problem stated = Problem::build(scenario_from_json(j));
  const Limits lim{30, 30, 25, 50, 200};
  for (const char* algo : {"dp", "astar"}) {
    const PlanResult r = make_planner(algo)->plan(stated, PlanRequest{});
    ASSERT_EQ(r.status, PlanStatus::solved) << algo << ": " << r.message;
    EXPECT_GT(r.evaluation.void_legs, 0) << algo;
    EXPECT_GT(r.evaluation.void_samples, 0) << algo;
    EXPECT_EQ(r.evaluation.void_statement, "terrain.void_ground_max_m = 224 m");
    EXPECT_GE(r.evaluation.void_min_clearance_km * 1e3, 30.0 - 1e-6) << algo;
    const IndependentDem truth(real);
    const ReaderResult rr =
        check_mission(read_geojson_line(export_geojson(stated, r, dir, algo)), truth, lim, algo);
    EXPECT_EQ(rr.void_samples, 0);
    EXPECT_GE(rr.min_clearance_m, 30.0 - 1e-3) << algo;
    // The figure "over the source DEM" counts real cells only: the evaluator's is no lower than
    // the reader's minimum over the whole (real) ground, which includes the crest.
    EXPECT_GE(r.evaluation.source_min_clearance_km * 1e3, rr.min_clearance_m - 0.01) << algo;
  }
}

// ---- Pilot rules: a ceiling above ground, the DEM's own error. ----

// The largest height above the independent reader's ground over every 1 m of the mission.
double max_agl_m(const std::vector<LonLatAlt>& wp, const IndependentDem& dem) {
  double top = -std::numeric_limits<double>::infinity();
  walk_every_metre(wp, [&](double lon, double lat, double alt) {
    top = std::max(top, alt - dem.ground_m(lon, lat));
  });
  return top;
}

// Without a ceiling the optimum over the ridge climbs high above the ground before it; with
// constraints.max_agl_m every planner's mission stays under it at every metre, judged by the
// independent reader, and dem_error_m widens the band on both sides.
TEST(PilotRules, CeilingAndDemErrorHoldOverTheSourceDem) {
  uavplan_test::TempDir dir("pilot_rules");
  const std::string tif = dir.file("ridge.tif");
  write_tif(tif, 120, 40, 30.0, crest_real_m, {GDT_Float32});
  const IndependentDem dem(tif);
  double ls, as, lt, at;
  utm_to_lonlat(500300, 5000400, ls, as);
  utm_to_lonlat(503300, 5000400, lt, at);
  json j = geo_scenario(tif, ls, as, lt, at, 800, 30);
  j["frame"]["corridor_half_width_m"] = 200;
  j["lattice"]["h_x_m"] = 300;
  j["lattice"]["h_z_m"] = 10;
  j["lattice"]["lambda_z"] = 18;  // the lattice expresses the aircraft's climb and dive limits
  const Limits lim{30, 30, 25, 50, 200};
  const Problem free_problem = Problem::build(scenario_from_json(j));
  const PlanResult free_plan = make_planner("dp")->plan(free_problem, PlanRequest{});
  ASSERT_EQ(free_plan.status, PlanStatus::solved) << free_plan.message;
  const double free_agl =
      max_agl_m(read_geojson_line(export_geojson(free_problem, free_plan, dir, "free")), dem);
  // A ceiling below what the free optimum reaches: it binds.
  const double ceiling = std::floor(free_agl - 5.0);
  ASSERT_GT(ceiling, 45.0) << free_agl;

  j["constraints"]["max_agl_m"] = ceiling;
  const Problem capped = Problem::build(scenario_from_json(j));
  EXPECT_FALSE(evaluate(capped, free_plan.nodes).feasible);
  EXPECT_TRUE(has_violation(evaluate(capped, free_plan.nodes), ConstraintKind::max_agl));
  for (const char* algo : {"dp", "astar", "dpga"}) {
    const auto planner = std::string(algo) == "dpga"
                             ? make_planner(algo, {{"q", std::min(4, capped.n() - 1)}})
                             : make_planner(algo);
    PlanRequest req;
    req.seed = 5;
    const PlanResult r = planner->plan(capped, req);
    ASSERT_EQ(r.status, PlanStatus::solved) << algo << ": " << r.message;
    EXPECT_TRUE(r.evaluation.ceiling_checked && r.evaluation.ceiling_certified) << algo;
    const std::vector<LonLatAlt> wp = read_geojson_line(export_geojson(capped, r, dir, algo));
    check_mission(wp, dem, lim, algo);
    EXPECT_LE(max_agl_m(wp, dem), ceiling + 1e-3) << algo;
    EXPECT_NEAR(max_agl_m(wp, dem), r.evaluation.source_max_agl_km * 1e3, 0.01) << algo;
  }

  // The DEM's error: clearance 30 + 12 m below, and the ceiling (here one that does not bind)
  // 12 m lower, at every metre.
  j["constraints"]["dem_error_m"] = 12;
  j["constraints"]["max_agl_m"] = free_agl + 50.0;
  const Problem widened = Problem::build(scenario_from_json(j));
  const PlanResult r = make_planner("dp")->plan(widened, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.evaluation.dem_error_km * 1e3, 12.0, 1e-12);
  const std::vector<LonLatAlt> wp = read_geojson_line(export_geojson(widened, r, dir, "error"));
  const ReaderResult rr = check_mission(wp, dem, {42, 30, 25, 50, 200}, "dem_error");
  EXPECT_GE(rr.min_clearance_m, 42.0 - 1e-3);
  EXPECT_LE(max_agl_m(wp, dem), free_agl + 50.0 - 12.0 + 1e-3);
  const json ej = evaluation_to_json(r.evaluation);
  EXPECT_EQ(ej["dem_error_m"], 12.0);
  EXPECT_NEAR(ej["ceiling"]["max_agl_m"].get<double>(), free_agl + 50.0 - 12.0, 1e-9);

  // A band the error closes is refused, naming the key.
  j["constraints"]["dem_error_m"] = 30;
  j["constraints"]["max_agl_m"] = 80;  // 80 - 30 < 30 + 30
  std::string what;
  EXPECT_EQ(input_error_field(j, &what), "constraints.max_agl_m");
  EXPECT_NE(what.find("dem_error_m"), std::string::npos) << what;
}

// The sampled fallback is a scenario key; the certified rule is the default for geo scenarios.
TEST(ClearanceCheck, CertifiedByDefaultSampledOnRequest) {
  UAVPLAN_REQUIRE_DATA();
  json j = geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 3800);
  EXPECT_TRUE(scenario_from_json(j).geo->clearance_check == ClearanceCheck::certified);
  j["constraints"]["clearance_check"] = "sampled";
  const Problem sampled = Problem::build(scenario_from_json(j));
  EXPECT_FALSE(sampled.scenario().constraints.certified_clearance);
  const PlanResult r = make_planner("dp")->plan(sampled, PlanRequest{});
  EXPECT_FALSE(r.evaluation.certified_rule);
  EXPECT_TRUE(r.evaluation.source_checked);
  j["constraints"]["clearance_check"] = "exact";
  try {
    scenario_from_json(j);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "constraints.clearance_check");
  }
}

// Under the sampled fallback a trajectory can pass the samples and still dip over the source:
// the result says so (not "internal error"), infeasible.
TEST(ClearanceCheck, SampledFallbackDipIsReportedAsSuch) {
  uavplan_test::TempDir dir("sampled_dip");
  const std::string tif = dir.file("ridge.tif");
  OGRSpatialReference utm, wgs;
  utm.importFromEPSG(32632);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetWellKnownGeogCS("WGS84");
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> to_wgs(
      OGRCreateCoordinateTransformation(&utm, &wgs));
  double se = 500200, sn = 5000500, te = 501800, tn = 5000500;
  to_wgs->Transform(1, &se, &sn);
  to_wgs->Transform(1, &te, &tn);
  write_ridge_tif(tif, 501000.0);
  json j = geo_scenario(tif, se, sn, te, tn, 800, 50);
  j["frame"]["stage_axis"] = "east";
  j["frame"]["corridor_half_width_m"] = 300;
  j["constraints"]["clearance_check"] = "sampled";
  // One sample interval per leg: the direct S -> T line has no interior sample at all.
  j["constraints"]["sampling_step_m"] = 5000;
  const Problem problem = Problem::build(scenario_from_json(j), ProblemOptions{1, false});
  PlanResult r;
  r.status = PlanStatus::solved;
  r.nodes = {problem.start(), problem.target()};
  finalize_result(problem, r);
  EXPECT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_EQ(r.message.find("internal error"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("sampled clearance rule"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("source DEM"), std::string::npos) << r.message;
}

}  // namespace
