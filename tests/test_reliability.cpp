// Hostile files and interrupted runs: every output is replaced atomically (an injected "disk
// full" leaves the previous file intact and no temporary behind), outputs are checked before the
// planning starts, readers refuse FIFOs, devices, endless or binary lines, remote raster paths
// and ESRI headers that promise more cells than the file holds, result files with wrong types
// or implausible nodes are bad input (exit 2) for export and plot, never exit 3 or a Python
// traceback, and an experiment stopped by SIGTERM leaves complete files marked interrupted.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/input_file.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/io/trajectory_csv.hpp"
#include "uavplan/model/problem.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using uavplan_test::TempDir;
using uavplan_test::write_text;

using uavplan_test::CliRun;
using uavplan_test::quote;
using uavplan_test::read_text;
using uavplan_test::run_cli;

// Files in dir whose name marks them as an atomic writer's temporary.
int temporaries_in(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) ++n;
  }
  return n;
}

// ------------------------------------------------------------------------------------------
// Atomic outputs

TEST(AtomicFile, ReplacesContentAndLeavesNoTemporary) {
  TempDir dir("atomic");
  const std::string path = dir.file("a.txt");
  uavplan::write_file_atomic(path, "first\n");
  uavplan::write_file_atomic(path, "second\n");
  EXPECT_EQ(read_text(path), "second\n");
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(AtomicFile, FailedWriteKeepsThePreviousFile) {
  TempDir dir("atomic_fail");
  const std::string path = dir.file("a.json");
  uavplan::write_file_atomic(path, "old content\n");
  ::setenv("UAVPLAN_FAULT_WRITE_LIMIT_BYTES", "4", 1);
  EXPECT_THROW(uavplan::write_file_atomic(path, std::string(1000, 'x')), uavplan::IoError);
  EXPECT_THROW(uavplan::write_file_atomic(dir.file("new.json"), std::string(1000, 'x')),
               uavplan::IoError);
  ::unsetenv("UAVPLAN_FAULT_WRITE_LIMIT_BYTES");
  EXPECT_EQ(read_text(path), "old content\n");
  EXPECT_FALSE(fs::exists(dir.file("new.json")));
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(AtomicFile, WriterThroughAPathGetsTheExtensionAndIsRenamed) {
  TempDir dir("atomic_via");
  const std::string path = dir.file("m.kml");
  std::string seen;
  uavplan::write_file_atomic_via(path, [&](const std::string& temp) {
    seen = temp;
    write_text(temp, "<kml/>");
  });
  EXPECT_TRUE(seen.ends_with(".kml")) << seen;
  EXPECT_EQ(fs::path(seen).parent_path(), fs::path(path).parent_path());
  EXPECT_EQ(read_text(path), "<kml/>");
  // A writer that fails leaves neither its temporary nor a new file.
  EXPECT_THROW(uavplan::write_file_atomic_via(dir.file("n.kml"),
                                              [&](const std::string& temp) {
                                                write_text(temp, "half");
                                                throw uavplan::IoError("boom");
                                              }),
               uavplan::IoError);
  EXPECT_FALSE(fs::exists(dir.file("n.kml")));
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(AtomicCli, PlanOutOnAFullDiskKeepsTheOldResult) {
  TempDir dir("full_disk");
  const std::string out = dir.file("r.json");
  ASSERT_EQ(run_cli(dir, "plan --quiet --n 5 --threads 1 --out " + quote(out)).code, 0);
  const std::string before = read_text(out);
  ASSERT_GT(before.size(), 1000u);
  const CliRun r = run_cli(dir, "plan --quiet --n 6 --threads 1 --out " + quote(out),
                           "UAVPLAN_FAULT_WRITE_LIMIT_BYTES=512");
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(out), before);
  EXPECT_EQ(temporaries_in(dir.path()), 0);
}

TEST(AtomicCli, UnwritableOutputsFailBeforePlanning) {
  TempDir dir("unwritable");
  write_text(dir.file("file"), "x");
  // A path under a regular file can never be created; the error names the option, and no
  // lattice summary is printed (the planning never started).
  for (const std::string& opt : {"--out", "--csv", "--plot"}) {
    const CliRun r = run_cli(dir, "plan --n 5 " + opt + " " + quote(dir.file("file") + "/sub/x"));
    EXPECT_EQ(r.code, 2) << opt << ": " << r.err;
    EXPECT_NE(r.err.find(opt), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("lattice"), std::string::npos) << r.out;
  }
  const CliRun r = run_cli(dir, "plan --n 5 --out " + quote(dir.path().string()));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
}

// ------------------------------------------------------------------------------------------
// Readers

TEST(Printable, EscapesAndTruncates) {
  EXPECT_EQ(uavplan::printable("abc"), "abc");
  EXPECT_EQ(uavplan::printable(std::string("a\xff\n", 3)), "a\\xff\\x0a");
  const std::string long_text(10'000'000, 'z');
  const std::string p = uavplan::printable(long_text, 20);
  EXPECT_LT(p.size(), 60u);
  EXPECT_NE(p.find("10000000 bytes"), std::string::npos) << p;
}

TEST(SpecialFiles, EvalRefusesDevicesAndFifos) {
  TempDir dir("special");
  CliRun r = run_cli(dir, "eval /dev/zero");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("character device"), std::string::npos) << r.err;
  const std::string fifo = dir.file("pipe.csv");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  r = run_cli(dir, "eval " + quote(fifo));  // blocked for ever before
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  r = run_cli(dir, "plan --scenario " + quote(fifo));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("FIFO"), std::string::npos) << r.err;
  r = run_cli(dir, "export " + quote(fifo) + " --format csv --out " + quote(dir.file("o.csv")));
  EXPECT_EQ(r.code, 2) << r.err;
  r = run_cli(dir, "scenario --scenario " + quote(dir.path().string()));
  EXPECT_EQ(r.code, 2) << r.err;
}

TEST(TrajectoryCsv, LongAndBinaryLinesAreCappedAndEscaped) {
  TempDir dir("csv");
  const std::string big = dir.file("big.csv");
  write_text(big, "x,y,z\n" + std::string(10'000'000, '1') + "\n");
  try {
    uavplan::read_trajectory_csv(big);
    FAIL() << "accepted a 10 MB line";
  } catch (const uavplan::InputError& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u);
    EXPECT_NE(std::string(e.what()).find("longer than 65536 bytes"), std::string::npos) << e.what();
  }
  const std::string bin = dir.file("bin.csv");
  write_text(bin, std::string("x,y,z\n1,2,\x01\xfe\x1b[31m\n", 16));
  try {
    uavplan::read_trajectory_csv(bin);
    FAIL() << "accepted binary";
  } catch (const uavplan::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("\\x01\\xfe\\x1b"), std::string::npos) << what;
    for (char c : what) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << what;
  }
  // The same through the command line: one short message.
  const CliRun r = run_cli(dir, "eval " + quote(big));
  EXPECT_EQ(r.code, 2);
  EXPECT_LT(r.err.size(), 400u);
}

TEST(FileNames, NonUtf8NamesAreBadInputOrHandled) {
  TempDir dir("names");
  const std::string name = dir.file(std::string("bad\xff\xfe.json"));
  // A scenario printed by the tool itself, saved under a name that is not UTF-8.
  ASSERT_EQ(run_cli(dir, "scenario").code, 0);
  write_text(name, read_text(dir.file("stdout.txt")));
  CliRun r = run_cli(dir, "plan --quiet --n 5 --threads 1 --scenario " + quote(name) + " --out " +
                              quote(name + ".out.json"));
  EXPECT_TRUE(r.code == 0 || r.code == 2) << r.code << ": " << r.err;
  r = run_cli(dir, "scenario --scenario " + quote(name));  // printed the name: exit 3 before
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NO_THROW((void)json::parse(r.out)) << r.out;
  r = run_cli(dir, "eval " + quote(dir.file(std::string("missing\xff.csv"))));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("\\xff"), std::string::npos) << r.err;
}

// ------------------------------------------------------------------------------------------
// Raster sources

json raster_scenario(const std::string& path) {
  json s = json::parse(uavplan::scenario_to_json(uavplan::Scenario::paper()).dump());
  s["terrain"] = {{"kind", "raster"}, {"path", path}, {"xy_to_km", 1.0}, {"z_to_km", 0.001}};
  return s;
}

TEST(RasterSource, RemoteAndSpecialPathsAreRefused) {
  TempDir dir("raster");
  for (const std::string& p :
       {std::string("/vsicurl/http://127.0.0.1:9/dem.tif"), std::string("/vsis3/bucket/dem.tif"),
        std::string("/vsistdin/"), std::string("http://127.0.0.1:9/dem.tif")}) {
    try {
      uavplan::scenario_from_json(raster_scenario(p));
      uavplan::Problem::build(uavplan::scenario_from_json(raster_scenario(p)),
                              uavplan::ProblemOptions{});
      FAIL() << p;
    } catch (const uavplan::InputError& e) {
      EXPECT_EQ(e.field(), "terrain.path");
      EXPECT_NE(std::string(e.what()).find("allow_remote"), std::string::npos) << e.what();
    }
  }
  const std::string fifo = dir.file("dem.asc");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  try {
    uavplan::Problem::build(uavplan::scenario_from_json(raster_scenario(fifo)),
                            uavplan::ProblemOptions{});
    FAIL() << "opened a FIFO";
  } catch (const uavplan::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FIFO"), std::string::npos) << e.what();
  }
}

TEST(RasterSource, AllowRemoteIsReadAndWrittenBack) {
  json s = raster_scenario("/vsicurl/http://127.0.0.1:9/dem.tif");
  s["terrain"]["allow_remote"] = true;
  const uavplan::Scenario sc = uavplan::scenario_from_json(s);
  EXPECT_TRUE(sc.terrain.raster.allow_remote);
  EXPECT_EQ(uavplan::scenario_to_json(sc)["terrain"]["allow_remote"], true);
  s["terrain"]["allow_remote"] = "yes";
  EXPECT_THROW(uavplan::scenario_from_json(s), uavplan::InputError);
  // Absent: not written, so that scenarios print as before.
  EXPECT_FALSE(
      uavplan::scenario_to_json(uavplan::Scenario::paper())["terrain"].contains("allow_remote"));
}

TEST(RasterSource, EsriHeaderDeclaringMoreCellsThanTheFileHoldsIsRefused) {
  TempDir dir("esri");
  const std::string asc = dir.file("huge.asc");
  write_text(asc,
             "ncols 20000\nnrows 20000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5 6\n7 8 "
             "9\n");
  try {
    uavplan::Problem::build(uavplan::scenario_from_json(raster_scenario(asc)),
                            uavplan::ProblemOptions{});
    FAIL() << "allocated 20000 x 20000 cells for a 3-line body";
  } catch (const uavplan::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("declares 20000 x 20000"), std::string::npos) << e.what();
  }
}

TEST(RasterSource, GeoLayoutRefusesFifoRemoteAndHugeHeader) {
  UAVPLAN_REQUIRE_DATA();
  TempDir dir("geo_src");
  const std::string fifo = dir.file("dem.asc");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string asc = dir.file("huge.asc");
  write_text(asc,
             "ncols 20000\nnrows 20000\nxllcorner -105.6\nyllcorner 40.0\ncellsize 0.0001\n1 2 "
             "3\n");
  for (const std::string& p : {fifo, asc, std::string("/vsicurl/http://127.0.0.1:9/d.tif")}) {
    const json sc = geo_test::geo_scenario(p, -105.53, 40.12, -105.49, 40.15, 3800);
    write_text(dir.file("s.json"), sc.dump());
    const CliRun r = run_cli(dir, "plan --quiet --scenario " + quote(dir.file("s.json")));
    EXPECT_EQ(r.code, 2) << p << ": " << r.err;
    EXPECT_NE(r.err.find("terrain.path"), std::string::npos) << r.err;
  }
}

// ------------------------------------------------------------------------------------------
// Result files read back by export and plot

class ResultFiles : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("results");
    // A geo result (Boulder SRTM), so that export accepts it when it is intact.
    if (fs::exists(geo_test::data_file("srtmgl3_boulder_co.asc"))) {
      const json sc = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53,
                                             40.12, -105.49, 40.15, 3800);
      write_text(dir_->file("s.json"), sc.dump(2));
      const CliRun r =
          run_cli(*dir_, "plan --quiet --threads 1 --scenario " + quote(dir_->file("s.json")) +
                             " --out " + quote(dir_->file("r.json")));
      if (r.code == 0) good_ = json::parse(read_text(dir_->file("r.json")));
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override {
    UAVPLAN_REQUIRE_DATA();
    ASSERT_TRUE(good_.is_object()) << "the geo plan of the fixture failed";
  }
  // Export and plot of a damaged copy: both exit 2 naming `field`, with no traceback.
  void expect_refused(const json& damaged, const std::string& field) {
    const std::string path = dir_->file("bad.json");
    write_text(path, damaged.dump());
    EXPECT_THROW(uavplan::validate_result_json(damaged, "bad.json"), uavplan::InputError);
    for (const std::string& cmd :
         {"export " + quote(path) + " --format kml --out " + quote(dir_->file("o.kml")),
          "export " + quote(path) + " --format csv --out " + quote(dir_->file("o.csv")),
          "plot " + quote(path) + " --out " + quote(dir_->file("fig"))}) {
      const CliRun r = run_cli(*dir_, cmd);
      EXPECT_EQ(r.code, 2) << cmd << "\n" << r.err;
      EXPECT_NE(r.err.find(field), std::string::npos) << field << " not in: " << r.err;
      EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
    }
    EXPECT_FALSE(fs::exists(dir_->file("o.kml")));
    EXPECT_FALSE(fs::exists(dir_->file("o.csv")));
  }
  static TempDir* dir_;
  static json good_;
};

TempDir* ResultFiles::dir_ = nullptr;
json ResultFiles::good_;

TEST_F(ResultFiles, IntactResultValidates) {
  EXPECT_NO_THROW(uavplan::validate_result_json(good_, "r.json"));
  EXPECT_NO_THROW(uavplan::read_result_file(dir_->file("r.json")));
}

TEST_F(ResultFiles, WrongTypesAreNamed) {
  json j = good_;
  j["planner"] = 5;
  expect_refused(j, "planner");
  j = good_;
  j["nodes"][1] = "far";
  expect_refused(j, "nodes[1]");
  j = good_;
  j["nodes"][1][0] = true;
  expect_refused(j, "nodes[1][0]");
  j = good_;
  j["evaluation"]["cost"] = "cheap";
  expect_refused(j, "evaluation.cost");
  j = good_;
  j["scenario"]["name"] = 7;
  expect_refused(j, "scenario.name");
  j = good_;
  j["geo"]["nodes"][0]["ground_m"] = json::array();
  expect_refused(j, "geo.nodes[0].ground_m");
  j = good_;
  j["geo"]["frame"]["lat0_deg"] = 1e308;
  expect_refused(j, "geo.frame.lat0_deg");
}

TEST_F(ResultFiles, ImplausibleNodesAreRefused) {
  json j = good_;
  j["nodes"][1][2] = 1e308;  // was exported as "geometry": null and inf
  expect_refused(j, "nodes[1][2]");
  j = good_;
  j["nodes"][1][0] = 10000.0;  // 10,000 km away
  expect_refused(j, "nodes[1]");
  j = good_;
  j["geo"]["nodes"][1]["agl_m"] = -5000.0;  // 5 km underground
  expect_refused(j, "geo.nodes[1].agl_m");
}

// ------------------------------------------------------------------------------------------
// Experiment interruption

TEST(ExperimentInterrupt, SigtermLeavesCompleteFilesMarkedInterrupted) {
  TempDir dir("interrupt");
  const std::string out = dir.file("exp");
  // A data file of an earlier run into the same folder (table2 writes none of its own): both
  // the in-progress report and the final one must say it is not this run's.
  fs::create_directories(out + "/data");
  write_text(out + "/data/fig7_trajectories.json", "{}");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = dir.file("log.txt");
    std::freopen(log.c_str(), "w", stdout);
    std::freopen(log.c_str(), "a", stderr);
    ::execl(UAVPLAN_CLI, UAVPLAN_CLI, "experiment", "table2", "--runs", "1000", "--table2-n", "10",
            "--no-plots", "--quiet", "--threads", "1", "--out", out.c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  // runs.csv is rewritten after the first run: wait for a data row, then stop the run.
  const std::string csv = out + "/runs.csv";
  bool have_run = false;
  for (int i = 0; i < 600 && !have_run; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string text = fs::exists(csv) ? read_text(csv) : "";
    have_run = std::count(text.begin(), text.end(), '\n') >= 2;
  }
  ASSERT_TRUE(have_run) << "no run finished within 60 s";
  const std::string progress = read_text(out + "/report.md");
  EXPECT_NE(progress.find("in progress"), std::string::npos);
  EXPECT_NE(progress.find("`fig7_trajectories.json` in data/ are from an earlier run"),
            std::string::npos)
      << progress;
  ::kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "killed instead of stopping cleanly";
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGTERM) << read_text(dir.file("log.txt"));

  const std::string report = read_text(out + "/report.md");
  EXPECT_NE(report.find("(INTERRUPTED)"), std::string::npos) << report.substr(0, 300);
  EXPECT_NE(report.find("interrupted by signal 15"), std::string::npos);
  EXPECT_NE(report.find("data/ also holds `fig7_trajectories.json`, from an earlier run"),
            std::string::npos);
  const json summary = json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["interrupted_by_signal"], SIGTERM);
  // runs.csv: the header and whole rows only, fewer than the 2000 asked for.
  const std::string text = read_text(csv);
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');
  const auto rows = std::count(text.begin(), text.end(), '\n') - 1;
  EXPECT_GE(rows, 1);
  EXPECT_LT(rows, 2000);
  EXPECT_EQ(temporaries_in(out), 0);
}

}  // namespace
