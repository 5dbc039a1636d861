// Vertical datums: a mission over an SRTM DEM (heights above the EGM96 geoid) written for an
// autopilot that takes altitudes above the WGS 84 ellipsoid. Each exported altitude is compared,
// within 1 cm, with PROJ's own transformation of the planned EGM96 altitude taken another way
// (OGR's CoordinateTransformation from the compound CRS EPSG:4326+5773 to EPSG:4979, which picks
// its operation from PROJ's database, against the library's explicit vgridshift pipeline); each
// export passes `eval` with the same scenario (converted back), a file stating another datum is
// refused, every file states its datum, unknown datums and a missing grid are clear errors.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "geo_test_util.hpp"
#include "test_util.hpp"

namespace {

using geo_test::data_file;
using nlohmann::json;
using uavplan_test::TempDir;

using uavplan_test::CliRun;
using uavplan_test::read_text;
using uavplan_test::run_cli;

// PROJ through OGR, from an EGM96 height to the WGS 84 ellipsoidal height at lon/lat.
double independent_ellipsoidal_m(double lon, double lat, double egm96_m) {
  OGRSpatialReference from, to;
  EXPECT_EQ(from.SetFromUserInput("EPSG:4326+5773"), OGRERR_NONE);
  EXPECT_EQ(to.importFromEPSG(4979), OGRERR_NONE);
  from.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  to.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&from, &to));
  EXPECT_TRUE(ct);
  double x = lon, y = lat, z = egm96_m;
  EXPECT_TRUE(ct && ct->Transform(1, &x, &y, &z));
  return z;
}

class VerticalDatum : public ::testing::Test {
 protected:
  void SetUp() override {
    UAVPLAN_REQUIRE_DATA();
    GDALAllRegister();
    dir_ = std::make_unique<TempDir>("datum");
    base_ = geo_test::geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12, -105.49,
                                   40.15, 3800);
    base_["terrain"]["vertical_datum"] = "egm96";
    json ell = base_;
    ell["mission"] = {{"altitude_datum", "ellipsoid"}};
    egm_ = write("egm.json", base_);
    ell_ = write("ell.json", ell);
    result_ = dir_->file("r.json");
    const CliRun r = run_cli(*dir_, "plan --threads 1 --scenario " + ell_ + " --out " + result_);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    plan_out_ = r.out;
    result_json_ = json::parse(read_text(result_));
    geo_test::IndependentFrame frame(result_json_["geo"]["frame"]);
    for (const auto& n : result_json_["nodes"]) {
      double lon, lat;
      frame.to_lonlat(n[0], n[1], lon, lat);
      const double egm = n[2].get<double>() * 1e3;
      expected_.push_back({lon, lat, independent_ellipsoidal_m(lon, lat, egm), egm});
    }
    ASSERT_GE(expected_.size(), 3u);
  }
  std::string write(const std::string& name, const json& j) {
    const std::string path = dir_->file(name);
    std::ofstream(path) << j.dump(2);
    return path;
  }
  struct Node {
    double lon, lat, ellipsoid_m, egm96_m;
  };
  std::unique_ptr<TempDir> dir_;
  json base_, result_json_;
  std::string egm_, ell_, result_, plan_out_;
  std::vector<Node> expected_;
};

TEST_F(VerticalDatum, TheIndependentPathUsesTheGeoid) {
  // Boulder lies where the EGM96 geoid is about 15 m below the ellipsoid: a transformation that
  // fell back to PROJ's ballpark (N = 0) would make the comparisons below vacuous.
  for (const Node& n : expected_) EXPECT_LT(n.ellipsoid_m - n.egm96_m, -10.0);
}

TEST_F(VerticalDatum, ExportedAltitudesMatchPROJWithinOneCentimetre) {
  const json& g = result_json_["geo"];
  EXPECT_EQ(g["vertical_datum"]["dem"], "egm96");
  EXPECT_EQ(g["vertical_datum"]["mission"], "ellipsoid");
  for (std::size_t i = 0; i < expected_.size(); ++i) {
    EXPECT_NEAR(g["nodes"][i]["alt_mission_m"].get<double>(), expected_[i].ellipsoid_m, 0.01);
  }
  EXPECT_NE(plan_out_.find("mission altitudes above the WGS 84 ellipsoid"), std::string::npos)
      << plan_out_;
  // QGC plan (AMSL frame, altitudes as the mission datum states them) and its own statement.
  ASSERT_EQ(
      run_cli(*dir_, "export " + result_ + " --format qgc --out " + dir_->file("m.plan")).code, 0);
  const json plan = json::parse(read_text(dir_->file("m.plan")));
  EXPECT_EQ(plan["uavplan"]["altitude_datum"], "ellipsoid");
  std::size_t k = 0;
  for (const auto& it : plan["mission"]["items"]) {
    if (it["command"] != 16) continue;
    ASSERT_LT(k, expected_.size());
    EXPECT_NEAR(it["params"][6].get<double>(), expected_[k].ellipsoid_m, 0.01) << k;
    ++k;
  }
  EXPECT_EQ(k, expected_.size());
  // CSV: the column names the datum.
  ASSERT_EQ(run_cli(*dir_, "export " + result_ + " --format csv --out " + dir_->file("m.csv")).code,
            0);
  std::istringstream csv(read_text(dir_->file("m.csv")));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("lon,lat,alt_ellipsoid_m,", 0), 0u) << line;
  for (k = 0; std::getline(csv, line); ++k) {
    std::stringstream ss(line);
    std::string cell[3];
    for (auto& c : cell) std::getline(ss, c, ',');
    ASSERT_LT(k, expected_.size());
    EXPECT_NEAR(std::stod(cell[2]), expected_[k].ellipsoid_m, 0.01) << k;
  }
  // GeoJSON, read with OGR: z and the property.
  ASSERT_EQ(
      run_cli(*dir_, "export " + result_ + " --format geojson --out " + dir_->file("m.geojson"))
          .code,
      0);
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(
      GDALOpenEx(dir_->file("m.geojson").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
  ASSERT_TRUE(ds);
  std::unique_ptr<OGRFeature> f(ds->GetLayer(0)->GetNextFeature());
  ASSERT_TRUE(f);
  EXPECT_STREQ(f->GetFieldAsString("altitude_datum"), "ellipsoid");
  const OGRLineString* ls = f->GetGeometryRef()->toLineString();
  ASSERT_EQ(static_cast<std::size_t>(ls->getNumPoints()), expected_.size());
  for (int i = 0; i < ls->getNumPoints(); ++i) {
    EXPECT_NEAR(ls->getZ(i), expected_[i].ellipsoid_m, 0.01) << i;
  }
  ASSERT_EQ(run_cli(*dir_, "export " + result_ + " --format kml --out " + dir_->file("m.kml")).code,
            0);
  EXPECT_NE(read_text(dir_->file("m.kml")).find("WGS 84 ellipsoid"), std::string::npos);
}

TEST_F(VerticalDatum, EvalConvertsBackByTheSameRule) {
  const double cost = result_json_["evaluation"]["cost"].get<double>();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"qgc", "m.plan"},        {"qgc --altitude relative", "rel.plan"},
      {"wpl", "m.waypoints"},   {"wpl --altitude relative", "rel.waypoints"},
      {"geojson", "m.geojson"}, {"csv", "m.csv"}};
  for (const auto& [format, file] : cases) {
    ASSERT_EQ(
        run_cli(*dir_, "export " + result_ + " --format " + format + " --out " + dir_->file(file))
            .code,
        0)
        << format;
    const std::string e = dir_->file(file + ".json");
    const CliRun r =
        run_cli(*dir_, "eval " + dir_->file(file) + " --scenario " + ell_ + " --json " + e);
    ASSERT_EQ(r.code, 0) << format << r.out << r.err;
    const json ev = json::parse(read_text(e));
    EXPECT_NEAR(ev["cost"].get<double>(), cost, 1e-6 * cost) << format;
    EXPECT_NE(r.out.find("converted to the DEM's the EGM96 geoid"), std::string::npos) << r.out;
  }
  // A file that states its datum is refused by a scenario expecting another (the geoid's 15 m
  // would otherwise go unnoticed).
  for (const char* file : {"m.plan", "m.geojson", "m.csv"}) {
    const CliRun r = run_cli(*dir_, "eval " + dir_->file(file) + " --scenario " + egm_);
    EXPECT_EQ(r.code, 2) << file << r.out << r.err;
    EXPECT_NE(r.err.find("mission.altitude_datum"), std::string::npos) << r.err;
  }
}

TEST_F(VerticalDatum, WithoutAMissionDatumNothingIsConverted) {
  const std::string r = dir_->file("egm.json.out");
  ASSERT_EQ(run_cli(*dir_, "plan --threads 1 --scenario " + egm_ + " --out " + r).code, 0);
  const json j = json::parse(read_text(r));
  EXPECT_EQ(j["geo"]["vertical_datum"]["mission"], "egm96");
  EXPECT_FALSE(j["geo"]["nodes"][0].contains("alt_mission_m"));
  ASSERT_EQ(run_cli(*dir_, "export " + r + " --format csv --out " + dir_->file("e.csv")).code, 0);
  std::istringstream csv(read_text(dir_->file("e.csv")));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line.rfind("lon,lat,alt_amsl_m,", 0), 0u);
  std::getline(csv, line);
  std::stringstream ss(line);
  std::string cell[3];
  for (auto& c : cell) std::getline(ss, c, ',');
  EXPECT_NEAR(std::stod(cell[2]), expected_[0].egm96_m, 0.01);
}

TEST_F(VerticalDatum, UnknownDatumsAndAMissionDatumWithoutTheDEMsAreRefused) {
  json bad = base_;
  bad["terrain"]["vertical_datum"] = "egm2008";
  CliRun r = run_cli(*dir_, "plan --scenario " + write("bad1.json", bad));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("terrain.vertical_datum"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\"egm96\""), std::string::npos) << r.err;
  bad = base_;
  bad["terrain"].erase("vertical_datum");
  bad["mission"] = {{"altitude_datum", "ellipsoid"}};
  r = run_cli(*dir_, "plan --scenario " + write("bad2.json", bad));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("mission.altitude_datum"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("terrain.vertical_datum"), std::string::npos) << r.err;
}

TEST_F(VerticalDatum, AMissingGridIsAClearError) {
  // PROJ's database without the grid: the frame still works, the geoid cannot be read.
  const std::string data = dir_->file("proj_data");
  std::filesystem::create_directory(data);
  const char* candidates[] = {"/usr/share/proj/proj.db"};
  std::filesystem::copy_file(candidates[0], data + "/proj.db");
  const std::string env = "PROJ_DATA=" + data + " PROJ_LIB=" + data;
  const CliRun r = run_cli(*dir_, "plan --threads 1 --scenario " + ell_, env);
  EXPECT_EQ(r.code, 5) << r.out << r.err;
  EXPECT_NE(r.err.find("egm96_15.gtx"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("proj-data"), std::string::npos) << r.err;
  // The same scenario without a mission datum needs no grid.
  EXPECT_EQ(run_cli(*dir_, "plan --threads 1 --scenario " + egm_, env).code, 0);
}

}  // namespace
