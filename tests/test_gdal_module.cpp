// GDAL out of the start-up path: the CLI reaches GDAL only through libuavplan_gdal.so, opened on
// first use (src/terrain/detail/gdal_backend.hpp). Checked on the whole process, as the dynamic
// loader reports it (LD_DEBUG=libs): planning the paper preset loads neither the module nor
// libgdal, a raster scenario loads both (so the check can see a load), and a module that is
// missing or broken is a clear error (exit 5, the paths tried, dlerror's reason) on a raster
// scenario while the paper preset still plans without it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "geo_test_util.hpp"
#include "test_util.hpp"

namespace {

using geo_test::data_file;
using uavplan_test::run_cli;
using uavplan_test::TempDir;

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A small geo scenario over the Boulder tile (the one tests/test_geo.cpp plans), written to dir.
std::string boulder_scenario(const TempDir& dir) {
  const std::string path = dir.file("boulder.json");
  uavplan_test::write_text(path, geo_test::geo_scenario(data_file("srtmgl3_boulder_co.asc"),
                                                        -105.53, 40.12, -105.49, 40.15, 3800)
                                     .dump());
  return path;
}

TEST(GdalModule, PaperPresetPlanLoadsNoGdal) {
  TempDir dir("gdal_paper");
  const auto r = run_cli(dir, "plan --quiet --preset paper", "LD_DEBUG=libs");
  ASSERT_EQ(r.code, 0) << r.err;
  // The loader did report (LD_DEBUG honoured), so the absence below means something.
  ASSERT_TRUE(has(r.err, "calling init:")) << r.err.substr(0, 2000);
  EXPECT_FALSE(has(r.err, "libgdal")) << "GDAL was loaded by plan on the paper preset";
  EXPECT_FALSE(has(r.err, "libuavplan_gdal")) << "the GDAL module was opened";
  EXPECT_FALSE(has(r.err, "libproj")) << "PROJ was loaded";
}

TEST(GdalModule, RasterScenarioLoadsTheModule) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("gdal_raster");
  const std::string scenario = boulder_scenario(dir);
  const auto r =
      run_cli(dir, "plan --quiet --scenario " + uavplan_test::quote(scenario), "LD_DEBUG=libs");
  ASSERT_EQ(r.code, 0) << r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
  EXPECT_TRUE(has(r.err, "libuavplan_gdal.so"));
  EXPECT_TRUE(has(r.err, "libgdal.so"));
}

TEST(GdalModule, MissingModuleIsAnIoErrorNamingThePath) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("gdal_missing");
  const std::string scenario = boulder_scenario(dir);
  const std::string env = "UAVPLAN_GDAL_MODULE=/nonexistent/libuavplan_gdal.so";
  const auto r = run_cli(dir, "plan --quiet --scenario " + uavplan_test::quote(scenario), env);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(has(r.err, "cannot load GDAL support")) << r.err;
  EXPECT_TRUE(has(r.err, "/nonexistent/libuavplan_gdal.so: no such file")) << r.err;
  EXPECT_TRUE(has(r.err, "UAVPLAN_GDAL_MODULE")) << r.err;
  EXPECT_FALSE(has(r.err, "internal error")) << r.err;

  // Without any raster, CRS or geo export, nothing asks for the module.
  const auto paper = run_cli(dir, "plan --quiet --preset paper", env);
  EXPECT_EQ(paper.code, 0) << paper.err;
}

TEST(GdalModule, BrokenModuleGivesTheLoadersReason) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("gdal_broken");
  const std::string scenario = boulder_scenario(dir);
  const std::string fake = dir.file("libuavplan_gdal.so");
  uavplan_test::write_text(fake, "not a shared object\n");
  const auto r = run_cli(dir, "plan --quiet --scenario " + uavplan_test::quote(scenario),
                         "UAVPLAN_GDAL_MODULE=" + uavplan_test::quote(fake));
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_TRUE(has(r.err, fake + ": ")) << r.err;
  // dlerror()'s words for a file that is not ELF, not ours.
  EXPECT_TRUE(has(r.err, "invalid ELF header") || has(r.err, "file too short")) << r.err;
}

}  // namespace
