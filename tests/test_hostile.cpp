// Hostile input through the doors other tools and people open: mission files for `eval` nested
// deep enough to overflow a recursive printer, JSON large enough to expose a quadratic parser,
// archives with one byte changed, rasters that name other files (network, FIFOs, devices, files
// the user never named), output paths that are symlinks or standard output, and values long
// enough to flood a message. Each is bad input (exit 2) or is handled, never a crash or a hang.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/mission_import.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using uavplan_test::CliRun;
using uavplan_test::quote;
using uavplan_test::read_text;
using uavplan_test::run_cli;
using uavplan_test::TempDir;
using uavplan_test::write_text;

// A QGroundControl plan whose first item's type is `type_json` (raw JSON text).
std::string qgc_plan_with_type(const std::string& type_json) {
  return R"({"fileType": "Plan", "mission": {"items": [{"type": )" + type_json + "}]}}";
}

// ------------------------------------------------------------------------------------------
// Mission readers: nesting depth

TEST(MissionJson, DeepArraysAndObjectsAreExit2NotACrash) {
  TempDir dir("deep_plan");
  const std::string arrays = qgc_plan_with_type(std::string(80000, '[') + std::string(80000, ']'));
  std::string objects;
  for (int i = 0; i < 200000; ++i) objects += R"({"a":)";
  objects += "1" + std::string(200000, '}');
  int k = 0;
  for (const std::string& text : {arrays, qgc_plan_with_type(objects), objects}) {
    // .plan by its name; .json by its content (the format detection parses it too).
    for (const char* ext : {".plan", ".json"}) {
      const std::string path = dir.file("deep" + std::to_string(k++) + ext);
      write_text(path, text);
      const CliRun r = run_cli(dir, "eval " + quote(path));
      EXPECT_EQ(r.code, 2) << path << ": " << r.err;
      EXPECT_NE(r.err.find("nested deeper than"), std::string::npos) << r.err;
    }
  }
  // The library call, too (no process boundary to hide a stack overflow).
  write_text(dir.file("lib.plan"), arrays);
  try {
    (void)uavplan::read_mission(dir.file("lib.plan"), uavplan::TrackFormat::qgc);
    FAIL() << "accepted";
  } catch (const uavplan::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mission.items[...].type"), std::string::npos) << e.what();
  }
}

TEST(MissionJson, DuplicateKeysAndHugeIntegersAreRefused) {
  TempDir dir("dup_plan");
  write_text(dir.file("dup.plan"), R"({"fileType": "Plan", "fileType": "Plan"})");
  CliRun r = run_cli(dir, "eval " + quote(dir.file("dup.plan")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("duplicate key"), std::string::npos) << r.err;
  // 2^32 + 16 must not wrap to MAV_CMD_NAV_WAYPOINT (16).
  write_text(dir.file("wrap.plan"),
             R"({"fileType": "Plan", "mission": {"items": [{"type": "SimpleItem",
                 "command": 4294967312, "frame": 0, "params": [0,0,0,0,40,-105,3000]}]}})");
  r = run_cli(dir, "eval " + quote(dir.file("wrap.plan")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("mission.items[0].command: 4294967312: expected an integer"),
            std::string::npos)
      << r.err;
}

// ------------------------------------------------------------------------------------------
// JSON parsing is linear with the guards installed

TEST(JsonParse, ManyEmptyObjectsParseWithTheGuards) {
  std::string text = "[";
  constexpr int kCount = 400000;
  for (int i = 0; i < kCount; ++i) text += i == 0 ? "{}" : ",{}";
  text += "]";
  uavplan::JsonReadOptions read;
  read.reject_duplicate_keys = true;
  const auto t0 = std::chrono::steady_clock::now();
  const json j = uavplan::read_json(text, "big", read);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(j.is_array());
  EXPECT_EQ(j.size(), static_cast<std::size_t>(kCount));
  EXPECT_TRUE(j.back().is_object() && j.back().empty());
  std::printf("400000 empty objects: %.3f s\n", s);
  // And a long history array inside an object, the shape of a result file.
  std::string history = R"({"history": [)";
  for (int i = 0; i < 200000; ++i) history += (i ? "," : "") + std::to_string(i) + ".5";
  history += "]}";
  const json h = uavplan::read_json(history, "history", read);
  ASSERT_EQ(h["history"].size(), 200000u);
  EXPECT_EQ(h["history"][199999], 199999.5);
}

TEST(JsonParse, GuardsStillHold) {
  uavplan::JsonReadOptions read;
  read.reject_duplicate_keys = true;
  try {
    (void)uavplan::read_json(R"({"a": {"b": [{"c": 1, "c": 2}]}})", "f", read);
    FAIL();
  } catch (const uavplan::InputError& e) {
    // The key and where it sits.
    EXPECT_NE(std::string(e.what()).find("\"c\" in a.b[...]"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW((void)uavplan::read_json(R"({"c": 1, "c": 2})", "f"));
  std::string ok =
      std::string(uavplan::kMaxJsonDepth, '[') + std::string(uavplan::kMaxJsonDepth, ']');
  EXPECT_NO_THROW((void)uavplan::read_json(ok, "f"));
  EXPECT_THROW((void)uavplan::read_json("[" + ok + "]", "f"), uavplan::InputError);
  try {
    (void)uavplan::read_json(R"({"x": {"y": 1e999}})", "f");
    FAIL();
  } catch (const uavplan::InputError& e) {
    EXPECT_EQ(e.field(), "x.y");
  }
  uavplan::JsonReadOptions lax;
  lax.discard_syntax_errors = true;
  EXPECT_TRUE(uavplan::read_json("{\"a\": ", "f", lax).is_discarded());
  EXPECT_THROW((void)uavplan::read_json("{\"a\": ", "f"), uavplan::InputError);
}

// ------------------------------------------------------------------------------------------
// Archives with one byte changed

TEST(Archives, OneChangedHeaderByteInAnHgtZipIsBadInputOrReadsNotACrash) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("hgt_zip");
  const std::string intact = read_text(geo_test::data_file("N22W160v2.3a.hgt.zip"));
  // The zip's local file header (30 bytes before the name), every byte set to 0xff: the old
  // code crashed on the signature, the method, the CRC and the sizes.
  std::vector<std::size_t> offsets;
  for (std::size_t i = 0; i < 30; ++i) offsets.push_back(i);
  uavplan::RasterOptions options;
  options.z_to_km = 0.001;
  int refused = 0, read = 0;
  const std::string path = dir.file("N22W160.hgt.zip");
  for (std::size_t at : offsets) {
    for (const unsigned char value : {static_cast<unsigned char>(0xff)}) {
      std::string bytes = intact;
      bytes[at] = static_cast<char>(value);
      if (bytes == intact) continue;
      write_text(path, bytes);
      try {
        const uavplan::RasterTerrain t = uavplan::RasterTerrain::load(path, options);
        EXPECT_TRUE(std::isfinite(t.height_km(t.extent().x_min_km, t.extent().y_min_km))) << at;
        ++read;
      } catch (const uavplan::InputError& e) {
        EXPECT_EQ(e.field(), "terrain.path") << at << ": " << e.what();
        ++refused;
      }
    }
  }
  std::printf("%zu header offsets: %d refused, %d read\n", offsets.size(), refused, read);
  EXPECT_GT(refused, 0);
}

// The central directory and its end record, every byte set to 0xff, in both layouts. Before
// the zip was checked with libzip, a central-directory entry whose extra-field length overran
// the archive (byte 31 of the entry) made GDAL scan the archive a byte at a time: a minute for
// this 180 kB tile in the geo layout, and read in the end. Now that entry is refused at once.
TEST(Archives, ACentralDirectoryThatOverrunsTheArchiveIsRefusedNamingIt) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("hgt_zip_cd");
  const std::string intact = read_text(geo_test::data_file("N22W160v2.3a.hgt.zip"));
  const std::size_t cd = intact.rfind(std::string("PK\x01\x02", 4));
  ASSERT_NE(cd, std::string::npos);
  const std::string path = dir.file("N22W160.hgt.zip");
  uavplan::RasterOptions options;
  options.z_to_km = 0.001;
  int refused = 0;
  for (std::size_t at = cd; at < intact.size(); ++at) {
    std::string bytes = intact;
    bytes[at] = static_cast<char>(0xff);
    if (bytes == intact) continue;
    write_text(path, bytes);
    try {
      const uavplan::RasterTerrain t = uavplan::RasterTerrain::load(path, options);
      EXPECT_TRUE(std::isfinite(t.height_km(t.extent().x_min_km, t.extent().y_min_km))) << at;
    } catch (const uavplan::InputError& e) {
      EXPECT_EQ(e.field(), "terrain.path") << at << ": " << e.what();
      ++refused;
    }
  }
  EXPECT_GT(refused, 0);
  // The overrunning extra-field length, in the geo layout too.
  std::string bytes = intact;
  bytes[cd + 31] = static_cast<char>(0xff);
  write_text(path, bytes);
  try {
    (void)uavplan::RasterTerrain::load(path, options);
    ADD_FAILURE() << "a central directory overrunning the archive was read";
  } catch (const uavplan::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("directory does not match its contents"),
              std::string::npos)
        << e.what();
  }
  const json sc = geo_test::geo_scenario(path, -159.62, 22.03, -159.58, 22.06, 2300);
  const std::string scenario = dir.file("geo.json");
  write_text(scenario, sc.dump());
  const CliRun r = run_cli(dir, "plan --quiet --scenario " + quote(scenario), "timeout 30");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("directory does not match its contents"), std::string::npos) << r.err;
}

// ------------------------------------------------------------------------------------------
// Rasters that name other files

// A TCP socket listening on 127.0.0.1 (an ephemeral port): any connection GDAL makes to it is
// seen by accept() afterwards.
class LocalListener {
 public:
  LocalListener() {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
    EXPECT_EQ(::listen(fd_, 16), 0);
    socklen_t len = sizeof a;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~LocalListener() { ::close(fd_); }
  int port() const { return port_; }
  // Connections made so far (each accepted and closed).
  int connections() {
    int n = 0;
    for (int c; (c = ::accept(fd_, nullptr, nullptr)) >= 0; ++n) ::close(c);
    return n;
  }

 private:
  int fd_ = -1;
  int port_ = 0;
};

// A VRT whose one band reads `source` (a SimpleSource; raw = a VRTRawRasterBand over the bytes
// of `source`, the way /etc/passwd or /proc/self/mem were read as heights).
std::string vrt_naming(const std::string& source, bool raw) {
  const std::string band =
      raw ? "<VRTRasterBand dataType=\"Byte\" band=\"1\" subClass=\"VRTRawRasterBand\">"
            "<SourceFilename relativeToVRT=\"0\">" +
                source +
                "</SourceFilename><ImageOffset>0</ImageOffset><PixelOffset>1</PixelOffset>"
                "<LineOffset>8</LineOffset></VRTRasterBand>"
          : "<VRTRasterBand dataType=\"Float32\" band=\"1\"><SimpleSource><SourceFilename "
            "relativeToVRT=\"0\">" +
                source +
                "</SourceFilename><SourceBand>1</SourceBand></SimpleSource></VRTRasterBand>";
  return "<VRTDataset rasterXSize=\"8\" rasterYSize=\"8\"><SRS>EPSG:4326</SRS>"
         "<GeoTransform>-105.6, 0.01, 0, 40.2, 0, -0.01</GeoTransform>" +
         band + "</VRTDataset>";
}

json km_raster_scenario(const std::string& path) {
  json s = json::parse(uavplan::scenario_to_json(uavplan::Scenario::paper()).dump());
  s["terrain"] = {{"kind", "raster"}, {"path", path}, {"xy_to_km", 1.0}, {"z_to_km", 0.001}};
  return s;
}

// Writes `text` as member `name` of a new zip archive at `zip` (GDAL's /vsizip/ writer).
void write_zip(const std::string& zip, const std::string& name, const std::string& text) {
  VSILFILE* f = VSIFOpenL(("/vsizip/" + zip + "/" + name).c_str(), "wb");
  ASSERT_NE(f, nullptr);
  VSIFWriteL(text.data(), 1, text.size(), f);
  VSIFCloseL(f);
}

TEST(RasterPaths, NoneReachesTheNetworkAFifoADeviceOrAnUnnamedFile) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("vrt");
  LocalListener server;
  const std::string url = "/vsicurl/http://127.0.0.1:" + std::to_string(server.port()) + "/dem.tif";
  const std::string fifo = dir.file("fifo.tif");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::vector<std::string> paths;
  int k = 0;
  for (const auto& [source, raw] :
       std::vector<std::pair<std::string, bool>>{{url, false},
                                                 {fifo, false},
                                                 {fifo, true},
                                                 {"/etc/passwd", true},
                                                 {"/proc/self/mem", true},
                                                 {"/dev/zero", true},
                                                 {geo_test::data_file("dem-hills.tiff"), false}}) {
    const std::string vrt = vrt_naming(source, raw);
    const std::string name = "v" + std::to_string(k++);
    write_text(dir.file(name + ".vrt"), vrt);
    paths.push_back(dir.file(name + ".vrt"));
    // The same VRT inside a zip, opened as a member and through the zip itself.
    write_zip(dir.file(name + ".zip"), name + ".vrt", vrt);
    paths.push_back("/vsizip/" + dir.file(name + ".zip") + "/" + name + ".vrt");
    paths.push_back(dir.file(name + ".zip"));
  }
  // Direct paths to a device and to /proc.
  paths.push_back("/proc/self/mem");
  paths.push_back("/proc/self/environ");
  paths.push_back("/dev/zero");
  for (const std::string& p : paths) {
    // km layout, in process.
    if (!p.ends_with(".zip")) {
      EXPECT_THROW(uavplan::Problem::build(uavplan::scenario_from_json(km_raster_scenario(p)),
                                           uavplan::ProblemOptions{}),
                   uavplan::InputError)
          << p;
    }
    // geo layout through the command line, bounded in time (a FIFO blocks for ever).
    write_text(dir.file("s.json"),
               geo_test::geo_scenario(p, -105.55, 40.16, -105.52, 40.18, 3800).dump());
    const CliRun r =
        run_cli(dir, "plan --quiet --scenario " + quote(dir.file("s.json")), "timeout 30");
    EXPECT_EQ(r.code, 2) << p << ": " << r.err;
    EXPECT_NE(r.err.find("terrain.path"), std::string::npos) << r.err;
  }
  EXPECT_EQ(server.connections(), 0) << "GDAL connected to the local server";
  // The message says why a VRT is not read, and how to allow it.
  try {
    (void)uavplan::Problem::build(uavplan::scenario_from_json(km_raster_scenario(paths[0])),
                                  uavplan::ProblemOptions{});
  } catch (const uavplan::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("VRT format is not read unless terrain.allow_remote"),
              std::string::npos)
        << e.what();
  }
}

TEST(RasterPaths, AllowRemoteOpensAVrtAndTheListenerSeesIt) {
  // The control of the test above: with terrain.allow_remote the same VRT does reach the
  // server, so a silent listener there means the guard held, not that the probe is blind.
  TempDir dir("vrt_allowed");
  LocalListener server;
  const std::string url = "/vsicurl/http://127.0.0.1:" + std::to_string(server.port()) + "/dem.tif";
  write_text(dir.file("v.vrt"), vrt_naming(url, false));
  json s = km_raster_scenario(dir.file("v.vrt"));
  s["terrain"]["allow_remote"] = true;
  CPLSetConfigOption("GDAL_HTTP_TIMEOUT", "2");
  CPLSetConfigOption("GDAL_HTTP_MAX_RETRY", "0");
  EXPECT_THROW(uavplan::Problem::build(uavplan::scenario_from_json(s), uavplan::ProblemOptions{}),
               uavplan::InputError);
  CPLSetConfigOption("GDAL_HTTP_TIMEOUT", nullptr);
  CPLSetConfigOption("GDAL_HTTP_MAX_RETRY", nullptr);
  EXPECT_GE(server.connections(), 1);
}

// ------------------------------------------------------------------------------------------
// Output paths

// Files in dir whose name marks them as an atomic writer's temporary.
int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  }
  return n;
}

TEST(OutputPaths, SymlinksAreWrittenThroughAndStayLinks) {
  TempDir dir("out_link");
  fs::create_directory(dir.file("real"));
  write_text(dir.file("real/r.json"), "old\n");
  fs::create_symlink("real/r.json", dir.file("link.json"));
  uavplan::write_file_atomic(dir.file("link.json"), "new\n");
  EXPECT_TRUE(fs::is_symlink(dir.file("link.json")));
  EXPECT_EQ(read_text(dir.file("real/r.json")), "new\n");
  // A dangling link makes its target; a chain of links is followed to its end.
  fs::create_symlink("real/fresh.json", dir.file("dangling.json"));
  fs::create_symlink("dangling.json", dir.file("chain.json"));
  uavplan::write_file_atomic(dir.file("chain.json"), "fresh\n");
  EXPECT_TRUE(fs::is_symlink(dir.file("chain.json")) && fs::is_symlink(dir.file("dangling.json")));
  EXPECT_EQ(read_text(dir.file("real/fresh.json")), "fresh\n");
  EXPECT_EQ(temporaries_in(dir.path()), 0);
  EXPECT_EQ(temporaries_in(dir.file("real")), 0);
  // The command line: plan --out and --csv through links.
  fs::create_symlink("real/plan.json", dir.file("plan.json"));
  fs::create_symlink("real/plan.csv", dir.file("plan.csv"));
  const CliRun r =
      run_cli(dir, "plan --quiet --n 5 --threads 1 --out " + quote(dir.file("plan.json")) +
                       " --csv " + quote(dir.file("plan.csv")));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir.file("plan.json")) && fs::is_symlink(dir.file("plan.csv")));
  EXPECT_NO_THROW((void)json::parse(read_text(dir.file("real/plan.json"))));
  EXPECT_EQ(read_text(dir.file("real/plan.csv")).rfind("x,y,z", 0), 0u);
}

TEST(OutputPaths, DashAndDevStdoutAreStandardOutput) {
  TempDir dir("out_stdout");
  for (const std::string& out : {"-", "/dev/stdout"}) {
    const CliRun r = run_cli(dir, "plan --n 5 --threads 1 --out " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    // Only the result on stdout (the report moved to stderr), and it parses.
    json j;
    ASSERT_NO_THROW(j = json::parse(r.out)) << r.out.substr(0, 200);
    EXPECT_TRUE(j.contains("planner"));
    EXPECT_FALSE(r.err.empty());
  }
  // /dev/stdout is still what it was: no temporary was renamed over it.
  EXPECT_TRUE(fs::is_symlink("/dev/stdout"));
  EXPECT_FALSE(fs::exists(dir.file("-")));
}

TEST(OutputPaths, DescriptorLinksAndSpecialFilesAreNeverReplaced) {
  TempDir dir("out_special");
  // /dev/fd/N and /proc/self/fd/N are this process's descriptors, not files to replace.
  for (const std::string& p : {"/dev/fd/1", "/proc/self/fd/1"}) {
    EXPECT_THROW(uavplan::check_output_file(p, "--out"), uavplan::InputError) << p;
    EXPECT_THROW(uavplan::write_file_atomic(p, "x"), uavplan::InputError) << p;
  }
  const std::string fifo = dir.file("f.json");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  fs::create_symlink(fifo, dir.file("to_fifo.json"));
  for (const std::string& p : {fifo, dir.file("to_fifo.json")}) {
    EXPECT_THROW(uavplan::check_output_file(p, "--out"), uavplan::InputError) << p;
    EXPECT_THROW(uavplan::write_file_atomic(p, "x"), uavplan::IoError) << p;
  }
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(fifo)));
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(OutputPaths, LongLegalNamesCanBeWritten) {
  TempDir dir("out_long");
  for (std::size_t len : {240u, 250u, 255u}) {
    const std::string name = std::string(len - 5, 'n') + ".json";
    ASSERT_EQ(name.size(), len);
    uavplan::write_file_atomic(dir.file(name), "{}\n");
    EXPECT_EQ(read_text(dir.file(name)), "{}\n") << len;
    uavplan::write_file_atomic_via(dir.file(name), [](const std::string& temp) {
      EXPECT_TRUE(temp.ends_with(".json")) << temp;
      write_text(temp, "[]\n");
    });
    EXPECT_EQ(read_text(dir.file(name)), "[]\n") << len;
  }
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(OutputPaths, TemporariesOfKilledWritersAreRemovedByTheNextWrite) {
  TempDir dir("out_stale");
  // A pid that is certainly gone: a child that has exited and been reaped.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  const std::string dead = dir.file(".r.json.tmp-" + std::to_string(child) + "-0.json");
  const std::string alive = dir.file(".r.json.tmp-1-0.json");  // init never dies
  const std::string other = dir.file(".q.json.tmp-" + std::to_string(child) + "-0.json");
  for (const std::string& p : {dead, alive, other}) write_text(p, "complete but hidden");
  uavplan::write_file_atomic(dir.file("r.json"), "{}\n");
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(other));  // another file's temporary: its own next write
}

TEST(OutputPaths, AnInfeasibleRunRemovesTheStaleCsv) {
  TempDir dir("out_pair");
  const std::string csv = dir.file("t.csv");
  ASSERT_EQ(run_cli(dir, "plan --quiet --n 5 --threads 1 --csv " + quote(csv)).code, 0);
  ASSERT_TRUE(fs::exists(csv));
  // A climb angle no path over the hills can keep: infeasible, no trajectory.
  json s = json::parse(uavplan::scenario_to_json(uavplan::Scenario::paper()).dump());
  s["constraints"]["max_climb_deg"] = 0.01;
  write_text(dir.file("s.json"), s.dump());
  const CliRun r =
      run_cli(dir, "plan --quiet --n 5 --threads 1 --scenario " + quote(dir.file("s.json")) +
                       " --out " + quote(dir.file("r.json")) + " --csv " + quote(csv));
  ASSERT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(fs::exists(dir.file("r.json")));
  EXPECT_FALSE(fs::exists(csv)) << "a CSV of the earlier run stayed beside the new result";
}

// ------------------------------------------------------------------------------------------
// Memory and threads under the process's own limits

#if defined(__SANITIZE_ADDRESS__)
#define UAVPLAN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define UAVPLAN_ASAN 1
#endif
#endif

TEST(ProcessLimits, UlimitVBoundsTheDefaultMemoryLimitAndTheThreads) {
#ifdef UAVPLAN_ASAN
  GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: ulimit -v cannot apply";
#endif
  TempDir dir("ulimit");
  const std::string limit = "ulimit -v 4194304;";  // 4 GiB of address space
  // Refused by the estimate, before the build (the time it takes is measured, not asserted:
  // scripts/measure/oversized.sh, docs/reliability.md).
  CliRun r = run_cli(dir, "plan --quiet --n 1000000 --threads 1", limit);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("lattice tables: needs about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("over the memory limit"), std::string::npos) << r.err;
  // 512 threads of 8 MiB stacks do not fit in 4 GiB: refused before the parallel region
  // (dpga's stage runs failed in libgomp with "Thread creation failed", exit 1).
  r = run_cli(dir, "plan --quiet --algo dpga --threads 512", limit);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("thread stacks"), std::string::npos) << r.err;
  // The limit in force is the smaller one, and --max-memory still overrides it.
  r = run_cli(dir, "plan --quiet --n 5 --threads 2", limit);
  EXPECT_EQ(r.code, 0) << r.err;
}

// ------------------------------------------------------------------------------------------
// Messages quote a short prefix of any value

TEST(Messages, HugeKeysAndValuesAreQuotedAsAShortPrefix) {
  TempDir dir("quote");
  const std::string huge(1 << 20, 'k');
  json s = json::parse(uavplan::scenario_to_json(uavplan::Scenario::paper()).dump());
  s["constraints"][huge] = 1;
  write_text(dir.file("s.json"), s.dump());
  CliRun r = run_cli(dir, "plan --quiet --scenario " + quote(dir.file("s.json")));
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 3000u) << r.err.substr(0, 300);
  EXPECT_NE(r.err.find("unknown key"), std::string::npos) << r.err.substr(0, 300);
  write_text(dir.file("t.plan"), qgc_plan_with_type(json(huge).dump()));
  r = run_cli(dir, "eval " + quote(dir.file("t.plan")));
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 3000u) << r.err.substr(0, 300);
  EXPECT_NE(r.err.find("SimpleItem"), std::string::npos) << r.err.substr(0, 300);
  write_text(dir.file("w.waypoints"), "QGC WPL 110\n" + huge + "\n");
  r = run_cli(dir, "eval " + quote(dir.file("w.waypoints")));
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 3000u) << r.err.substr(0, 300);
  // The cut never splits a UTF-8 character.
  const std::string cut = uavplan::message_prefix(std::string(300, '\xC3') + "\xA9", 10);
  EXPECT_EQ(cut.rfind("... (", std::string::npos), 10u) << cut;
}

// ------------------------------------------------------------------------------------------
// Lesser items

TEST(Lesser, StagesWithNoUsableQIsRefused) {
  TempDir dir("stages_q");
  const CliRun r =
      run_cli(dir, "experiment stages --runs 1 --stages-q 100000 --out " + quote(dir.file("out")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--stages-q: 100000"), std::string::npos) << r.err;
}

TEST(Lesser, GenerationsAreNamedInTheMemoryRefusal) {
  TempDir dir("generations");
  const CliRun r = run_cli(dir, "plan --quiet --n 5 --algo ga --opt generations=1000000000");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cost history (2 x (generations + 1))"), std::string::npos) << r.err;
}

TEST(Lesser, EvalSaysWhichHeadersAreKnownAndPrintsHugeAltitudesShort) {
  TempDir dir("csv_header");
  write_text(dir.file("t.csv"), "x,y\n1,2\n3,4\n");
  CliRun r = run_cli(dir, "eval " + quote(dir.file("t.csv")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("x,y,z (km trajectory)"), std::string::npos) << r.err;
  write_text(dir.file("z.csv"), "x,y,z\n2.4,5.4,1e308\n99.4,99.4,1\n");
  r = run_cli(dir, "eval " + quote(dir.file("z.csv")));
  EXPECT_EQ(r.code, 1) << r.err;
  for (const std::string& text : {r.out, r.err}) {
    std::size_t run = 0, longest = 0;
    for (char c : text) longest = std::max(longest, run = std::isdigit(c) ? run + 1 : 0);
    EXPECT_LT(longest, 30u) << text;
  }
}

TEST(Lesser, ImplausibleRasterCellsAreRefused) {
  TempDir dir("cells");
  for (const char* cell : {"1e30", "-1e30", "-3.4e38"}) {
    write_text(dir.file("d.asc"), std::string("ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\n"
                                              "cellsize 50\n1 2 3\n4 ") +
                                      cell + " 6\n7 8 9\n");
    try {
      (void)uavplan::RasterTerrain::load(dir.file("d.asc"), {1.0, 0.001, false});
      FAIL() << cell;
    } catch (const uavplan::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("outside [-12, 100] km"), std::string::npos) << e.what();
    }
  }
}

// The km layout's no-data refusal gives remedies that exist: voids are unknown ground in the
// geo layout (no fill), so it names the keys that bound them.
TEST(Lesser, KmLayoutNoDataNamesTheRemedies) {
  TempDir dir("km_nodata");
  write_text(dir.file("d.asc"),
             "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 50\nNODATA_value -9999\n"
             "1 2 3\n4 -9999 6\n7 8 9\n");
  try {
    (void)uavplan::RasterTerrain::load(dir.file("d.asc"), {1.0, 0.001, false});
    FAIL() << "a no-data cell was read";
  } catch (const uavplan::InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), "terrain.path");
    EXPECT_NE(what.find("(column 1, row 1)"), std::string::npos) << what;
    EXPECT_NE(what.find("gdal_fillnodata.py"), std::string::npos) << what;
    EXPECT_NE(what.find("terrain.void_ground_max_m"), std::string::npos) << what;
  }
}

TEST(Lesser, PlotOfAOneNodeResultIsBadInput) {
  TempDir dir("plot_one");
  ASSERT_EQ(run_cli(dir, "plan --quiet --n 5 --threads 1 --out " + quote(dir.file("r.json"))).code,
            0);
  json r = json::parse(read_text(dir.file("r.json")));
  r["nodes"] = json::array({r["nodes"][0]});
  write_text(dir.file("one.json"), r.dump());
  const CliRun p =
      run_cli(dir, "plot " + quote(dir.file("one.json")) + " --out " + quote(dir.file("fig")));
  EXPECT_EQ(p.code, 2) << p.err;
  EXPECT_NE(p.err.find("nodes"), std::string::npos) << p.err;
}

TEST(Lesser, RelativeArchivePathsResolveAgainstTheScenarioFolder) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("vsizip_rel");
  fs::create_directory(dir.file("sub"));
  fs::copy_file(geo_test::data_file("N22W160v2.3a.hgt.zip"), dir.file("sub/dem.zip"));
  const json sc = geo_test::geo_scenario("/vsizip/dem.zip", -159.62, 22.03, -159.58, 22.06, 2300);
  json s = sc;
  s["terrain"]["nodata"] = "unknown";
  write_text(dir.file("sub/s.json"), s.dump());
  // Run from another folder: the archive is found beside the scenario, not in the cwd.
  const CliRun r = run_cli(dir, "scenario --scenario " + quote(dir.file("sub/s.json")));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("/vsizip/" + dir.file("sub/dem.zip")), std::string::npos) << r.out;
}

}  // namespace
