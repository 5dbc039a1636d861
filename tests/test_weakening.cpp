// No silent weakening, and errors in the user's own terms. Lattice nodes exactly on the band's
// edges (a corridor or z_max that is a multiple of the step) plan and pass the evaluator, which
// uses the same boundary rule; lattice steps that cannot express the aircraft's climb, dive or
// turn limits are warned about, and the DP's diagnosis names the lattice key and a value that
// (re-planned here) suffices; the refinement keeps its angle margin; a geo scenario's errors
// name its own keys in metres; GDAL's own reason reaches the message for corrupt rasters while
// the host program's GDAL error handler stays in place; S or T off the raster says which and by
// how far; terrain.crs gives a CRS to a raster without one.
#include <cpl_error.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace {

using namespace uavplan;
using geo_test::data_file;
using geo_test::geo_scenario;
using nlohmann::json;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

PlanResult run_dp(const Problem& problem) { return make_planner("dp")->plan(problem, {}); }

// Flat ground at 0 km: eq. 1 with sin(x) - sin(x) and every other term switched off.
Scenario flat_scenario(const Extent& extent) {
  Scenario s = Scenario::paper();
  s.name = "flat";
  s.terrain.sine = {0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  s.terrain.extent = extent;
  s.threats = Threats{};
  return s;
}

// ----- boundary nodes -------------------------------------------------------------------------

// y_max = 0.3 = 3 h_y and z_max = 0.3 = 3 h_z, where 3 * 0.1 = 0.30000000000000004 in floating
// point; only the top level clears the terrain, and S and T sit on the map's edge, so the
// optimum runs along both bounds.
Scenario boundary_scenario() {
  Scenario s = flat_scenario({0.0, 2.0, 0.0, 0.3});
  s.start = {0.1, 0.3, 0.3};
  s.target = {1.9, 0.3, 0.3};
  s.lattice.h_x_km = 0.3;
  s.lattice.h_y_km = 0.1;
  s.lattice.h_z_km = 0.1;
  s.constraints.min_segment_km = 0.1;
  s.constraints.clearance_km = 0.25;
  s.constraints.z_max_km = 0.3;
  s.constraints.sampling_step_km = 0.05;
  return s;
}

TEST(BoundaryNodes, KmLayoutPlansAlongBothBounds) {
  ASSERT_GT(3 * 0.1, 0.3) << "the case needs a multiple that rounds past the bound";
  const Problem problem = Problem::build(boundary_scenario());
  const Lattice& lat = problem.lattice();
  const Extent ext = problem.terrain().extent();
  int on_edge = 0;
  for (int k = 0; k < lat.planes(); ++k) {
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const Vec3& p = lat.node(k, u);
      EXPECT_LE(p.y, ext.y_max_km) << "plane " << k << " node " << u;
      EXPECT_LE(p.z, 0.3) << "plane " << k << " node " << u;
      on_edge += p.y == ext.y_max_km && p.z == 0.3;
    }
  }
  EXPECT_GE(on_edge, lat.planes());  // every plane has its corner node, exactly on the bounds
  const PlanResult r = run_dp(problem);
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  ASSERT_TRUE(r.evaluation.feasible);
  for (const Vec3& p : r.nodes) {
    EXPECT_EQ(p.y, 0.3);
    EXPECT_EQ(p.z, 0.3);
  }
}

TEST(BoundaryNodes, EvaluatorJudgesWithTheSameTolerance) {
  const Problem problem = Problem::build(boundary_scenario());
  Trajectory t = run_dp(problem).nodes;
  ASSERT_GE(t.size(), 3u);
  Trajectory inside = t, outside = t;
  inside[2].z = 0.3 + 0.5 * kBoundaryToleranceKm;
  inside[2].y = 0.3 + 0.5 * kBoundaryToleranceKm;
  EXPECT_TRUE(evaluate(problem, inside).feasible) << evaluate(problem, inside).violations.size();
  outside[2].z = 0.3 + 10 * kBoundaryToleranceKm;
  const Evaluation e = evaluate(problem, outside);
  ASSERT_FALSE(e.feasible);
  EXPECT_EQ(e.violations.front().kind, ConstraintKind::altitude);
  outside = t;
  outside[2].y = 0.3 + 10 * kBoundaryToleranceKm;
  EXPECT_EQ(evaluate(problem, outside).violations.front().kind, ConstraintKind::off_map);
}

TEST(BoundaryNodes, GeoLayoutCorridorAndCeilingOnMultiples) {
  UAVPLAN_REQUIRE_DATA();
  // Half-width 600 m = 3 x 200 m and z_max 3900 m = 39 x 100 m; 39 * 0.1 km rounds past 3.9.
  json j = geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 3900);
  j["lattice"]["h_z_m"] = 100;
  ASSERT_GT(39 * 0.1, 3900 * 1e-3);
  const Problem problem = Problem::build(scenario_from_json(j));
  const Lattice& lat = problem.lattice();
  const Extent ext = problem.terrain().extent();
  const double z_max = problem.scenario().constraints.z_max_km;
  for (int k = 0; k < lat.planes(); ++k) {
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const Vec3& p = lat.node(k, u);
      ASSERT_TRUE(ext.contains(p.x, p.y)) << "plane " << k << " node " << u << " y " << p.y;
      ASSERT_LE(p.z, z_max) << "plane " << k << " node " << u;
    }
  }
  EXPECT_EQ(lat.level_max(), 39);
  const PlanResult r = run_dp(problem);
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_TRUE(r.evaluation.feasible);
}

// ----- lattice settings that cap the aircraft ---------------------------------------------------

TEST(LatticeCaps, WarnAndNameTheKeyWithAValueThatSuffices) {
  // One level of 0.1 km per 1 km plane twice: atan(0.2) = 11.31 deg against a 15 deg climb.
  Scenario s = flat_scenario({0.0, 10.0, 0.0, 2.0});
  s.start = {0.5, 1.0, 0.2};
  s.target = {9.5, 1.0, 0.2};
  s.lattice = {std::nullopt, 1.0, 0.5, 0.1, 2.0, 2.0};
  s.constraints.min_segment_km = 0.1;
  s.constraints.max_climb_deg = 15.0;
  s.constraints.z_max_km = 2.0;
  s.constraints.clearance_km = 0.1;
  ProblemOptions no_lattice;
  no_lattice.build_lattice = false;
  const Problem p = Problem::build(s, no_lattice);
  ASSERT_EQ(p.lattice_caps().size(), 1u);
  const LatticeCap& cap = p.lattice_caps().front();
  EXPECT_EQ(cap.kind, LatticeCap::Kind::climb);
  EXPECT_NEAR(cap.expressible_deg, std::atan(0.2) * 180.0 / M_PI, 1e-9);
  EXPECT_EQ(cap.lambda_needed, 3.0);           // ceil(tan 15 deg / 0.1) = 3 levels per plane
  EXPECT_NEAR(cap.step_needed, 0.134, 1e-12);  // tan 15 deg / 2, up to the metre
  ASSERT_EQ(p.warnings().size(), 1u);
  const std::string w = p.warnings().front();
  EXPECT_TRUE(has(w, "constraints.max_climb_deg = 15")) << w;
  EXPECT_TRUE(has(w, "lattice.lambda_z >= 3")) << w;
  EXPECT_TRUE(has(w, "lattice.h_z_km >= 0.134 km")) << w;
  // Each suggested value removes the cap.
  Scenario by_lambda = s, by_step = s;
  by_lambda.lattice.lambda_z = cap.lambda_needed;
  by_step.lattice.h_z_km = cap.step_needed;
  EXPECT_TRUE(Problem::build(by_lambda, no_lattice).lattice_caps().empty());
  EXPECT_TRUE(Problem::build(by_step, no_lattice).lattice_caps().empty());
  // The turn: two moves of at most 2 rows of 0.1 km per 1 km reach 2 atan(0.2) = 22.6 deg.
  Scenario narrow = by_lambda;
  narrow.lattice.h_y_km = 0.1;
  const Problem q = Problem::build(narrow, no_lattice);
  ASSERT_EQ(q.lattice_caps().size(), 1u);
  EXPECT_EQ(q.lattice_caps().front().kind, LatticeCap::Kind::turn);
  EXPECT_EQ(q.lattice_caps().front().lambda_needed, 5.0);  // ceil(tan 25 deg / 0.1)
  EXPECT_TRUE(has(q.warnings().front(), "lattice.lambda_y >= 5")) << q.warnings().front();
  // The result file carries them.
  const Problem built = Problem::build(s);
  EXPECT_EQ(result_to_json(built, run_dp(built)).at("warnings"), json(built.warnings()));
}

TEST(LatticeCaps, GeoWarningsUseTheGeoKeys) {
  UAVPLAN_REQUIRE_DATA();
  // 2 levels of 50 m per plane of about 400 m: about 14 deg against 30 (climb) and 25 (dive).
  const json j =
      geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 3800);
  ProblemOptions no_lattice;
  no_lattice.build_lattice = false;
  const Problem p = Problem::build(scenario_from_json(j), no_lattice);
  ASSERT_EQ(p.warnings().size(), 2u);
  EXPECT_TRUE(has(p.warnings()[0], "constraints.max_climb_deg")) << p.warnings()[0];
  EXPECT_TRUE(has(p.warnings()[1], "constraints.max_dive_deg")) << p.warnings()[1];
  for (const std::string& w : p.warnings()) {
    EXPECT_TRUE(has(w, "lattice.h_z_m >= ")) << w;
    EXPECT_FALSE(has(w, "_km")) << w;
  }
}

TEST(LatticeCaps, DiagnosisBlamesTheLatticeNotTheTerrain) {
  // A 1 km step in the ground between x = 3 and x = 4; the lattice climbs 0.2 km per plane
  // (11.3 deg) but the aircraft may climb 50 deg, so a steeper segment would clear the step.
  uavplan_test::TempDir dir("caps_step");
  const std::string path = dir.file("step.asc");
  std::string grid = "ncols 11\nnrows 3\nxllcorner -0.5\nyllcorner -0.5\ncellsize 1\n";
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c <= 10; ++c) grid += c <= 3 ? "0 " : "1 ";
    grid += "\n";
  }
  uavplan_test::write_text(path, grid);
  Scenario s = Scenario::paper();
  s.threats = Threats{};
  s.terrain.kind = TerrainKind::raster;
  s.terrain.raster_path = path;
  s.terrain.raster = RasterOptions{1.0, 1.0};
  s.start = {0.5, 1.0, 0.1};
  s.target = {9.5, 1.0, 0.1};
  s.lattice = {std::nullopt, 1.0, 0.5, 0.1, 2.0, 2.0};
  s.constraints.min_segment_km = 0.1;
  s.constraints.clearance_km = 0.1;
  s.constraints.z_max_km = 2.0;
  const Problem problem = Problem::build(s);
  ASSERT_EQ(problem.lattice_caps().size(), 1u);
  const LatticeCap cap = problem.lattice_caps().front();
  const PlanResult r = run_dp(problem);
  ASSERT_EQ(r.status, PlanStatus::infeasible);
  EXPECT_TRUE(has(r.message, "plane 4")) << r.message;
  EXPECT_TRUE(has(r.message, "the lattice settings, not the terrain")) << r.message;
  EXPECT_TRUE(has(r.message, "lattice.lambda_z >= 12")) << r.message;
  EXPECT_TRUE(has(r.message, "lattice.h_z_km >= 0.596 km")) << r.message;
  EXPECT_TRUE(has(r.message, "per plane spacing of 1 km")) << r.message;
  EXPECT_FALSE(has(r.message, "constraints.clearance_km =")) << r.message;
  EXPECT_FALSE(has(r.message, "constraints.z_max_km >=")) << r.message;
  // The values the diagnosis names are enough.
  Scenario by_lambda = s, by_step = s;
  by_lambda.lattice.lambda_z = cap.lambda_needed;
  by_step.lattice.h_z_km = cap.step_needed;
  for (const Scenario& fixed : {by_lambda, by_step}) {
    const PlanResult f = run_dp(Problem::build(fixed));
    EXPECT_EQ(f.status, PlanStatus::solved) << f.message;
    EXPECT_TRUE(f.evaluation.feasible);
  }
}

// ----- refinement angle margin ------------------------------------------------------------------

TEST(RefineMargin, RefinedAnglesStayInsideEveryLimit) {
  // The paper preset at a 15 deg climb limit: the refined optimum climbs at the limit.
  Scenario s = Scenario::paper();
  s.constraints.max_climb_deg = 15.0;
  const Problem problem = Problem::build(s);
  const PlanResult start = run_dp(problem);
  ASSERT_EQ(start.status, PlanStatus::solved) << start.message;
  RefineOptions with_margin;
  with_margin.angle_margin_deg = 0.5;
  RefineOptions on_limit = with_margin;
  on_limit.angle_margin_deg = 0.0;
  const RefineResult r = refine(problem, start.nodes, with_margin);
  const RefineResult r0 = refine(problem, start.nodes, on_limit);
  ASSERT_TRUE(r.evaluation.feasible);
  ASSERT_GT(r.improvement, 0.0) << r.message;  // the refined point, not the start
  // Solver tolerance: constraints are accepted at 1e-7 km of the modelled limit, which over a
  // segment of >= 1 km is below 1e-5 deg.
  constexpr double kTolDeg = 1e-5;
  EXPECT_LE(r.evaluation.max_turn_deg, 50.0 - 0.5 + kTolDeg);
  EXPECT_LE(r.evaluation.max_climb_deg, 15.0 - 0.5 + kTolDeg);  // climbs and dives
  // Without the margin the optimum climbs into the 0.5 deg the margin keeps free: it binds.
  EXPECT_GT(r0.evaluation.max_climb_deg, 15.0 - 0.5 + kTolDeg);
  EXPECT_LE(r0.evaluation.max_climb_deg, 15.0);
  // And the default keeps 0.01 deg.
  const RefineResult d = refine(problem, start.nodes);
  EXPECT_LE(d.evaluation.max_climb_deg, 15.0 - 0.01 + kTolDeg);
}

TEST(RefineMargin, BadMarginNamesTheField) {
  const Problem problem = Problem::build(boundary_scenario());
  const Trajectory t = run_dp(problem).nodes;
  for (double bad : {-0.1, std::nan(""), 50.0}) {
    RefineOptions o;
    o.angle_margin_deg = bad;
    try {
      refine(problem, t, o);
      ADD_FAILURE() << bad;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "refine.angle_margin_deg") << e.what();
      if (bad == 50.0) EXPECT_TRUE(has(e.what(), "constraints.max_turn_deg = 50")) << e.what();
    }
  }
}

TEST(RefineMargin, CommandLineRefusesABadMarginBeforePlanning) {
  uavplan_test::TempDir dir("margin_cli");
  const std::string err = dir.file("err.txt");
  const std::string cmd = std::string("'") + UAVPLAN_CLI +
                          "' plan --quiet --refine --refine-angle-margin-deg -1 2>'" + err + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(err);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(has(text, "refine.angle_margin_deg: -1")) << text;
  EXPECT_FALSE(has(text, "warning:")) << "refused after building the problem: " << text;
}

// ----- geo errors in geo terms ------------------------------------------------------------------

template <typename Edit>
void expect_geo_error(Edit edit, const std::string& field) {
  json j = geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 3800);
  edit(j);
  try {
    ProblemOptions o;
    o.build_lattice = false;
    Problem::build(scenario_from_json(j), o);
    ADD_FAILURE() << "accepted: " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << e.what();
    EXPECT_FALSE(has(e.what(), "_km")) << e.what();
  }
}

TEST(GeoErrors, NameTheGeoKeysInMetres) {
  UAVPLAN_REQUIRE_DATA();
  expect_geo_error([](json& j) { j["constraints"]["clearance_m"] = -5; },
                   "constraints.clearance_m");
  expect_geo_error([](json& j) { j["constraints"]["z_max_m"] = -1; }, "constraints.z_max_m");
  expect_geo_error([](json& j) { j["constraints"]["min_segment_m"] = -1; },
                   "constraints.min_segment_m");
  expect_geo_error([](json& j) { j["constraints"]["sampling_step_m"] = 0; },
                   "constraints.sampling_step_m");
  expect_geo_error([](json& j) { j["lattice"]["h_y_m"] = -200; }, "lattice.h_y_m");
  expect_geo_error([](json& j) { j["lattice"]["h_z_m"] = 0; }, "lattice.h_z_m");
  expect_geo_error([](json& j) { j["lattice"]["n"] = 2; }, "lattice.n");
  // Rules checked after the conversion: a step longer than S-T, a ceiling below S.
  expect_geo_error([](json& j) { j["lattice"]["h_x_m"] = 100000; }, "lattice.h_x_m");
  expect_geo_error([](json& j) { j["constraints"]["z_max_m"] = 2000; }, "start");
  json j = geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49, 40.15, 2000);
  try {
    ProblemOptions o;
    o.build_lattice = false;
    Problem::build(scenario_from_json(j), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(has(e.what(), "constraints.z_max_m = 2000 m")) << e.what();
    EXPECT_TRUE(has(e.what(), "start.alt_m")) << e.what();
  }
}

// ----- GDAL's own reasons; the host's handler ---------------------------------------------------

int g_host_calls = 0;
void CPL_STDCALL host_handler(CPLErr, CPLErrorNum, const char*) { ++g_host_calls; }

std::string load_error(const json& scenario) {
  try {
    ProblemOptions o;
    o.build_lattice = false;
    Problem::build(scenario_from_json(scenario), o);
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "terrain.path") << e.what();
    return e.what();
  }
  ADD_FAILURE() << "accepted";
  return "";
}

// A GeoTIFF (geographic, 200 x 200 cells of 0.0005 deg over (10, 45)) written with GDAL.
void write_geotiff(const std::string& path) {
  GDALAllRegister();
  GDALDriver* gtiff = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(gtiff, nullptr);
  GDALDataset* ds = gtiff->Create(path.c_str(), 200, 200, 1, GDT_Float32, nullptr);
  ASSERT_NE(ds, nullptr);
  double gt[6] = {10.0, 0.0005, 0.0, 45.1, 0.0, -0.0005};
  ds->SetGeoTransform(gt);
  OGRSpatialReference wgs;
  wgs.SetWellKnownGeogCS("WGS84");
  ds->SetSpatialRef(&wgs);
  std::vector<float> z(200 * 200);
  for (std::size_t i = 0; i < z.size(); ++i) z[i] = 300.0f + static_cast<float>(i % 200);
  EXPECT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, 200, 200, z.data(), 200, 200,
                                           GDT_Float32, 0, 0, nullptr),
            CE_None);
  GDALClose(ds);
}

TEST(GdalReasons, CorruptRastersSayWhyAndTheHostHandlerStays) {
  // The host program's handler, installed before the library's first GDAL call.
  CPLSetErrorHandler(host_handler);
  uavplan_test::TempDir dir("gdal_reasons");
  const std::string tif = dir.file("cut.tif");
  write_geotiff(tif);
  // Truncated: the header and directory survive, most strips do not.
  std::filesystem::resize_file(tif, std::filesystem::file_size(tif) * 2 / 5);
  const json over_tif = geo_scenario(tif, 10.02, 45.03, 10.06, 45.05, 1500);
  const std::string cut = load_error(over_tif);
  EXPECT_TRUE(has(cut, "TIFF")) << cut;  // GDAL's GTiff driver's words, not ours
  EXPECT_FALSE(has(cut, "GDAL gave no reason")) << cut;
  // An .hgt of the wrong size and an ASCII grid with a broken header.
  const std::string hgt = dir.file("N45E010.hgt");
  uavplan_test::write_text(hgt, std::string(1000, '\x07'));
  const std::string hgt_error = load_error(geo_scenario(hgt, 10.2, 45.2, 10.3, 45.3, 1500));
  EXPECT_TRUE(has(hgt_error, "not recognized as")) << hgt_error;
  const std::string asc = dir.file("broken.asc");
  uavplan_test::write_text(
      asc, "ncols 4\nnrows four\nxllcorner 10\nyllcorner 45\ncellsize 0.01\n1 2 3 4\n");
  const std::string asc_error = load_error(geo_scenario(asc, 10.01, 45.01, 10.02, 45.02, 1500));
  EXPECT_FALSE(has(asc_error, "GDAL gave no reason")) << asc_error;
  EXPECT_FALSE(asc_error.ends_with(": ")) << asc_error;
  // The library captured its messages without calling the host's handler, and left it in place.
  EXPECT_EQ(g_host_calls, 0);
  CPLError(CE_Warning, CPLE_AppDefined, "probe from the host program");
  EXPECT_EQ(g_host_calls, 1);
  CPLSetErrorHandler(nullptr);
}

// ----- S or T outside the raster ----------------------------------------------------------------

TEST(OutsideRaster, NamesTheEndpointTheEdgeAndTheDistance) {
  UAVPLAN_REQUIRE_DATA();
  // The Boulder grid's westmost cell centres lie at lon -105.56; -105.60 is 0.04 deg (3.40 km at
  // lat 40.12) west of them.
  const std::string asc = data_file("srtmgl3_boulder_co.asc");
  auto error_of = [](const json& j) {
    try {
      Problem::build(scenario_from_json(j));
    } catch (const InputError& e) {
      return std::make_pair(e.field(), std::string(e.what()));
    }
    return std::make_pair(std::string(), std::string("accepted"));
  };
  const auto [field, what] = error_of(geo_scenario(asc, -105.60, 40.12, -105.49, 40.15, 3800));
  EXPECT_EQ(field, "start") << what;
  EXPECT_TRUE(has(what, "lon_deg = -105.6")) << what;
  EXPECT_TRUE(has(what, "beyond its west edge")) << what;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(what, m, std::regex("([0-9]+) m beyond"))) << what;
  const double expected = geo_test::metres_apart(-105.60, 40.12, -105.56, 40.12);
  EXPECT_NEAR(std::stod(m[1]), expected, 0.01 * expected) << what;
  const auto [field_t, what_t] = error_of(geo_scenario(asc, -105.53, 40.12, -105.49, 40.25, 3800));
  EXPECT_EQ(field_t, "target") << what_t;
  EXPECT_TRUE(has(what_t, "beyond its north edge")) << what_t;
}

// ----- terrain.crs ------------------------------------------------------------------------------

// An ESRI ASCII grid in UTM zone 13N (EPSG:32613) without .prj: 60 x 60 cells of 30 m, gentle
// hills around 1600 m. S and T are placed by OGR, independently of the library.
struct UtmGrid {
  std::string path;
  double lon_s, lat_s, lon_t, lat_t;
};

UtmGrid write_utm_grid(const uavplan_test::TempDir& dir) {
  UtmGrid g;
  g.path = dir.file("utm.asc");
  std::string text = "ncols 60\nnrows 60\nxllcorner 476000\nyllcorner 4440000\ncellsize 30\n";
  for (int r = 0; r < 60; ++r) {
    for (int c = 0; c < 60; ++c) {
      text += std::to_string(1600.0 + 20.0 * std::sin(0.2 * c) + 15.0 * std::cos(0.15 * r)) + " ";
    }
    text += "\n";
  }
  uavplan_test::write_text(g.path, text);
  OGRSpatialReference utm, wgs;
  utm.importFromEPSG(32613);
  wgs.SetWellKnownGeogCS("WGS84");
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  wgs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> t(OGRCreateCoordinateTransformation(&utm, &wgs));
  double x[2] = {476450, 477350}, y[2] = {4440500, 4441300};
  EXPECT_TRUE(t->Transform(2, x, y));
  g.lon_s = x[0], g.lat_s = y[0], g.lon_t = x[1], g.lat_t = y[1];
  return g;
}

json utm_scenario(const UtmGrid& g) {
  json j = geo_scenario(g.path, g.lon_s, g.lat_s, g.lon_t, g.lat_t, 2000);
  j["frame"]["corridor_half_width_m"] = 300;
  j["lattice"]["h_x_m"] = 200;
  j["lattice"]["h_y_m"] = 100;
  j["lattice"]["h_z_m"] = 20;
  j["constraints"]["min_segment_m"] = 100;
  return j;
}

TEST(TerrainCrs, GivesARasterWithoutCrsOne) {
  uavplan_test::TempDir dir("terrain_crs");
  const UtmGrid g = write_utm_grid(dir);
  json j = utm_scenario(g);
  // Without terrain.crs: refused, pointing at the key.
  EXPECT_TRUE(has(load_error(j), "terrain.crs")) << load_error(j);
  for (const char* crs : {"EPSG:32613", "+proj=utm +zone=13 +datum=WGS84 +units=m +no_defs"}) {
    j["terrain"]["crs"] = crs;
    const Problem problem = Problem::build(scenario_from_json(j));
    EXPECT_TRUE(problem.geo_raster_info().crs_from_scenario) << crs;
    EXPECT_TRUE(has(problem.geo_raster_info().source_crs, "+zone=13")) << crs;
    const PlanResult r = run_dp(problem);
    EXPECT_EQ(r.status, PlanStatus::solved) << crs << ": " << r.message;
    EXPECT_EQ(result_to_json(problem, r).at("geo").at("raster").at("crs_from_scenario"), true);
  }
  // The scenario writer keeps the key.
  EXPECT_EQ(scenario_to_json(scenario_from_json(j))["terrain"]["crs"].get<std::string>(),
            j["terrain"]["crs"].get<std::string>());
}

TEST(TerrainCrs, BadOrConflictingCrsNamesTheKey) {
  uavplan_test::TempDir dir("terrain_crs_bad");
  const UtmGrid g = write_utm_grid(dir);
  auto field_of = [](const json& j) {
    try {
      ProblemOptions o;
      o.build_lattice = false;
      Problem::build(scenario_from_json(j), o);
    } catch (const InputError& e) {
      return std::string(e.field());
    }
    return std::string("accepted");
  };
  json j = utm_scenario(g);
  for (const json& bad : {json("not a crs"), json("EPSG:999999"), json(""), json(32613)}) {
    j["terrain"]["crs"] = bad;
    EXPECT_EQ(field_of(j), "terrain.crs") << bad.dump();
  }
  // A raster that declares its own CRS: the same one is accepted, a different one refused.
  const std::string tif = dir.file("wgs84.tif");
  write_geotiff(tif);
  json over_tif = geo_scenario(tif, 10.02, 45.03, 10.06, 45.05, 1500);
  over_tif["terrain"]["crs"] = "EPSG:32613";
  EXPECT_EQ(field_of(over_tif), "terrain.crs");
  over_tif["terrain"]["crs"] = "+proj=longlat +datum=WGS84 +no_defs";
  EXPECT_EQ(field_of(over_tif), "accepted");
}

}  // namespace
