// Missions out: a trajectory planned over real terrain (SRTM ESRI ASCII grid, Boulder) exported
// in all five formats through `uavplan export`, each read back with an independent reader (OGR
// for KML and GeoJSON, a JSON parse with QGroundControl's field names, the WPL line grammar, a
// plain CSV split) and compared with the nodes, converted with an independent OGR inverse of the
// stated frame: positions and altitudes within 1 m, the altitude frame as requested.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>
#include <sys/wait.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "geo_test_util.hpp"
#include "test_util.hpp"

namespace {

using geo_test::data_file;
using nlohmann::json;
using uavplan_test::TempDir;

struct Expected {
  double lon, lat, alt, ground;
};

int run(const std::string& args) {
  const int status = std::system((std::string(UAVPLAN_CLI) + " " + args + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Export : public ::testing::Test {
 protected:
  void SetUp() override {
    UAVPLAN_REQUIRE_DATA();
    dir_ = std::make_unique<TempDir>("export");
    const json sc = geo_test::geo_scenario(data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12,
                                           -105.49, 40.15, 3800);
    std::ofstream(dir_->file("s.json")) << sc.dump(2);
    result_ = dir_->file("r.json");
    ASSERT_EQ(run("plan --quiet --threads 1 --scenario " + dir_->file("s.json") + " --out " + result_), 0);
    const json r = json::parse(slurp(result_));
    geo_test::IndependentFrame frame(r["geo"]["frame"]);
    for (std::size_t i = 0; i < r["nodes"].size(); ++i) {
      Expected e;
      frame.to_lonlat(r["nodes"][i][0], r["nodes"][i][1], e.lon, e.lat);
      e.alt = r["nodes"][i][2].get<double>() * 1000.0;
      e.ground = r["geo"]["nodes"][i]["ground_m"];
      expected_.push_back(e);
    }
    ASSERT_GE(expected_.size(), 3u);
  }
  std::string out(const std::string& name) { return dir_->file(name); }
  void near(std::size_t i, double lon, double lat, double alt) {
    ASSERT_LT(i, expected_.size());
    EXPECT_LT(geo_test::metres_apart(lon, lat, expected_[i].lon, expected_[i].lat), 1.0) << i;
    EXPECT_NEAR(alt, expected_[i].alt, 1.0) << i;
  }
  // OGR read-back of a 3-D LineString (KML, GeoJSON).
  void check_ogr(const std::string& path) {
    GDALAllRegister();
    std::unique_ptr<GDALDataset> ds(
        static_cast<GDALDataset*>(GDALOpenEx(path.c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr)));
    ASSERT_TRUE(ds) << path;
    OGRLayer* layer = ds->GetLayer(0);
    ASSERT_NE(layer, nullptr);
    std::unique_ptr<OGRFeature> f(layer->GetNextFeature());
    ASSERT_TRUE(f);
    const OGRGeometry* g = f->GetGeometryRef();
    ASSERT_NE(g, nullptr);
    ASSERT_EQ(wkbFlatten(g->getGeometryType()), wkbLineString);
    ASSERT_TRUE(g->Is3D());
    const OGRLineString* line = g->toLineString();
    ASSERT_EQ(static_cast<std::size_t>(line->getNumPoints()), expected_.size());
    for (int i = 0; i < line->getNumPoints(); ++i) near(i, line->getX(i), line->getY(i), line->getZ(i));
  }
  std::unique_ptr<TempDir> dir_;
  std::string result_;
  std::vector<Expected> expected_;
};

TEST_F(Export, Kml) {
  ASSERT_EQ(run("export " + result_ + " --format kml --out " + out("m.kml")), 0);
  check_ogr(out("m.kml"));
  EXPECT_NE(slurp(out("m.kml")).find("<altitudeMode>absolute</altitudeMode>"), std::string::npos);
}

TEST_F(Export, GeoJson) {
  ASSERT_EQ(run("export " + result_ + " --format geojson --out " + out("m.geojson")), 0);
  check_ogr(out("m.geojson"));
}

TEST_F(Export, QgcPlanAmslAndRelative) {
  for (const std::string mode : {"amsl", "relative"}) {
    const std::string f = out("m_" + mode + ".plan");
    ASSERT_EQ(run("export " + result_ + " --format qgc --altitude " + mode + " --out " + f), 0);
    const json plan = json::parse(slurp(f));
    EXPECT_EQ(plan["fileType"], "Plan");
    EXPECT_EQ(plan["groundStation"], "QGroundControl");
    const json& home = plan["mission"]["plannedHomePosition"];
    EXPECT_NEAR(home[2].get<double>(), expected_[0].ground, 1.0);
    const json& items = plan["mission"]["items"];
    ASSERT_EQ(items.size(), expected_.size());
    for (std::size_t i = 0; i < items.size(); ++i) {
      const json& it = items[i];
      EXPECT_EQ(it["type"], "SimpleItem");
      EXPECT_EQ(it["command"], 16);  // MAV_CMD_NAV_WAYPOINT
      EXPECT_EQ(it["frame"], mode == "amsl" ? 0 : 3);  // MAV_FRAME_GLOBAL / _RELATIVE_ALT
      const double lat = it["params"][4], lon = it["params"][5], alt = it["params"][6];
      near(i, lon, lat, mode == "amsl" ? alt : alt + expected_[0].ground);
    }
  }
}

// The scenario's no-fly cylinders become QGC geofence exclusion circles (lat, lon order, metres).
TEST_F(Export, QgcGeofenceFromNoFlyCylinders) {
  json r = json::parse(slurp(result_));
  EXPECT_TRUE(r["scenario"]["threats"]["no_fly_cylinders"].empty());
  {
    const std::string f = out("none.plan");
    ASSERT_EQ(run("export " + result_ + " --format qgc --out " + f), 0);
    EXPECT_TRUE(json::parse(slurp(f))["geoFence"]["circles"].empty());
  }
  r["scenario"]["threats"]["no_fly_cylinders"] = {
      {{"lon_deg", -105.52}, {"lat_deg", 40.13}, {"radius_m", 150.0}},
      {{"lon_deg", -105.50}, {"lat_deg", 40.14}, {"radius_m", 80.0}, {"floor_m", 2000.0}}};
  const std::string with = out("with_cylinders.json");
  std::ofstream(with) << r.dump();
  const std::string f = out("fence.plan");
  ASSERT_EQ(run("export " + with + " --format qgc --out " + f), 0);
  const json fence = json::parse(slurp(f))["geoFence"];
  EXPECT_EQ(fence["version"], 2);
  ASSERT_EQ(fence["circles"].size(), 2u);
  const json& c0 = fence["circles"][0];
  EXPECT_EQ(c0["inclusion"], false);
  EXPECT_EQ(c0["version"], 1);
  EXPECT_DOUBLE_EQ(c0["circle"]["center"][0].get<double>(), 40.13);
  EXPECT_DOUBLE_EQ(c0["circle"]["center"][1].get<double>(), -105.52);
  EXPECT_DOUBLE_EQ(c0["circle"]["radius"].get<double>(), 150.0);
  EXPECT_DOUBLE_EQ(fence["circles"][1]["circle"]["radius"].get<double>(), 80.0);
  // A malformed cylinder is bad input naming it.
  r["scenario"]["threats"]["no_fly_cylinders"][1].erase("radius_m");
  std::ofstream(with, std::ios::trunc) << r.dump();
  EXPECT_EQ(run("export " + with + " --format qgc --out " + f), 2);
}

TEST_F(Export, WplGrammar) {
  ASSERT_EQ(run("export " + result_ + " --format wpl --out " + out("m.waypoints")), 0);
  std::istringstream in(slurp(out("m.waypoints")));
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line, "QGC WPL 110");
  const std::regex row(
      R"(^(\d+)\t([01])\t(\d+)\t(\d+)\t([-\d.]+)\t([-\d.]+)\t([-\d.]+)\t([-\d.]+)\t([-\d.]+)\t([-\d.]+)\t([-\d.]+)\t([01])$)");
  int index = 0;
  while (std::getline(in, line)) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, row)) << line;
    EXPECT_EQ(std::stoi(m[1]), index);
    EXPECT_EQ(std::stoi(m[3]), 0);  // AMSL
    if (index == 0) {
      EXPECT_NEAR(std::stod(m[11]), expected_[0].ground, 1.0);  // home on the ground under S
    } else {
      near(index - 1, std::stod(m[10]), std::stod(m[9]), std::stod(m[11]));
    }
    ++index;
  }
  EXPECT_EQ(index, static_cast<int>(expected_.size()) + 1);
}

TEST_F(Export, Csv) {
  ASSERT_EQ(run("export " + result_ + " --format csv --out " + out("m.csv")), 0);
  std::istringstream in(slurp(out("m.csv")));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "lon_deg,lat_deg,alt_amsl_m,agl_m,heading_deg,leg_length_m");
  std::size_t i = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 6u) << line;
    near(i, std::stod(f[0]), std::stod(f[1]), std::stod(f[2]));
    EXPECT_NEAR(std::stod(f[3]), expected_[i].alt - expected_[i].ground, 1.0);
    if (i + 1 < expected_.size()) {
      const double h = std::stod(f[4]), len = std::stod(f[5]);
      EXPECT_GE(h, 0.0);
      EXPECT_LT(h, 360.0);
      const double horiz = geo_test::metres_apart(expected_[i].lon, expected_[i].lat,
                                                  expected_[i + 1].lon, expected_[i + 1].lat);
      EXPECT_NEAR(len, std::hypot(horiz, expected_[i + 1].alt - expected_[i].alt), 1.0);
    } else {
      EXPECT_TRUE(f[4].empty() && f[5].empty());
    }
    ++i;
  }
  EXPECT_EQ(i, expected_.size());
}

TEST_F(Export, NonGeoResultIsBadInput) {
  const std::string r = out("paper.json");
  ASSERT_EQ(run("plan --quiet --n 5 --threads 1 --out " + r), 0);
  EXPECT_EQ(run("export " + r + " --format kml --out " + out("x.kml")), 2);
  EXPECT_EQ(run("export " + out("missing.json") + " --format kml --out " + out("x.kml")), 2);
}

}  // namespace
