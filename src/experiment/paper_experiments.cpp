// Experiments 1-3 of the paper's section V: Table 2 (DP and GA against n), Figures 5-6 (DPGA
// against the number of stages q) and Table 4 with Figure 7 (DP, GA, DPGA on the paper preset).
// Each builds its problems once, runs every configuration for the same seeded runs, and writes
// its tables beside the paper's as printed, comparing only what carries over (docs/problem.md
// section 3): gaps, probabilities and time ratios.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "experiment/context.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/model/lattice.hpp"

namespace uavplan::detail {

using nlohmann::json;

namespace {

const RunConfig kDp{"dp", json::object(), "DP"};
const RunConfig kGa{"ga", json::object(), "GA"};

// The fixed budget is the same stage GA (60 x 15, the paper preset's size at q = 4) for every q,
// given explicitly: left to the planner, the stage GA would be sized per q from the stage
// length, and the experiment compares q at one per-stage budget.
RunConfig dpga(int q, bool equal_effort) {
  json o = {{"q", q}};
  if (equal_effort) {
    o["equal_effort"] = true;
  } else {
    o["stage_population"] = 60;
    o["stage_generations"] = 15;
  }
  return {"dpga", o,
          "DPGA q=" + std::to_string(q) + (equal_effort ? " (eq. 18 budget)" : " (fixed budget)")};
}

double ratio(double a, double b) {
  return std::isfinite(a) && std::isfinite(b) && b > 0 ? a / b : kNaN;
}

// The rate of runs that reached the optimum with its 95 % Wilson interval. The exact planners'
// runs repeat one outcome (they take no seed), so they get the rate alone: an interval would
// pretend to estimate a probability.
std::string with_ci(const GroupSummary& g) {
  const double p = g.p_optimal;
  if (!std::isfinite(p)) return "-";
  if (g.config && (g.config->planner == "dp" || g.config->planner == "astar")) return fmt(p, 0);
  return fmt(p, 2) + " [" + fmt(g.p_optimal_low, 2) + ", " + fmt(g.p_optimal_high, 2) + "]";
}

// The run whose cost is the median of the solved runs (lowest run index among equals): the
// trajectory a figure shows as "typical", rather than the luckiest run.
const RunRecord* median_run(const std::vector<const RunRecord*>& runs) {
  std::vector<const RunRecord*> solved;
  for (const RunRecord* r : runs) {
    if (r->solved()) solved.push_back(r);
  }
  if (solved.empty()) return nullptr;
  std::stable_sort(solved.begin(), solved.end(),
                   [](const RunRecord* a, const RunRecord* b) { return a->cost() < b->cost(); });
  return solved[(solved.size() - 1) / 2];
}

std::string first_message(const std::vector<const RunRecord*>& runs) {
  for (const RunRecord* r : runs) {
    if (!r->solved()) return r->result.message;
  }
  return "";
}

}  // namespace

// ------------------------------------------------------------------------------------------
// Experiment 1: Table 2

namespace {

struct Table2Entry {
  int n;
  std::string variant;
  std::shared_ptr<const Problem> problem;
};

// One problem per n, all alive until the last run: the memory limit covers them together.
std::vector<Table2Entry> table2_problems(const Context& ctx) {
  std::vector<Table2Entry> entries;
  double held = 0.0;  // every n's lattice is alive until the last run
  for (int n : ctx.options().table2_n) {
    Scenario s = ctx.options().scenario;
    s.lattice.n = n;
    try {
      entries.push_back({n, "n=" + std::to_string(n), ctx.build_problem(s, held)});
    } catch (const MemoryLimitError& e) {
      throw MemoryLimitError("--table2-n", std::to_string(n),
                             "table2 holds the lattices of every n at once (" + format_bytes(held) +
                                 " for the ones before this); " + e.what());
    }
    held += static_cast<double>(entries.back().problem->lattice().stats().memory_bytes);
  }
  return entries;
}

// What table 2's tables and summary gather over the n.
struct Table2Tables {
  json rows = json::array();
  std::vector<std::vector<std::string>> ours, cmp;
  std::string notes;
  double dp10 = kNaN, dp20 = kNaN, dp10_total = kNaN, dp20_total = kNaN;
};

// The paper's GA gaps and GA/DP time ratios at n (its two runs), "-" where it has none.
std::pair<std::string, std::string> table2_paper_cells(int n) {
  if (n == 10) {
    return {pct(100 * (PaperNumbers::ga_value_n10[0] / PaperNumbers::dp_value_n10 - 1)) + ", " +
                pct(100 * (PaperNumbers::ga_value_n10[1] / PaperNumbers::dp_value_n10 - 1)),
            fmt(PaperNumbers::ga_time_n10[0] / PaperNumbers::dp_time_n10[0], 2) + ", " +
                fmt(PaperNumbers::ga_time_n10[1] / PaperNumbers::dp_time_n10[1], 2)};
  }
  if (n == 20) {
    return {pct(100 * (PaperNumbers::ga_value_n20[0] / PaperNumbers::dp_value_n20 - 1)) + ", " +
                pct(100 * (PaperNumbers::ga_value_n20[1] / PaperNumbers::dp_value_n20 - 1)),
            fmt(PaperNumbers::ga_time_n20[0] / PaperNumbers::dp_time_n20[0], 2) + ", " +
                fmt(PaperNumbers::ga_time_n20[1] / PaperNumbers::dp_time_n20[1], 2)};
  }
  return {"-", "-"};
}

void add_table2_entry(const Context& ctx, const Table2Entry& e, Table2Tables& t) {
  const GroupSummary dp = group_summary(ctx.select(e.variant, kDp));
  const GroupSummary ga = group_summary(ctx.select(e.variant, kGa));
  const LatticeStats& st = e.problem->lattice().stats();
  // Time ratios only where both solved: a planner that fails at once is not "faster".
  const bool both = dp.solved > 0 && ga.solved > 0;
  const double r_search = both ? ratio(ga.median_s, dp.median_s) : kNaN;
  const double r_total = both ? ratio(ga.median_total_s, dp.median_total_s) : kNaN;
  t.rows.push_back({{"n", e.n},
                    {"l_y", e.problem->l_y()},
                    {"l_z", e.problem->l_z()},
                    {"nodes", st.nodes},
                    {"edges", st.edges},
                    {"feasible_edges", st.feasible_edges},
                    {"lattice_s", ctx.lattice_seconds(*e.problem)},
                    {"dp", to_json(dp)},
                    {"ga", to_json(ga)},
                    {"ga_over_dp_time_search", finite_or_null(r_search)},
                    {"ga_over_dp_time_total", finite_or_null(r_total)}});
  if (e.n == 10) {
    t.dp10 = dp.median_s;
    t.dp10_total = dp.median_total_s;
  }
  if (e.n == 20) {
    t.dp20 = dp.median_s;
    t.dp20_total = dp.median_total_s;
  }
  const bool solved = std::isfinite(dp.best);
  t.ours.push_back(
      {std::to_string(e.n), std::to_string(e.problem->l_y()),
       solved ? fmt(dp.best, 4) : "infeasible",
       fmt(dp.median_s, 4) + " / " + fmt(dp.median_total_s, 4),
       fmt(ga.best, 4) + " / " + fmt(ga.median, 4) + " / " + fmt(ga.worst, 4),
       pct(ga.gap_best_pct) + " / " + pct(ga.gap_median_pct) + " / " + pct(ga.gap_worst_pct),
       with_ci(ga), fmt(ga.median_s, 4) + " / " + fmt(ga.median_total_s, 4)});
  const auto [paper_gaps, paper_ratio] = table2_paper_cells(e.n);
  t.cmp.push_back(
      {std::to_string(e.n), paper_gaps,
       pct(ga.gap_median_pct) + " [" + pct(ga.gap_best_pct) + ", " + pct(ga.gap_worst_pct) + "]",
       paper_ratio, fmt(r_search, 2), fmt(r_total, 2)});
  if (!solved) {
    t.notes += "* n = " + std::to_string(e.n) + ": no feasible trajectory on this lattice. DP: " +
               first_message(ctx.select(e.variant, kDp)) + "\n";
  }
}

std::string table2_markdown(int runs, const Table2Tables& t) {
  std::string md = "## Table 2 (Experiment 1): DP and GA against the number of nodes n\n\n";
  md += "Paper, as printed (two runs per n):\n\n";
  md += md_table({"n", "DP value", "DP time/s", "GA value", "GA time/s"},
                 {{"10", "32.99", "2.71", "32.99", "2.53"},
                  {"10", "32.99", "3.24", "36.18", "3.15"},
                  {"20", "37.51", "12.09", "45.76", "4.17"},
                  {"20", "37.51", "11.68", "39.89", "3.94"}});
  md += "\nOurs, " + std::to_string(runs) +
        " seeded runs per planner and n (the DP is deterministic; its time is the median). "
        "Times in s as `search / incl. lattice`; GA values as `best / median / worst`:\n\n";
  md += md_table({"n", "l_y = l_z", "DP value", "DP time/s", "GA value", "GA gap to DP",
                  "P(GA = optimum) [95 % CI]", "GA time/s"},
                 t.ours);
  md += "\nWhat carries over (gap of the GA to the DP, GA time / DP time):\n\n";
  md += md_table({"n", "paper GA gap (2 runs)", "our GA gap median [best, worst]",
                  "paper GA/DP time", "our GA/DP time (search)", "our GA/DP time (incl. lattice)"},
                 t.cmp);
  md += "\n";
  if (!t.notes.empty()) {
    md += t.notes +
          "  With the paper's L_min = 5 km, h_y = 5 km and theta_1 = 50 deg, plane spacings "
          "below 5 km make straight segments shorter than L_min and one-row moves (5 km across) "
          "sharper than the turn limit; the scaling sweep (b) below refines L_min and h_y with "
          "h_x so that larger n stay feasible.\n";
  }
  const double paper_growth = (PaperNumbers::dp_time_n20[0] + PaperNumbers::dp_time_n20[1]) /
                              (PaperNumbers::dp_time_n10[0] + PaperNumbers::dp_time_n10[1]);
  md += "\n* DP time from n = 10 to n = 20: paper x" + fmt(paper_growth, 2) + "; ours x" +
        fmt(ratio(t.dp20, t.dp10), 2) + " (search), x" + fmt(ratio(t.dp20_total, t.dp10_total), 2) +
        " (incl. lattice). The paper's n = 10 lattice is not the problem statement's: the problem "
        "statement scales the "
        "perturbation limits with the plane spacing (l = 4 at n = 10, 2 at n = 20), so the "
        "n = 10 lattice has more decisions per node.\n";
  md +=
      "* The paper's GA is 0.93-0.97x the DP's time at n = 10 and 0.34x at n = 20. Here the "
      "ratio is in the third table: our DP is an exact table-driven recursion that finishes "
      "in milliseconds, so the GA (20,000 individuals scored) is the slower one.\n";
  md +=
      "* The paper's GA reaches the DP value at n = 10 in one run of two and misses it at "
      "n = 20 (gaps 22 % and 6.4 %); compare our P(GA = optimum) and gaps above.\n";
  return md;
}

}  // namespace

void table2(Context& ctx) {
  const int runs = ctx.options().runs_or(100);
  const std::vector<Table2Entry> entries = table2_problems(ctx);
  const std::vector<RunConfig> configs = {kDp, kGa};
  ctx.begin("table2", static_cast<long>(runs) * entries.size() * configs.size());
  std::vector<RunJob> jobs;
  for (int run = 0; run < runs; ++run) {
    for (const Table2Entry& e : entries) {
      for (const RunConfig& c : configs) jobs.push_back({e.problem, e.variant, c, run});
    }
  }
  ctx.run_jobs(jobs);
  ctx.assign_gaps();
  Table2Tables t;
  for (const Table2Entry& e : entries) add_table2_entry(ctx, e, t);
  ctx.summary("table2") = {{"runs", runs}, {"rows", t.rows}};
  ctx.add_section(table2_markdown(runs, t));
}

// ------------------------------------------------------------------------------------------
// Experiment 2: Figures 5 and 6

namespace {

struct StageBudget {
  std::string key;
  std::string label;
  bool equal_effort;
};

// What one budget's q-sweep gives: the summary points, the table rows and the findings line.
struct StageBudgetResult {
  json points = json::array();
  std::vector<std::vector<std::string>> rows;
  std::string findings;
};

// The paper's two claims over q = 1..5 (Figure 5: P(optimum) rises; Figure 6: time falls then
// rises), checked on our numbers.
std::string stage_findings(const StageBudget& b, const std::vector<int>& qs,
                           const std::vector<double>& p_by_q, const std::vector<double>& t_by_q) {
  std::size_t upto = 0;
  while (upto < qs.size() && qs[upto] <= 5) ++upto;
  bool rising = upto >= 2;
  for (std::size_t i = 1; i < upto; ++i) rising = rising && p_by_q[i] >= p_by_q[i - 1];
  std::size_t tmin = 0;
  for (std::size_t i = 1; i < t_by_q.size(); ++i) {
    if (t_by_q[i] < t_by_q[tmin]) tmin = i;
  }
  std::size_t pbest = 0;
  for (std::size_t i = 1; i < p_by_q.size(); ++i) {
    if (p_by_q[i] > p_by_q[pbest] + 1e-12) pbest = i;
  }
  return "* " + b.label + ": P(optimum) over q = 1..5 is " +
         (rising ? "non-decreasing, as in Figure 5" : "not monotone (Figure 5 has it rising)") +
         "; it first reaches its maximum " + fmt(p_by_q.empty() ? kNaN : p_by_q[pbest], 2) +
         " at q = " + (qs.empty() ? "-" : std::to_string(qs[pbest])) +
         ". Median time is lowest at q = " + (qs.empty() ? "-" : std::to_string(qs[tmin])) +
         (tmin > 0 && tmin + 1 < qs.size()
              ? " (falls, then rises: the shape of Figure 6)"
              : (tmin == 0 ? " (the smallest q: time only rises with q, unlike Figure 6)"
                           : " (the largest q tried: time only falls)")) +
         ".\n";
}

StageBudgetResult stage_budget(const Context& ctx, const std::string& variant, const StageBudget& b,
                               const std::vector<int>& qs, const GroupSummary& dp) {
  StageBudgetResult out;
  std::vector<double> p_by_q, t_by_q;
  for (int q : qs) {
    const std::vector<const RunRecord*> rs = ctx.select(variant, dpga(q, b.equal_effort));
    const GroupSummary g = group_summary(rs);
    const json d = !rs.empty() && rs.front()->result.details.is_object()
                       ? rs.front()->result.details
                       : json::object();
    const int m1 = d.value("stage_population", 0);
    const int n1 = d.value("stage_generations", 0);
    out.points.push_back({{"q", q},
                          {"p_optimal", finite_or_null(g.p_optimal)},
                          {"p_low", finite_or_null(g.p_optimal_low)},
                          {"p_high", finite_or_null(g.p_optimal_high)},
                          {"gap_mean_pct", finite_or_null(g.gap_mean_pct)},
                          {"gap_worst_pct", finite_or_null(g.gap_worst_pct)},
                          {"median_s", finite_or_null(g.median_s)},
                          {"mean_s", finite_or_null(g.mean_s)},
                          {"median_total_s", finite_or_null(g.median_total_s)},
                          {"stage_population", m1},
                          {"stage_generations", n1},
                          {"median_evaluations", finite_or_null(g.median_evaluations)},
                          {"summary", to_json(g)}});
    p_by_q.push_back(g.p_optimal);
    t_by_q.push_back(g.median_s);
    out.rows.push_back({b.label, std::to_string(q), std::to_string(m1) + " x " + std::to_string(n1),
                        with_ci(g), pct(g.gap_mean_pct), pct(g.gap_worst_pct), fmt(g.median_s, 4),
                        fmt(g.mean_s, 4), fmt(ratio(g.median_s, dp.median_s), 1)});
  }
  out.findings = stage_findings(b, qs, p_by_q, t_by_q);
  return out;
}

std::string stages_markdown(const Context& ctx, int runs, int n, const GroupSummary& dp,
                            const Problem& problem, const std::string& dropped,
                            const std::vector<std::vector<std::string>>& rows,
                            const std::string& findings) {
  std::string md = "## Figures 5 and 6 (Experiment 2): DPGA against the number of stages q\n\n";
  md +=
      "Paper: 100 runs per q = 1..5; the probability of the optimal trajectory rises with q "
      "(Figure 5), the running time first falls then rises (Figure 6), and q = 4 is chosen. "
      "The paper prints these only as figures, so its values are not tabulated here.\n\n";
  md += "Ours: n = " + std::to_string(n) + ", " + std::to_string(runs) +
        " seeded runs per q and budget. Budgets: *fixed* = the same GA (population x "
        "generations) in every stage; *eq. 18* = M1 x N1 = M N / q^2 with the GA's M = 100, "
        "N = 200. DP optimum " +
        fmt(dp.best, 4) + ", DP search time " + fmt(dp.median_s, 4) +
        " s (median). Times exclude the shared lattice build (" +
        fmt(ctx.lattice_seconds(problem), 4) + " s).\n\n";
  if (!dropped.empty()) md += "q = " + dropped + " dropped: more stages than n - 1.\n\n";
  md += md_table({"budget", "q", "stage GA M1 x N1", "P(optimum) [95 % CI]", "mean gap",
                  "worst gap", "median time/s", "mean time/s", "median time / DP"},
                 rows);
  md += "\n" + findings + "\n";
  md += ctx.figure_md(ctx.figure_base("fig5_probability"),
                      "Figure 5: probability of the optimum against q");
  md += "\n" + ctx.figure_md(ctx.figure_base("fig6_time"), "Figure 6: time against q");
  return md;
}

}  // namespace

void stages(Context& ctx) {
  const ExperimentOptions& o = ctx.options();
  const int runs = o.runs_or(100);
  const std::string variant = "stages";
  const std::shared_ptr<const Problem> problem = ctx.build_problem(o.scenario);
  const int n = problem->n();
  std::vector<int> qs;
  std::string dropped;
  for (int q : o.stages_q) {
    if (q <= n - 1) {
      qs.push_back(q);
    } else {
      dropped += (dropped.empty() ? "" : ", ") + std::to_string(q);
    }
  }
  // Some q past n - 1 are dropped with a note; all of them would leave an empty table.
  if (qs.empty()) {
    throw InputError("--stages-q", printable(dropped),
                     "every q must be in [1, n - 1 = " + std::to_string(n - 1) +
                         "] for this scenario (one lattice edge per stage at least)");
  }
  const std::vector<StageBudget> budgets = {{"fixed", "fixed per-stage budget", false},
                                            {"eq18", "eq. 18 equal-effort budget", true}};
  std::vector<RunConfig> configs = {kDp};
  for (const StageBudget& b : budgets) {
    for (int q : qs) configs.push_back(dpga(q, b.equal_effort));
  }
  ctx.begin("stages", static_cast<long>(runs) * configs.size());
  std::vector<RunJob> jobs;
  for (int run = 0; run < runs; ++run) {
    for (const RunConfig& c : configs) jobs.push_back({problem, variant, c, run});
  }
  ctx.run_jobs(jobs);
  ctx.assign_gaps();

  const GroupSummary dp = group_summary(ctx.select(variant, kDp));
  json jb = json::array();
  std::vector<std::vector<std::string>> rows;
  std::string findings;
  for (const StageBudget& b : budgets) {
    StageBudgetResult r = stage_budget(ctx, variant, b, qs, dp);
    jb.push_back({{"key", b.key}, {"label", b.label}, {"points", r.points}});
    rows.insert(rows.end(), r.rows.begin(), r.rows.end());
    findings += r.findings;
  }
  json& sum = ctx.summary("stages");
  sum = {{"runs", runs},
         {"n", n},
         {"qs", qs},
         {"dp", to_json(dp)},
         {"dp_median_s", finite_or_null(dp.median_s)},
         {"budgets", jb}};
  const std::string data = ctx.data_path("stages_summary.json");
  ctx.write_data(data, sum);
  const std::string figdir = std::filesystem::path(ctx.figure_base("x")).parent_path().string();
  ctx.plot("stages.py", {data, figdir},
           {ctx.figure_base("fig5_probability"), ctx.figure_base("fig6_time")});
  ctx.add_section(stages_markdown(ctx, runs, n, dp, *problem, dropped, rows, findings));
}

// ------------------------------------------------------------------------------------------
// Experiment 3: Table 4 and Figure 7

namespace {

struct PaperRow {
  double value, time;
};

// What table 4 gathers over its configurations.
struct Table4Tables {
  json groups = json::array();
  std::vector<GroupSummary> summaries;
  std::vector<std::vector<std::string>> rows;
  std::vector<NamedTrajectory> trajectories;
  json conv = json::array();
};

// GA: the best cost per generation. DPGA has no whole-trajectory cost before its last stage
// (its history is a partial cost per boundary), so each run is one point: its final cost
// against the work it took, on the same axes as the GA's curve.
json convergence_series(const RunConfig& config, const std::vector<const RunRecord*>& rs) {
  json hs = json::array(), costs = json::array(), evals = json::array();
  for (const RunRecord* r : rs) {
    hs.push_back(r->result.history);
    costs.push_back(finite_or_null(r->cost()));
    evals.push_back(r->result.evaluations);
  }
  return {{"planner", config.planner},
          {"label", config.label},
          {"histories", hs},
          {"costs", costs},
          {"evaluations", evals}};
}

void add_table4_config(Context& ctx, const Problem& problem, const RunConfig& config,
                       const PaperRow& p, const PaperRow& paper_dp, const GroupSummary& dp,
                       Table4Tables& t) {
  const std::vector<const RunRecord*> rs = ctx.select("table4", config);
  const GroupSummary g = group_summary(rs);
  t.groups.push_back(to_json(g));
  t.summaries.push_back(g);
  const double dp_s = dp.median_s, dp_total = dp.median_total_s;
  t.rows.push_back(
      {config.label, std::isfinite(p.value) ? fmt(p.value, 2) : "-",
       std::isfinite(p.value) ? pct(100 * (p.value / paper_dp.value - 1)) : "-",
       std::isfinite(p.time) ? fmt(p.time, 2) : "-",
       std::isfinite(p.time) ? fmt(p.time / paper_dp.time, 2) : "-",
       fmt(g.best, 4) + " / " + fmt(g.median, 4),
       pct(g.gap_median_pct) + " [" + pct(g.gap_best_pct) + ", " + pct(g.gap_worst_pct) + "]",
       with_ci(g), fmt(g.median_s, 4), fmt(ratio(g.median_s, dp_s), 2), fmt(g.median_total_s, 4),
       fmt(ratio(g.median_total_s, dp_total), 2)});
  if (const RunRecord* m = median_run(rs)) {
    const std::string tag =
        config.planner + (config.options.value("equal_effort", false) ? "_eq18" : "");
    ctx.write_data(ctx.data_path("table4_" + tag + "_result.json"),
                   result_to_json(problem, m->result));
    t.trajectories.push_back(
        {config.label +
             (config.planner == "dp" ? "" : " (median run " + std::to_string(m->run + 1) + ")"),
         m->result.nodes, m->cost()});
  }
  if (config.planner != "dp") t.conv.push_back(convergence_series(config, rs));
}

void table4_figures(Context& ctx, const Problem& problem, const Table4Tables& t,
                    const GroupSummary& dp) {
  if (!ctx.plotting()) return;
  const std::string terrain = ctx.data_path("terrain.json");
  ctx.write_data(terrain, terrain_grid_json(problem));
  ctx.plot("terrain.py", {terrain, ctx.figure_base("fig1_terrain")},
           {ctx.figure_base("fig1_terrain")});
  const std::string traj = ctx.data_path("fig7_trajectories.json");
  ctx.write_data(traj, trajectory_plot_json(problem, t.trajectories));
  ctx.plot("trajectories.py", {traj, ctx.figure_base("fig7_trajectories")},
           {ctx.figure_base("fig7_trajectories")});
  const std::string cdata = ctx.data_path("convergence.json");
  ctx.write_data(cdata, json{{"series", t.conv}, {"dp_optimum", finite_or_null(dp.best)}});
  ctx.plot("convergence.py", {cdata, ctx.figure_base("convergence")},
           {ctx.figure_base("convergence")});
}

std::string table4_markdown(const Context& ctx, int runs, int q, const Problem& problem,
                            const GroupSummary& dp, const Table4Tables& t) {
  const double dp_s = dp.median_s, dp_total = dp.median_total_s;
  const GroupSummary& ga = t.summaries[1];
  const GroupSummary& dpga_fixed = t.summaries[2];
  std::string md =
      "## Table 4 and Figure 7 (Experiment 3): DP, GA and DPGA (q = " + std::to_string(q) + ")\n\n";
  md += "n = " + std::to_string(problem.n()) + ", " + std::to_string(runs) +
        " seeded runs per planner (the DP's time is the median of its runs). Values as `best / "
        "median`; times in s. Lattice build (shared by all): " +
        fmt(ctx.lattice_seconds(problem), 4) + " s.\n\n";
  md += md_table({"planner", "paper value", "paper gap", "paper time/s", "paper time / DP",
                  "our value", "our gap median [best, worst]", "P(optimum) [95 % CI]",
                  "our search time/s", "/ DP", "our time incl. lattice/s", "/ DP"},
                 t.rows);
  md +=
      "\n* Paper: DPGA is 0.35 % above the DP at 0.32x its time, the GA 6.35 % above at "
      "0.34x. Ours: DPGA (fixed budget) median gap " +
      pct(dpga_fixed.gap_median_pct) + " at " + fmt(ratio(dpga_fixed.median_s, dp_s), 1) +
      "x the DP's search time; GA median gap " + pct(ga.gap_median_pct) + " at " +
      fmt(ratio(ga.median_s, dp_s), 1) + "x.\n";
  const bool dpga_better_than_ga = dpga_fixed.gap_median_pct <= ga.gap_median_pct;
  md += std::string("* DPGA versus GA: ") +
        (dpga_better_than_ga ? "DPGA's median gap is no larger than the GA's, as in the paper."
                             : "DPGA's median gap is larger than the GA's, unlike the paper.") +
        "\n";
  const bool faster_search = dpga_fixed.median_s < dp_s;
  const bool faster_total = dpga_fixed.median_total_s < dp_total;
  md += std::string("* DPGA versus DP (the paper's central claim, DPGA faster): ") +
        (faster_search ? "holds in search time" : "does not hold in search time") + ", " +
        (faster_total ? "holds" : "does not hold") +
        " including the lattice build (medians above). The figure shows, per planner, the run "
        "with the median cost.\n\n";
  md += ctx.figure_md(ctx.figure_base("fig7_trajectories"),
                      "Figure 7: trajectories of DP, GA and DPGA (3-D, x-y, x-z profile)");
  md += "\n" + ctx.figure_md(ctx.figure_base("fig1_terrain"),
                             "Figure 1: the digital terrain with the threat peaks");
  md += "\n" + ctx.figure_md(ctx.figure_base("convergence"),
                             "Convergence of GA and DPGA over the runs of Table 4");
  return md;
}

}  // namespace

void table4(Context& ctx) {
  const ExperimentOptions& o = ctx.options();
  const int runs = o.runs_or(100);
  const std::string variant = "table4";
  const std::shared_ptr<const Problem> problem = ctx.build_problem(o.scenario);
  ctx.require_table4_q(*problem);
  const int q = o.table4_q;
  const std::vector<RunConfig> configs = {kDp, kGa, dpga(q, false), dpga(q, true)};
  ctx.begin("table4", static_cast<long>(runs) * configs.size());
  std::vector<RunJob> jobs;
  for (int run = 0; run < runs; ++run) {
    for (const RunConfig& c : configs) jobs.push_back({problem, variant, c, run});
  }
  ctx.run_jobs(jobs);
  ctx.assign_gaps();

  const GroupSummary dp = group_summary(ctx.select(variant, kDp));
  const PaperRow paper[] = {{PaperNumbers::t4_dp_value, PaperNumbers::t4_dp_time},
                            {PaperNumbers::t4_ga_value, PaperNumbers::t4_ga_time},
                            {PaperNumbers::t4_dpga_value, PaperNumbers::t4_dpga_time},
                            {kNaN, kNaN}};
  Table4Tables t;
  for (std::size_t i = 0; i < configs.size(); ++i) {
    add_table4_config(ctx, *problem, configs[i], paper[i], paper[0], dp, t);
  }
  ctx.summary("table4") = {{"runs", runs}, {"n", problem->n()}, {"q", q}, {"groups", t.groups}};
  table4_figures(ctx, *problem, t, dp);
  ctx.add_section(table4_markdown(ctx, runs, q, *problem, dp, t));
}

}  // namespace uavplan::detail
