// The experiments at a tiny size: every experiment writes runs.csv with the documented columns,
// summary.json and report.md with its tables; the DP's value is the minimum of every comparison
// on its problem; probabilities lie in [0, 1]. Figures are checked only where python3 with
// matplotlib is installed. No wall-time assertions: the machine is shared.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "experiment/context.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/plot.hpp"
#include "uavplan/experiment/runner.hpp"
#include "uavplan/planners/registry.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using uavplan::ExperimentOptions;

namespace {

const std::vector<std::string> kColumns = {"experiment",  "scenario",  "variant", "n",
                                           "planner",     "options",   "run",     "seed",
                                           "status",      "cost",      "gap_pct", "optimal",
                                           "evaluations", "lattice_s", "wall_s",  "total_s"};

// RFC 4180 fields: quoted fields may hold commas and doubled quotes.
std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

using Row = std::map<std::string, std::string>;

std::vector<Row> read_runs(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(split_csv(line), kColumns);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split_csv(line);
    EXPECT_EQ(f.size(), kColumns.size()) << line;
    Row r;
    for (std::size_t i = 0; i < f.size() && i < kColumns.size(); ++i) r[kColumns[i]] = f[i];
    rows.push_back(r);
  }
  return rows;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The DP is exact on the lattice every planner searches: no solved run of any planner on the
// same problem (experiment, variant) may cost less than the DP's, and the DP's own gap is 0.
void expect_dp_minimum(const std::vector<Row>& rows) {
  std::map<std::string, double> dp;
  for (const Row& r : rows) {
    if (r.at("planner") == "dp" && r.at("status") == "solved") {
      dp[r.at("experiment") + "|" + r.at("variant")] = std::stod(r.at("cost"));
    }
  }
  int compared = 0;
  for (const Row& r : rows) {
    const auto it = dp.find(r.at("experiment") + "|" + r.at("variant"));
    if (it == dp.end() || r.at("status") != "solved" || r.at("cost").empty()) continue;
    const double c = std::stod(r.at("cost"));
    EXPECT_GE(c, it->second - 1e-9 * std::abs(it->second))
        << r.at("planner") << " " << r.at("variant");
    EXPECT_FALSE(r.at("gap_pct").empty());
    EXPECT_GE(std::stod(r.at("gap_pct")), -1e-7);
    if (r.at("planner") == "dp") {
      EXPECT_EQ(r.at("optimal"), "1");
    }
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

ExperimentOptions tiny(const std::string& name) {
  ExperimentOptions o;
  // The process id keeps concurrent runs of the suite (other checkouts, CI jobs) apart.
  o.out_dir = (fs::temp_directory_path() /
               ("uavplan_test_experiment_" + name + "_" + std::to_string(::getpid())))
                  .string();
  fs::remove_all(o.out_dir);
  o.runs = 2;
  o.table2_n = {10, 20};
  o.stages_q = {1, 2, 3};
  o.max_r = 2;
  o.scaling_runs = 1;
  o.dp_time_limit_s = 60.0;
  o.plots = false;
  return o;
}

bool plotting_available() {
  try {
    uavplan::find_plot_environment();
    return true;
  } catch (const uavplan::ToolError&) {
    return false;
  }
}

}  // namespace

TEST(Experiment, Table2WritesRunsSummaryAndReport) {
  const ExperimentOptions o = tiny("table2");
  const uavplan::ExperimentOutput out = uavplan::run_table2(o);
  const std::vector<Row> rows = read_runs(out.runs_csv);
  EXPECT_EQ(rows.size(), 2u * 2u * 2u);  // runs x n x {dp, ga}
  expect_dp_minimum(rows);
  for (const Row& r : rows) {
    EXPECT_EQ(r.at("experiment"), "table2");
    EXPECT_TRUE(r.at("n") == "10" || r.at("n") == "20");
  }
  const json s = json::parse(slurp(out.summary_json));
  ASSERT_EQ(s["experiments"]["table2"]["rows"].size(), 2u);
  const std::string md = slurp(out.report_md);
  EXPECT_NE(md.find("## Table 2"), std::string::npos);
  EXPECT_NE(md.find("37.51"), std::string::npos);  // the paper's value beside ours
  EXPECT_NE(md.find("| n | DP value | DP time/s | GA value | GA time/s |"), std::string::npos);
  EXPECT_NE(md.find("cannot be compared"), std::string::npos);
}

// An error in the middle of `all` (here the progress callback throwing, as a cancelling caller
// would) reaches the caller, but the runs finished before it are written, and the report says
// what stopped.
TEST(Experiment, AnErrorMidwayKeepsTheRunsSoFar) {
  ExperimentOptions o = tiny("error_midway");
  o.progress = [](const uavplan::ExperimentProgress& p) {
    if (p.experiment == "stages" && p.done >= 3) throw std::runtime_error("cancelled by caller");
  };
  EXPECT_THROW(uavplan::run_all(o), std::runtime_error);
  const std::vector<Row> rows = read_runs((fs::path(o.out_dir) / "runs.csv").string());
  int table2 = 0, stages = 0;
  for (const Row& r : rows) {
    table2 += r.at("experiment") == "table2";
    stages += r.at("experiment") == "stages";
  }
  EXPECT_EQ(table2, 2 * 2 * 2);  // the whole of table2
  EXPECT_GE(stages, 3);          // and the stages runs done before the error
  const std::string md = slurp((fs::path(o.out_dir) / "report.md").string());
  EXPECT_NE(md.find("experiment `stages` stopped by an error: cancelled by caller"),
            std::string::npos);
  EXPECT_NE(md.find("## Table 2"), std::string::npos);
}

TEST(Experiment, SeedsAreDeterministicAndSharedAcrossPlanners) {
  const ExperimentOptions o = tiny("seeds");
  const std::vector<Row> a = read_runs(uavplan::run_table2(o).runs_csv);
  const std::vector<Row> b = read_runs(uavplan::run_table2(o).runs_csv);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].at("seed"), b[i].at("seed"));
    EXPECT_EQ(a[i].at("cost"), b[i].at("cost"));  // same seed, same result
  }
  std::map<std::string, std::string> seed_of_run;
  for (const Row& r : a) {
    auto [it, fresh] = seed_of_run.emplace(r.at("run"), r.at("seed"));
    if (!fresh) {
      EXPECT_EQ(it->second, r.at("seed")) << "run " << r.at("run");
    }
  }
  EXPECT_NE(seed_of_run.at("0"), seed_of_run.at("1"));
}

TEST(Experiment, StagesProbabilitiesInUnitInterval) {
  const ExperimentOptions o = tiny("stages");
  const uavplan::ExperimentOutput out = uavplan::run_stages(o);
  const std::vector<Row> rows = read_runs(out.runs_csv);
  expect_dp_minimum(rows);
  const json s = json::parse(slurp(out.summary_json))["experiments"]["stages"];
  ASSERT_EQ(s["budgets"].size(), 2u);
  for (const json& b : s["budgets"]) {
    ASSERT_EQ(b["points"].size(), 3u);
    for (const json& p : b["points"]) {
      const double pr = p["p_optimal"].get<double>();
      EXPECT_GE(pr, 0.0);
      EXPECT_LE(pr, 1.0);
      EXPECT_LE(p["p_low"].get<double>(), pr + 1e-12);
      EXPECT_GE(p["p_high"].get<double>(), pr - 1e-12);
    }
  }
  const std::string md = slurp(out.report_md);
  EXPECT_NE(md.find("## Figures 5 and 6"), std::string::npos);
  EXPECT_NE(md.find("P(optimum)"), std::string::npos);
}

TEST(Experiment, Table4DpIsTheMinimumAndResultsAreWritten) {
  const ExperimentOptions o = tiny("table4");
  const uavplan::ExperimentOutput out = uavplan::run_table4(o);
  const std::vector<Row> rows = read_runs(out.runs_csv);
  EXPECT_EQ(rows.size(), 2u * 4u);  // runs x {dp, ga, dpga fixed, dpga eq. 18}
  expect_dp_minimum(rows);
  EXPECT_TRUE(fs::exists(fs::path(o.out_dir) / "data" / "table4_dp_result.json"));
  const std::string md = slurp(out.report_md);
  EXPECT_NE(md.find("## Table 4"), std::string::npos);
  EXPECT_NE(md.find("37.64"), std::string::npos);
  EXPECT_NE(md.find("11.68"), std::string::npos);
}

TEST(Experiment, ScalingReportsSizesGapsAndExponents) {
  const ExperimentOptions o = tiny("scaling");
  const uavplan::ExperimentOutput out = uavplan::run_scaling(o);
  const std::vector<Row> rows = read_runs(out.runs_csv);
  expect_dp_minimum(rows);
  const json s = json::parse(slurp(out.summary_json))["experiments"]["scaling"];
  ASSERT_EQ(s["sweeps"].size(), 2u);
  for (const json& sw : s["sweeps"]) {
    ASSERT_EQ(sw["points"].size(), 2u);  // r = 1, 2 (the DP stays far below 60 s)
    EXPECT_LT(sw["points"][0]["edges"].get<long>(), sw["points"][1]["edges"].get<long>());
    for (const char* p : {"dp", "ga", "dpga", "astar"}) {
      EXPECT_TRUE(sw["exponents"][p]["search_vs_edges"].is_number()) << p;
    }
    // The best-first planner reaches the DP optimum at every size, checking fewer edges than
    // the tables hold.
    for (const json& pt : sw["points"]) {
      const json& a = pt["planners"]["astar"];
      EXPECT_EQ(a["solved"].get<long>(), 1);
      EXPECT_EQ(a["optimal_runs"].get<long>(), 1);
      EXPECT_LT(pt["astar_edge_checks"].get<long>(), pt["edges"].get<long>());
    }
  }
  const std::string md = slurp(out.report_md);
  EXPECT_NE(md.find("Growth exponents"), std::string::npos);
  EXPECT_NE(md.find("Verdict"), std::string::npos);
  // The closing sentence follows the counts: "any size" only when DPGA was never faster.
  int faster = 0;
  for (const json& sw : s["sweeps"]) faster += sw["dpga_faster_than_dp_search"].get<int>();
  EXPECT_EQ(md.find("does not hold at any size measured") != std::string::npos, faster == 0);
  EXPECT_EQ(md.find("holds here only at the sizes counted above") != std::string::npos, faster > 0);
}

// Past the DP's memory limit only the best-first planner goes on, and the table says so.
TEST(Experiment, ScalingGoesOnWithTheExactPlannerAloneWhenTheTablesWouldNotFit) {
  ExperimentOptions o = tiny("scaling_astar_only");
  // r = 1 needs about 0.78 MB of tables by estimate_lattice_memory (live nodes only).
  o.max_lattice_mb = 0.5;
  const uavplan::ExperimentOutput out = uavplan::run_scaling(o);
  const json s = json::parse(slurp(out.summary_json))["experiments"]["scaling"];
  const json& pts = s["sweeps"][0]["points"];
  ASSERT_EQ(pts.size(), 2u);
  for (const json& pt : pts) {
    EXPECT_FALSE(pt["tables"].get<bool>());
    EXPECT_FALSE(pt["planners"].contains("dp"));
    EXPECT_EQ(pt["planners"]["astar"]["solved"].get<long>(), 1);
  }
  EXPECT_NE(s["sweeps"][0]["stopped"].get<std::string>().find("--max-lattice-mb"),
            std::string::npos);
  EXPECT_NE(slurp(out.report_md).find("not run"), std::string::npos);
}

TEST(Experiment, AllRunsEveryExperimentWithProgress) {
  ExperimentOptions o = tiny("all");
  o.runs = 1;
  o.max_r = 1;
  std::map<std::string, long> seen;
  o.progress = [&](const uavplan::ExperimentProgress& p) {
    seen[p.experiment] = std::max(seen[p.experiment], p.done);
    EXPECT_EQ(p.experiment_count, 4);
    EXPECT_LE(p.done, p.total);
  };
  const uavplan::ExperimentOutput out = uavplan::run_all(o);
  for (const char* e : {"table2", "stages", "table4", "scaling"}) {
    EXPECT_GT(seen[e], 0) << e;
    EXPECT_TRUE(out.summary["experiments"].contains(e)) << e;
  }
  const std::string md = slurp(out.report_md);
  for (const char* h : {"## Table 2", "## Figures 5 and 6", "## Table 4", "## Scaling"}) {
    EXPECT_NE(md.find(h), std::string::npos) << h;
  }
}

TEST(Experiment, BadOptionsNameTheOption) {
  ExperimentOptions o = tiny("bad");
  o.max_r = 0;
  try {
    uavplan::run_scaling(o);
    FAIL() << "expected InputError";
  } catch (const uavplan::InputError& e) {
    EXPECT_EQ(e.field(), "--max-r");
  }
  o = tiny("bad");
  o.stages_q = {0};
  EXPECT_THROW(uavplan::run_stages(o), uavplan::InputError);
  EXPECT_THROW(uavplan::run_experiment("tabel2", tiny("bad")), uavplan::InputError);
}

TEST(Experiment, FiguresArePngAndSvg) {
  ASSERT_TRUE(plotting_available()) << "python3 with matplotlib not installed (apt-get install "
                                       "python3-matplotlib; ./test.sh does)";
  ExperimentOptions o = tiny("figures");
  o.runs = 1;
  o.max_r = 1;
  o.plots = true;
  const uavplan::ExperimentOutput out = uavplan::run_all(o);
  EXPECT_TRUE(out.warnings.empty());
  for (const char* stem : {"fig1_terrain", "fig5_probability", "fig6_time", "fig7_trajectories",
                           "convergence", "scaling_time"}) {
    for (const char* ext : {".png", ".svg"}) {
      const fs::path f = fs::path(o.out_dir) / "figures" / (std::string(stem) + ext);
      ASSERT_TRUE(fs::exists(f)) << f;
      EXPECT_GT(fs::file_size(f), 1000u) << f;
    }
  }
  // `uavplan plot` on a result written by the experiment.
  const std::string result = (fs::path(o.out_dir) / "data" / "table4_dp_result.json").string();
  const std::string dir = (fs::path(o.out_dir) / "plot").string();
  const std::vector<std::string> figs = uavplan::plot_result_file(result, dir);
  ASSERT_EQ(figs.size(), 4u);
  for (const std::string& f : figs) EXPECT_GT(fs::file_size(f), 1000u) << f;
}

#ifdef UAVPLAN_CLI
TEST(ExperimentCli, BadInputExitsTwo) {
  auto rc = [](const std::string& args) {
    const int s = std::system((std::string(UAVPLAN_CLI) + " " + args + " >/dev/null 2>&1").c_str());
    return WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  };
  EXPECT_EQ(rc("experiment tabel2"), 2);
  EXPECT_EQ(rc("experiment table2 --runs 0"), 2);
  EXPECT_EQ(rc("experiment scaling --dp-time-limit -1 --no-plots --out /tmp/uavplan_bad"), 2);
  EXPECT_EQ(rc("plot /nonexistent/result.json"), 2);
}
#endif

// The scaling verdict's crossing sentence must not call a crossing "inside the measured range"
// without saying that the measurements disagree when they do.
TEST(ScalingVerdict, CrossingSentenceIsSetAgainstTheMeasurements) {
  using uavplan::detail::crossing_sentence;
  // DP: log t = -20 + 1.2 log e; DPGA: log t = -15 + 0.8 log e: they cross at e = exp(12.5).
  const double cross = std::exp(12.5);
  const std::string beyond = crossing_sentence(1.2, -20, 0.8, -15, 1e3, 1e4, 0, 5);
  EXPECT_NE(beyond.find("extrapolation"), std::string::npos) << beyond;
  const std::string inside_contradicted =
      crossing_sentence(1.2, -20, 0.8, -15, cross / 10, cross * 10, 0, 5);
  EXPECT_NE(inside_contradicted.find("inside the measured range"), std::string::npos);
  EXPECT_NE(inside_contradicted.find("yet the DP was faster at every one of the 5"),
            std::string::npos)
      << inside_contradicted;
  const std::string inside_agreed =
      crossing_sentence(1.2, -20, 0.8, -15, cross / 10, cross * 10, 2, 5);
  EXPECT_NE(inside_agreed.find("DPGA was measured faster at 2 of 5"), std::string::npos)
      << inside_agreed;
  const std::string below = crossing_sentence(1.2, -20, 0.8, -15, cross * 2, cross * 10, 0, 5);
  EXPECT_NE(below.find("below the smallest size measured"), std::string::npos) << below;
  const std::string parallel = crossing_sentence(0.8, -20, 1.2, -15, 1e3, 1e4, 0, 5);
  EXPECT_NE(parallel.find("do not cross"), std::string::npos) << parallel;
  EXPECT_EQ(crossing_sentence(NAN, 0, 1, 0, 1, 2, 0, 1), "");
}

namespace {

uavplan::RunRecord record(const std::string& variant, const std::string& planner, double cost,
                          bool solved) {
  uavplan::RunRecord r;
  r.experiment = "e";
  r.variant = variant;
  r.config = {planner, json::object(), planner};
  r.result.status = solved ? uavplan::PlanStatus::solved : uavplan::PlanStatus::infeasible;
  r.result.evaluation.feasible = solved;
  r.result.evaluation.cost = cost;
  r.result.wall_seconds = 0.5;
  r.result.evaluations = 10;
  r.lattice_s = 1.0;
  return r;
}

}  // namespace

// The typed group summary: the figures the report tables read, gaps against the DP optimum of
// the same variant, and NaN (null in summary.json) for what was not measured.
TEST(RunTable, GroupSummaryIsTypedAndGapsFollowTheDpOptimum) {
  using namespace uavplan::detail;
  RunTable table;
  table.add(record("v", "dp", 100.0, true));
  table.add(record("v", "ga", 100.0, true));
  table.add(record("v", "ga", 110.0, true));
  table.add(record("v", "ga", 0.0, false));
  table.add(record("w", "ga", 50.0, true));  // another variant: no DP, no gap
  table.assign_gaps("e");
  const uavplan::RunConfig ga{"ga", json::object(), "ga"};
  const GroupSummary g = group_summary(table.select("e", "v", ga));
  EXPECT_EQ(g.runs, 3);
  EXPECT_EQ(g.solved, 2);
  EXPECT_EQ(g.best, 100.0);
  EXPECT_EQ(g.worst, 110.0);
  EXPECT_NEAR(g.gap_worst_pct, 10.0, 1e-12);
  ASSERT_TRUE(g.optimal_runs.has_value());
  EXPECT_EQ(*g.optimal_runs, 1);
  EXPECT_FALSE(g.all_optimal());
  EXPECT_NEAR(g.p_optimal, 1.0 / 3.0, 1e-12);
  EXPECT_LT(g.p_optimal_low, g.p_optimal);
  EXPECT_GT(g.p_optimal_high, g.p_optimal);
  EXPECT_EQ(g.median_total_s, 1.5);
  const GroupSummary w = group_summary(table.select("e", "w", ga));
  EXPECT_FALSE(w.optimal_runs.has_value());
  EXPECT_TRUE(std::isnan(w.p_optimal));
  const json j = to_json(w);
  EXPECT_TRUE(j.at("optimal_runs").is_null());
  EXPECT_TRUE(j.at("gap_median_pct").is_null());
  EXPECT_EQ(j.at("planner"), "ga");
  // An empty group has no configuration keys.
  EXPECT_FALSE(to_json(group_summary({})).contains("planner"));
  // runs.csv: a header and one line per record.
  const std::string csv = table.csv_text();
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
}

// The runner plans exactly as the planner does when called directly with the same seed.
TEST(PlanRunner, SameSeedSameResultAsThePlannerItself) {
  uavplan::Scenario s = uavplan::Scenario::paper();
  s.lattice.n = 6;
  const auto problem = std::make_shared<const uavplan::Problem>(uavplan::Problem::build(s));
  uavplan::PlanRunner runner(1);
  const uavplan::RunRecord rec = runner.run({problem, "v", {"ga", json::object(), "GA"}, 3}, 7);
  uavplan::PlanRequest req;
  req.seed = 7;
  req.threads = 1;
  const uavplan::PlanResult direct = uavplan::make_planner("ga")->plan(*problem, req);
  EXPECT_EQ(rec.seed, 7u);
  EXPECT_EQ(rec.run, 3);
  EXPECT_EQ(rec.n, 6);
  EXPECT_EQ(rec.result.cost(), direct.cost());
  EXPECT_EQ(rec.result.evaluations, direct.evaluations);
  EXPECT_EQ(rec.result.nodes.size(), direct.nodes.size());
  EXPECT_EQ(rec.lattice_s, problem->lattice_build_seconds());
}
