// Bounded resources and numbers that cannot overflow: every input-sized allocation is estimated
// and refused past the memory limit with the estimate in the message (and the estimate is an
// upper bound of what is then allocated); counts derived from input lengths (samples per
// segment, planes, rows, levels, decisions) are refused before they overflow; the terrain must
// be finite on the map; exceptions thrown inside parallel regions reach the caller; JSON nesting
// and number range are bounded with messages naming the key; the command line refuses
// out-of-range seeds, thread counts and experiment options instead of wrapping or clamping.
// Each test is a regression test of a defect that existed (wrong result, abort or silent
// wrap-around).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "geo_test_util.hpp"
#include "test_util.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/io/trajectory_csv.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace {

using namespace uavplan;
using nlohmann::json;
using uavplan_test::CliRun;
using uavplan_test::quote;
using uavplan_test::run_cli;
using uavplan_test::TempDir;

// The error of f, which must throw E; fails the test otherwise.
template <class E = InputError, class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "wrong exception type: " << e.what();
    return "";
  }
  ADD_FAILURE() << "no exception";
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// A scenario as the JSON a file would hold.
json scenario_json(const Scenario& s) { return json::parse(scenario_to_json(s).dump()); }

// A small lattice: the paper's map with n planes.
Scenario small_paper(int n) {
  Scenario s = Scenario::paper();
  s.lattice.n = n;
  return s;
}

// ---------------------------------------------------------------------------------------------
// Sample counts

TEST(SampleCount, TinyStepIsRefusedNotWrapped) {
  // 1e-9 km once overflowed the int sample counter to one sample per segment, and `plan`
  // reported "solved, feasible" for a path 1.36 km through the terrain.
  Scenario s = small_paper(5);
  s.constraints.sampling_step_km = 1e-9;
  const std::string msg = error_of([&] { Problem::build(s); });
  EXPECT_TRUE(contains(msg, "constraints.sampling_step_km")) << msg;
  EXPECT_TRUE(contains(msg, "sampling intervals")) << msg;
  // Evaluation alone (no lattice) is refused the same way.
  ProblemOptions eval_only;
  eval_only.build_lattice = false;
  EXPECT_THROW(Problem::build(s, eval_only), InputError);
}

TEST(SampleCount, SampleIntervalsRefusesWhatWouldOverflow) {
  EXPECT_EQ(sample_intervals(1.0, 0.05), 20);
  EXPECT_EQ(sample_intervals(0.0, 0.05), 1);
  EXPECT_EQ(sample_intervals(kMaxSampleIntervals * 0.05, 0.05),
            static_cast<int>(kMaxSampleIntervals));
  EXPECT_THROW(sample_intervals(1.36, 1e-9), InputError);
  EXPECT_THROW(sample_intervals(std::nan(""), 0.05), InputError);
  EXPECT_THROW(sample_intervals(1e300, 0.05), InputError);
}

TEST(SampleCount, EvaluatorOverrideStepIsCheckedToo) {
  // A fine re-check step (EvaluateOptions::sampling_step_km) is not the scenario's; the
  // per-segment count rule still holds.
  const Scenario s = small_paper(5);
  ProblemOptions eval_only;
  eval_only.build_lattice = false;
  const Problem p = Problem::build(s, eval_only);
  EvaluateOptions o;
  o.sampling_step_km = 1e-12;
  EXPECT_THROW(evaluate(p, {p.start(), p.target()}, o), InputError);
}

TEST(SampleCount, TinyGeoStepIsRefusedInMetres) {
  UAVPLAN_REQUIRE_DATA();
  json g = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12,
                                  -105.49, 40.15, 3800);
  g["constraints"]["sampling_step_m"] = 1e-6;
  const std::string msg = error_of([&] { Problem::build(scenario_from_json(g)); });
  EXPECT_TRUE(contains(msg, "constraints.sampling_step_m")) << msg;
}

TEST(Counts, TinyGeoCellIsRefusedNotWrapped) {
  // terrain.cell_m 1e-9 wrapped the warped grid's size to 2 x 2 and reported S "off the map".
  UAVPLAN_REQUIRE_DATA();
  json g = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12,
                                  -105.49, 40.15, 3800);
  g["terrain"]["cell_m"] = 1e-9;
  // Its memory is said first (4.96e12 x 1.2e12 nodes).
  const std::string msg = error_of([&] { Problem::build(scenario_from_json(g)); });
  EXPECT_TRUE(contains(msg, "planning grid (")) << msg;
  EXPECT_TRUE(contains(msg, "needs about")) << msg;
  EXPECT_FALSE(contains(msg, "off the map")) << msg;
  // Past a raised limit the index rule holds: 99201 x 24001 nodes at 0.05 m (71 GiB).
  g["terrain"]["cell_m"] = 0.05;
  ProblemOptions raised;
  raised.max_memory_bytes = std::uint64_t{1} << 40;
  const std::string cap = error_of([&] { Problem::build(scenario_from_json(g), raised); });
  EXPECT_TRUE(contains(cap, "more than 2147483647")) << cap;
}

// ---------------------------------------------------------------------------------------------
// Level, row, plane and decision counts

TEST(Counts, HugeCeilingIsRefusedForALatticeButValidForEvaluation) {
  // z_max 1e308 overflowed the level count: planes of 0 nodes and "no feasible trajectory".
  for (double z_max : {1e308, 18446744073709551616.0}) {
    Scenario s = small_paper(5);
    s.constraints.z_max_km = z_max;
    const std::string msg = error_of<MemoryLimitError>([&] { Problem::build(s); });
    EXPECT_TRUE(contains(msg, "lattice tables: needs")) << msg;
    ProblemOptions eval_only;
    eval_only.build_lattice = false;
    const Problem p = Problem::build(s, eval_only);
    EXPECT_TRUE(std::isfinite(p.start().z));
  }
}

TEST(Counts, TinyOrHugeStepsAreRefusedWithTheEstimate) {
  // h_y 5e-324, lambda 1e6 and y_max 1e308 threw std::length_error / bad_alloc inside the
  // lattice build (an abort through the thread pool).
  auto refused = [](auto edit, const std::string& names) {
    Scenario s = small_paper(5);
    edit(s);
    const std::string msg = error_of([&] { Problem::build(s); });
    EXPECT_TRUE(contains(msg, names)) << msg;
  };
  refused([](Scenario& s) { s.lattice.h_y_km = 5e-324; }, "lattice tables: needs");
  refused([](Scenario& s) { s.lattice.lambda_y = 1e6; }, "lattice tables: needs");
  refused([](Scenario& s) { s.lattice.lambda_z = 1e300; }, "lattice tables: needs");
  refused(
      [](Scenario& s) {
        s.lattice.n.reset();
        s.lattice.h_x_km = 1e-300;
      },
      "lattice tables: needs");
  // Refused earlier, by the rule that meets them first (S placed at an infinite multiple of h_z).
  refused([](Scenario& s) { s.lattice.h_z_km = 5e-324; }, "start");
  refused([](Scenario& s) { s.terrain.extent.y_max_km = 1e308; }, "terrain.extent_km");
}

TEST(Counts, IntIndexLimitsHoldPastARaisedMemoryLimit) {
  // With the memory limit out of the way the count rules still stop what int indices cannot
  // hold: rows (and a row plus a move), nodes per plane, turn table entries, decisions.
  ProblemOptions po;
  po.max_memory_bytes = std::uint64_t{1} << 62;
  auto refused = [&](auto edit, const std::string& names) {
    Scenario s = small_paper(5);
    edit(s);
    const std::string msg = error_of([&] { Problem::build(s, po); });
    EXPECT_TRUE(contains(msg, names)) << msg;
    EXPECT_FALSE(contains(msg, "needs about")) << msg;
  };
  refused([](Scenario& s) { s.lattice.h_y_km = 1e-8; }, "row index");
  refused([](Scenario& s) { s.lattice.h_z_km = 1e-9; }, "altitude levels");
  refused(
      [](Scenario& s) {
        s.lattice.h_y_km = 5e-7;  // 2e8 rows x 13 levels; l_y = 1 keeps the turn table in range
        s.lattice.lambda_y = 0.1;
      },
      "nodes per plane");
  refused([](Scenario& s) { s.lattice.lambda_y = 2e3; }, "turn table entries");
  refused(
      [](Scenario& s) {
        s.lattice.lambda_y = 1e5;
        s.lattice.lambda_z = 1e5;
      },
      "decisions per node");
}

TEST(Counts, ExtentsOf1e9KmAreRefusedBeforeAllocation) {
  Scenario s = Scenario::paper();
  s.terrain.extent = {0.0, 1e9, 0.0, 1e9};
  const std::string msg = error_of<MemoryLimitError>([&] { Problem::build(s); });
  EXPECT_TRUE(contains(msg, "lattice tables: needs about")) << msg;
  EXPECT_TRUE(contains(msg, "over the memory limit")) << msg;
}

TEST(Counts, RefinementR64IsRefusedWithTheEstimate) {
  // Sweep (a) of the scaling study at r = 64: h_y / r, h_z / r, lambda * r.
  Scenario s = Scenario::paper();
  s.lattice.h_y_km /= 64;
  s.lattice.h_z_km /= 64;
  s.lattice.lambda_y *= 64;
  s.lattice.lambda_z *= 64;
  const std::string msg = error_of<MemoryLimitError>([&] { Problem::build(s); });
  EXPECT_TRUE(contains(msg, "TiB") || contains(msg, "PiB")) << msg;
}

// ---------------------------------------------------------------------------------------------
// Finite terrain

TEST(FiniteTerrain, SineArgumentsThatOverflowAreRefused) {
  // d or f = 1e308 made the terrain NaN; S and T were placed at NaN and the run ended
  // "infeasible".
  for (const char* key : {"d", "f"}) {
    Scenario s = Scenario::paper();
    (key[0] == 'd' ? s.terrain.sine.d : s.terrain.sine.f) = 1e308;
    const std::string msg = error_of([&] { s.validate(); });
    EXPECT_TRUE(contains(msg, std::string("terrain.") + key)) << msg;
    EXPECT_TRUE(contains(msg, "finite everywhere in the map")) << msg;
  }
  Scenario s = Scenario::paper();
  s.terrain.sine.b = 1e308;
  s.terrain.sine.c = 1e308;
  EXPECT_THROW(s.validate(), InputError);
  Scenario corner = Scenario::paper();
  corner.terrain.extent.x_max_km = 1e200;
  EXPECT_THROW(corner.validate(), InputError);
  EXPECT_NO_THROW(Scenario::paper().validate());
}

TEST(FiniteTerrain, RasterScaleThatOverflowsIsRefused) {
  TempDir dir("limits_raster");
  const std::string path = dir.file("dem.asc");
  uavplan_test::write_text(path,
                           "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n"
                           "1 2 3\n4 5 6\n7 8 9\n");
  const std::string msg = error_of([&] { RasterTerrain::load(path, RasterOptions{1.0, 1e308}); });
  EXPECT_TRUE(contains(msg, "terrain.z_to_km")) << msg;
}

// ---------------------------------------------------------------------------------------------
// Memory estimates and the limit

TEST(Memory, LatticeEstimateBoundsWhatIsAllocated) {
  struct Config {
    int n;
    int r;
    bool prune;
    int threads;
  };
  for (const Config c : {Config{20, 1, true, 1}, Config{20, 1, false, 2}, Config{40, 2, true, 2},
                         Config{9, 1, false, 1}}) {
    Scenario s = small_paper(c.n);
    s.lattice.h_y_km /= c.r;
    s.lattice.h_z_km /= c.r;
    s.lattice.lambda_y *= c.r;
    s.lattice.lambda_z *= c.r;
    ProblemOptions po;
    po.prune_unreachable = c.prune;
    po.threads = c.threads;
    const Problem p = Problem::build(s, po);
    LatticeOptions lo;
    lo.prune_unreachable = c.prune;
    lo.threads = c.threads;
    const double estimate =
        estimate_lattice_memory(make_lattice_shape(p.scenario(), p.terrain().extent(), p.start(),
                                                   p.target(), p.n(), p.l_y(), p.l_z()),
                                lo)
            .bytes;
    const double measured = static_cast<double>(p.lattice().stats().memory_bytes);
    EXPECT_GE(estimate, measured) << "n " << c.n << " r " << c.r << " prune " << c.prune;
    // An upper bound, but not a useless one: within 1.5x of the tables plus 1 MB of fixed parts.
    EXPECT_LE(estimate, 1.5 * measured + 1e6) << "n " << c.n << " r " << c.r;
  }
}

TEST(Memory, LimitRefusesTheLatticeWithEstimateLimitAndKeys) {
  ProblemOptions po;
  po.max_memory_bytes = 64 * 1024;
  const std::string msg = error_of<MemoryLimitError>([&] { Problem::build(small_paper(20), po); });
  EXPECT_TRUE(contains(msg, "needs about")) << msg;
  EXPECT_TRUE(contains(msg, "memory limit of 64.0 KiB")) << msg;
  EXPECT_TRUE(contains(msg, "lattice.lambda_y")) << msg;
  po.max_memory_bytes = 0;  // the default
  EXPECT_NO_THROW(Problem::build(small_paper(20), po));
}

TEST(Memory, PopulationsAreCheckedBeforeAllocation) {
  const Problem p = Problem::build(small_paper(8));
  const auto ga = make_planner("ga", {{"population", 1000000000}, {"generations", 10}});
  std::string msg =
      error_of<MemoryLimitError>([&] { ga->plan(p, uavplan_test::plan_request(1, 1)); });
  EXPECT_TRUE(contains(msg, "options.population")) << msg;
  const auto dpga = make_planner("dpga", {{"q", 2}, {"stage_population", 1000000000}});
  msg = error_of<MemoryLimitError>([&] { dpga->plan(p, uavplan_test::plan_request(1, 2)); });
  EXPECT_TRUE(contains(msg, "options.stage_population")) << msg;
  // The DP's own tables follow the request's limit.
  PlanRequest tight = uavplan_test::plan_request(1, 1);
  tight.max_memory_bytes = 1024;
  msg = error_of<MemoryLimitError>([&] { make_planner("dp", json::object())->plan(p, tight); });
  EXPECT_TRUE(contains(msg, "dp:")) << msg;
}

TEST(Memory, RasterHeaderIsCheckedBeforeTheBodyIsRead) {
  // A header declaring 20000 x 20000 cells with a 3-line body allocated 3.2 GB.
  TempDir dir("limits_big_raster");
  const std::string path = dir.file("big.asc");
  uavplan_test::write_text(path,
                           "ncols 20000\nnrows 20000\nxllcorner 0\nyllcorner 0\ncellsize 1\n"
                           "1 2 3\n4 5 6\n7 8 9\n");
  // Refused before the body is read, by the file-size check of the header (a body too short
  // for the cells it declares) or by the memory estimate, whichever meets it first.
  const std::string msg = error_of<InputError>(
      [&] { RasterTerrain::load(path, RasterOptions{}, std::uint64_t{64} << 20); });
  EXPECT_TRUE(contains(msg, "20000 x 20000")) << msg;
}

TEST(Memory, Table2CountsTheLatticesItHoldsTogether) {
  ExperimentOptions o;
  o.table2_n = {1000000};
  o.runs = 1;
  o.plots = false;
  TempDir dir("limits_table2");
  o.out_dir = dir.file("out");
  const std::string msg = error_of<MemoryLimitError>([&] { run_experiment("table2", o); });
  EXPECT_TRUE(contains(msg, "--table2-n: 1000000")) << msg;
  EXPECT_TRUE(contains(msg, "needs about")) << msg;
}

TEST(Memory, SizesParse) {
  EXPECT_EQ(parse_memory_size("1000", "x"), 1000u);
  EXPECT_EQ(parse_memory_size("4K", "x"), 4096u);
  EXPECT_EQ(parse_memory_size("1.5M", "x"), 1572864u);
  EXPECT_EQ(parse_memory_size("2GiB", "x"), std::uint64_t{2} << 30);
  for (const char* bad : {"", "-1", "0", "4X", "G", "1e400", "99999999999T"}) {
    EXPECT_THROW(parse_memory_size(bad, "x"), InputError) << bad;
  }
  EXPECT_GT(default_memory_limit_bytes(), 0u);
}

// ---------------------------------------------------------------------------------------------
// Exceptions inside parallel regions

TEST(Parallel, LowestFailingIndexIsRethrownWhateverTheThreadCount) {
  for (int threads : {1, 2, 4}) {
    ParallelErrors errors;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int i = 0; i < 64; ++i) {
      errors.run(i, [i] {
        if (i == 9 || i == 40) throw std::runtime_error("failed at " + std::to_string(i));
      });
    }
    EXPECT_TRUE(errors.failed());
    try {
      errors.rethrow();
      ADD_FAILURE() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "failed at 9");
    }
  }
}

TEST(Parallel, DpgaStagesWithMoreThan1024DecisionsRunOnAnyThreadCount) {
  // More than 1024 decisions per node used to make the segment GA throw inside DPGA's parallel
  // region (which aborted the process, then became an InputError). The GA operators' candidate
  // lists now follow the lattice's size (per-thread buffers), so the stages run, and give the
  // same result on one thread as on two. The rethrow itself is tested just above.
  Scenario s = small_paper(5);
  s.lattice.lambda_y = 3.3;  // l_y = l_z = round(3.3 * 24.25 / 5) = 16: 33^2 = 1089 decisions
  s.lattice.lambda_z = 3.3;
  const Problem p = Problem::build(s);
  ASSERT_GT(p.lattice().decisions(), 1024);
  const auto dpga = make_planner("dpga", {{"q", 2}});
  const PlanResult one = dpga->plan(p, uavplan_test::plan_request(1, 1));
  const PlanResult two = dpga->plan(p, uavplan_test::plan_request(1, 2));
  ASSERT_EQ(one.status, PlanStatus::solved) << one.message;
  ASSERT_EQ(two.status, PlanStatus::solved) << two.message;
  EXPECT_EQ(one.cost(), two.cost());
}

TEST(Parallel, ExceptionInALatticeWorkerReachesTheCaller) {
  ProblemOptions po;
  po.threads = 2;
  po.progress = [](double fraction, const std::string&) {
    if (fraction > 0.3) throw std::runtime_error("progress sink failed");
  };
  EXPECT_THROW(Problem::build(small_paper(10), po), std::runtime_error);
}

TEST(Parallel, ThreadCountIsBounded) {
  const Problem p = Problem::build(small_paper(5));
  EXPECT_THROW(make_planner("ga", json::object())->plan(p, uavplan_test::plan_request(1, 100000)),
               InputError);
  ProblemOptions po;
  po.threads = 100000;
  EXPECT_THROW(Problem::build(small_paper(5), po), InputError);
}

// ---------------------------------------------------------------------------------------------
// JSON input

TEST(Json, DeepNestingIsRefusedWithoutOverflowingTheStack) {
  const std::string deep = std::string(200000, '[') + std::string(200000, ']');
  const std::string msg = error_of([&] { read_json(deep, "scenario"); });
  EXPECT_TRUE(contains(msg, "nested deeper than")) << msg;
  TempDir dir("limits_json");
  const std::string path = dir.file("deep.json");
  uavplan_test::write_text(path, "{\"name\": " + deep + "}");
  EXPECT_THROW(load_scenario_file(path), InputError);
}

TEST(Json, NumberOverflowNamesTheKey) {
  // 1e999 exited 3 (an uncaught json::out_of_range).
  json j = scenario_json(Scenario::paper());
  std::string text = j.dump();
  const std::string from = "\"z_max_km\":6.0";
  ASSERT_TRUE(contains(text, from)) << text;
  text.replace(text.find(from), from.size(), "\"z_max_km\":1e999");
  TempDir dir("limits_number");
  const std::string path = dir.file("s.json");
  uavplan_test::write_text(path, text);
  const std::string msg = error_of([&] { load_scenario_file(path); });
  EXPECT_TRUE(contains(msg, "constraints.z_max_km: 1e999: number out of range")) << msg;
}

TEST(Json, MisspeltTerrainKindIsNamed) {
  json j = scenario_json(Scenario::paper());
  j["terrain"]["kind"] = "geo-raster";
  j["frame"] = json::object();
  const std::string msg = error_of([&] { scenario_from_json(j); });
  EXPECT_TRUE(contains(msg, "terrain.kind: \"geo-raster\": unknown kind")) << msg;
  EXPECT_TRUE(contains(msg, "geo_raster")) << msg;
}

TEST(Json, PlaneCountIsEchoedAsGiven) {
  // A geo lattice.n of 2^64 - 1 was echoed as -1.
  json g = geo_test::geo_scenario("dem.tif", 7.0, 46.0, 7.01, 46.0, 3000.0);
  g["lattice"]["n"] = 18446744073709551615ull;
  std::string msg = error_of([&] { scenario_from_json(g); });
  EXPECT_TRUE(contains(msg, "lattice.n: 18446744073709551615")) << msg;
  json k = scenario_json(Scenario::paper());
  k["lattice"]["n"] = 18446744073709551615ull;
  msg = error_of([&] { scenario_from_json(k); });
  EXPECT_TRUE(contains(msg, "lattice.n: 18446744073709551615")) << msg;
}

TEST(Json, QuotedValuesAreBounded) {
  json j = scenario_json(Scenario::paper());
  j["name"] = json::array();
  for (int i = 0; i < 100000; ++i) j["name"].push_back(i);
  const std::string msg = error_of([&] { scenario_from_json(j); });
  EXPECT_LT(msg.size(), 200u) << msg;
  EXPECT_TRUE(contains(msg, "an array of 100000 elements")) << msg;
}

TEST(Csv, UnderflowIsZeroAndOverflowIsOutOfRange) {
  // 1e-400 was called "not a finite number".
  TempDir dir("limits_csv");
  const std::string tiny = dir.file("tiny.csv"), huge = dir.file("huge.csv");
  uavplan_test::write_text(tiny, "x,y,z\n1e-400,0,1\n2,3,4\n");
  const Trajectory t = read_trajectory_csv(tiny);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].x, 0.0);
  uavplan_test::write_text(huge, "x,y,z\n1e999,0,1\n2,3,4\n");
  const std::string msg = error_of([&] { read_trajectory_csv(huge); });
  EXPECT_TRUE(contains(msg, "\"1e999\" is out of range")) << msg;
}

// ---------------------------------------------------------------------------------------------
// Command line

class LimitsCli : public ::testing::Test {
 protected:
  TempDir dir_{"limits_cli"};
  std::string scenario_file(const Scenario& s) {
    const std::string path = dir_.file("scenario.json");
    uavplan_test::write_text(path, scenario_to_json(s).dump(2));
    return path;
  }
};

TEST_F(LimitsCli, TinySamplingStepIsExit2NeverFeasible) {
  Scenario s = small_paper(5);
  s.constraints.sampling_step_km = 1e-9;
  const CliRun r = run_cli(dir_, "plan --scenario " + quote(scenario_file(s)));
  EXPECT_EQ(r.code, 2) << r.out << r.err;
  EXPECT_TRUE(contains(r.err, "constraints.sampling_step_km")) << r.err;
  EXPECT_FALSE(contains(r.out, "solved")) << r.out;
}

TEST_F(LimitsCli, NumberOverflowIsExit2) {
  std::string text = scenario_to_json(small_paper(5)).dump();
  text.replace(text.find("\"z_max_km\":6.0"), 14, "\"z_max_km\":1e999");
  const std::string path = dir_.file("overflow.json");
  uavplan_test::write_text(path, text);
  const CliRun r = run_cli(dir_, "plan --quiet --scenario " + quote(path));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "constraints.z_max_km")) << r.err;
}

TEST_F(LimitsCli, SeedsOutsideUint64AreRefused) {
  for (const char* seed : {"-1", "18446744073709551616", "1.5", "abc"}) {
    const CliRun r = run_cli(dir_, std::string("plan --quiet --n 4 --seed=") + seed);
    EXPECT_EQ(r.code, 2) << seed << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "--seed")) << r.err;
  }
  const CliRun ok = run_cli(dir_, "plan --n 10 --algo ga --seed 18446744073709551615");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_TRUE(contains(ok.out, "seed      18446744073709551615")) << ok.out;
}

TEST_F(LimitsCli, ThreadsAreBounded) {
  const CliRun r = run_cli(dir_, "plan --quiet --n 4 --threads 100000");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--threads")) << r.err;
  EXPECT_TRUE(contains(r.err, "[0, 1024]")) << r.err;
  const CliRun e =
      run_cli(dir_, "experiment table2 --threads 5000 --no-plots --out " + quote(dir_.file("x")));
  EXPECT_EQ(e.code, 2) << e.err;
}

TEST_F(LimitsCli, MaxMemoryRefusesWithTheEstimate) {
  const CliRun r = run_cli(dir_, "plan --quiet --max-memory 100K");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "needs about")) << r.err;
  EXPECT_TRUE(contains(r.err, "100.0 KiB")) << r.err;
  const CliRun bad = run_cli(dir_, "plan --quiet --max-memory lots");
  EXPECT_EQ(bad.code, 2) << bad.err;
  EXPECT_TRUE(contains(bad.err, "--max-memory")) << bad.err;
}

// ---------------------------------------------------------------------------------------------
// The geo path: planning grid and source window under --max-memory

// `uavplan ARGS` in a child of its own, so that wait4 reports that process's peak resident set.
struct PeakRun {
  int code = -1;
  double peak_mib = 0.0;
  std::string err;
};

PeakRun run_cli_peak(const TempDir& dir, const std::vector<std::string>& args) {
  const std::string err_path = dir.file("peak_stderr.txt");
  const pid_t pid = fork();
  if (pid == 0) {
    const int out = open("/dev/null", O_WRONLY);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> argv{const_cast<char*>(UAVPLAN_CLI)};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(UAVPLAN_CLI, argv.data());
    _exit(127);
  }
  PeakRun r;
  int status = 0;
  rusage usage{};
  if (pid < 0 || wait4(pid, &status, 0, &usage) != pid) return r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.peak_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
  r.err = uavplan_test::read_text(err_path);
  return r;
}

// The MiB figure of "needs about X MiB" in a message; -1 when there is none.
double needed_mib(const std::string& msg) {
  const std::string key = "needs about ";
  const auto at = msg.find(key);
  if (at == std::string::npos) return -1.0;
  const double v = std::stod(msg.substr(at + key.size()));
  const std::string unit = msg.substr(msg.find(' ', at + key.size()) + 1, 3);
  return unit == "GiB" ? v * 1024.0 : unit == "MiB" ? v : unit == "KiB" ? v / 1024.0 : -1.0;
}

TEST_F(LimitsCli, GeoPlanningGridIsRefusedBeforeItIsAllocated) {
  // The planning grid was outside --max-memory: at 8M with a 2 m grid a geo plan exited 0 at
  // 268 MB. The grid is now estimated (32 B a node) and refused before any of it exists.
  UAVPLAN_REQUIRE_DATA();
  json g = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12,
                                  -105.49, 40.15, 3800);
  // Fine enough that the grid dwarfs the process itself (about 90 MiB under ASan).
  g["terrain"]["cell_m"] = 0.5;
  const std::string fine = dir_.file("fine.json");
  uavplan_test::write_text(fine, g.dump());
  const PeakRun refused =
      run_cli_peak(dir_, {"plan", "--quiet", "--scenario", fine, "--max-memory", "8M"});
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_TRUE(contains(refused.err, "planning grid (")) << refused.err;
  EXPECT_TRUE(contains(refused.err, "terrain.cell_m = 0.5 m")) << refused.err;
  EXPECT_TRUE(contains(refused.err, "8.0 MiB")) << refused.err;
  EXPECT_TRUE(contains(refused.err, "terrain.cell_m (coarser)")) << refused.err;
  const double grid_mib = needed_mib(refused.err);
  // About 5 km x 1.2 km of nodes 0.5 m apart, 32 B each.
  EXPECT_GT(grid_mib, 600.0) << refused.err;
  EXPECT_LT(refused.peak_mib, grid_mib / 3.0) << "refused after allocating: " << refused.err;

  // A grid that fits plans, and really takes about what was estimated.
  g["terrain"]["cell_m"] = 1.0;
  const std::string coarser = dir_.file("coarser.json");
  uavplan_test::write_text(coarser, g.dump());
  const PeakRun estimate =
      run_cli_peak(dir_, {"plan", "--quiet", "--scenario", coarser, "--max-memory", "1M"});
  EXPECT_EQ(estimate.code, 2) << estimate.err;
  const double coarser_mib = needed_mib(estimate.err);
  EXPECT_NEAR(coarser_mib, grid_mib / 4.0, grid_mib / 40.0) << estimate.err;
  const PeakRun planned =
      run_cli_peak(dir_, {"plan", "--quiet", "--scenario", coarser, "--max-memory", "1G"});
  EXPECT_EQ(planned.code, 0) << planned.err;
  EXPECT_GT(planned.peak_mib, 0.9 * coarser_mib) << "the estimate is not what the grid takes";
}

TEST_F(LimitsCli, GeoSourceWindowIsCountedWithTheGrid) {
  // A grid as coarse as the source leaves the window as the larger part: the second check
  // (after the nodes are traced, before the read) names it.
  UAVPLAN_REQUIRE_DATA();
  json g = geo_test::geo_scenario(geo_test::data_file("srtmgl3_boulder_co.asc"), -105.53, 40.12,
                                  -105.49, 40.15, 3800);
  g["terrain"]["cell_m"] = 500.0;
  const std::string path = dir_.file("coarse.json");
  uavplan_test::write_text(path, g.dump());
  const CliRun r = run_cli(dir_, "plan --quiet --max-memory 3K --scenario " + quote(path));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "source cells of ")) << r.err;
  EXPECT_TRUE(contains(r.err, "with the planning grid")) << r.err;
}

TEST_F(LimitsCli, Table4StagesOutOfRangeAreRefusedNotClamped) {
  const CliRun r = run_cli(dir_,
                           "experiment table4 --table4-q 1000 --runs 1 --no-plots --quiet "
                           "--out " +
                               quote(dir_.file("t4")));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "--table4-q: 1000: must be in [1, n - 1 = 19]")) << r.err;
  const CliRun s = run_cli(dir_, "experiment scaling --table4-q 1000 --no-plots --quiet --out " +
                                     quote(dir_.file("sc")));
  EXPECT_EQ(s.code, 2) << s.err;
  EXPECT_TRUE(contains(s.err, "--table4-q: 1000")) << s.err;
}

TEST_F(LimitsCli, OffMapNodesPrintNoMetrics) {
  const std::string csv = dir_.file("off.csv");
  uavplan_test::write_text(csv, "x,y,z\n2.4,5.4,1.0\n50,500,1.0\n99.4,99.4,1.0\n");
  const CliRun r = run_cli(dir_, "eval " + quote(csv));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_TRUE(contains(r.out, "length_km         n/a")) << r.out;
  EXPECT_FALSE(contains(r.out, "length_km         0.000")) << r.out;
}

TEST_F(LimitsCli, DeepOptionJsonIsExit2) {
  // 60,000 characters: within the kernel's 128 KiB limit on one argument.
  const std::string deep = std::string(30000, '[') + std::string(30000, ']');
  const CliRun r = run_cli(dir_, "plan --quiet --n 4 --opt x=" + deep);
  EXPECT_EQ(r.code, 2) << r.err.substr(0, 300);
  EXPECT_TRUE(contains(r.err, "nested deeper than")) << r.err.substr(0, 300);
}

}  // namespace
