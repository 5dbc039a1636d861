// The scaling study: the "curse of dimension" the paper invokes but does not measure. Two sweeps
// over a refinement factor r: (a) finer rows and levels on the same planes, with the perturbation
// limits scaled so the same physical manoeuvres stay possible; (b) more planes, with the plane
// spacing, the minimum segment and the row spacing scaled together so the lattice keeps its
// shape. At each size DP, GA and DPGA run on the same lattice tables until the DP passes the time
// limit; growth exponents are log-log least-squares slopes of time against the lattice's size.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>

#include "experiment/context.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/model/lattice.hpp"

namespace uavplan::detail {

using nlohmann::json;

namespace {

struct Sweep {
  std::string key;
  std::string label;
};

// Planes of a scenario as the problem derives them (docs/problem.md section 4).
int derived_n(const Scenario& s) {
  if (s.lattice.n) return *s.lattice.n;
  return static_cast<int>(std::lround((s.target.x_km - s.start.x_km) / s.lattice.h_x_km)) + 1;
}

Scenario refine(const Scenario& base, const std::string& sweep, int r, bool literal_b = false) {
  Scenario s = base;
  if (sweep == "a") {
    s.lattice.h_y_km /= r;
    s.lattice.h_z_km /= r;
    s.lattice.lambda_y *= r;
    s.lattice.lambda_z *= r;
  } else {
    // n_r - 1 = (n_1 - 1) r: the planes of r = 1 stay planes and dx = dx_1 / r exactly, so
    // dx >= L_min / r whenever dx_1 >= L_min. (round((T.x - S.x) / (h_x / r)) + 1 gives
    // dx = 97 / 39 < 2.5 = L_min / 2 at r = 2 on the paper preset: no straight segment.)
    s.lattice.n = (derived_n(base) - 1) * r + 1;
    s.lattice.h_x_km /= r;
    s.constraints.min_segment_km /= r;
    // Rows too: with 5 km rows and 2.5 km plane spacing a one-row move turns by 63 deg, past
    // theta_1 = 50 deg, and no trajectory is left (measured and reported as literal_b).
    if (!literal_b) s.lattice.h_y_km /= r;
  }
  s.validate();
  return s;
}

// Least-squares fit log y = a + b log x over the pairs where both are positive; {b, a}.
std::pair<double, double> loglog_fit(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && x[i] > 0 && y[i] > 0) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  }
  if (lx.size() < 2) return {kNaN, kNaN};
  const double mx = mean(lx), my = mean(ly);
  double sxy = 0, sxx = 0;
  for (std::size_t i = 0; i < lx.size(); ++i) {
    sxy += (lx[i] - mx) * (ly[i] - my);
    sxx += (lx[i] - mx) * (lx[i] - mx);
  }
  if (!(sxx > 0)) return {kNaN, kNaN};
  const double b = sxy / sxx;
  return {b, my - b * mx};
}

double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  return loglog_fit(x, y).first;
}

}  // namespace

}  // namespace uavplan::detail

namespace uavplan {

Scenario scaling_scenario(const Scenario& base, const std::string& sweep, int r) {
  return detail::refine(base, sweep, r);
}

}  // namespace uavplan

namespace uavplan::detail {

std::string crossing_sentence(double b_dp, double a_dp, double b_dpga, double a_dpga,
                              double edges_min, double edges_max, int dpga_faster, int compared) {
  if (!std::isfinite(b_dp) || !std::isfinite(b_dpga)) return "";
  const std::string fits = " Fitted search-time lines (DP slope " + fmt(b_dp, 2) + ", DPGA " +
                           fmt(b_dpga, 2) + " against edges)";
  if (!(b_dp > b_dpga)) {
    return " The DP's fitted exponent (" + fmt(b_dp, 2) + ") is not larger than DPGA's (" +
           fmt(b_dpga, 2) + "): the lines do not cross at larger sizes.";
  }
  const double e = std::exp((a_dpga - a_dp) / (b_dp - b_dpga));
  const std::string at = fits + " cross at about " + fmt_sig(e, 2) + " candidate edges";
  if (e > edges_max) {
    return at + ", beyond the largest size measured (" + fmt(edges_max, 0) +
           "): an extrapolation, not a measurement.";
  }
  // The fits put DPGA ahead at every size above e, so from here on they must be set against
  // the measured comparison, which they may contradict.
  const std::string where = e < edges_min
                                ? ", below the smallest size measured (" + fmt(edges_min, 0) + ")"
                                : ", inside the measured range";
  if (dpga_faster == 0) {
    return at + where + ", yet the DP was faster at every one of the " + std::to_string(compared) +
           " measured sizes: the straight-line fits describe the times poorly, and the measured "
           "comparison is what counts.";
  }
  return at + where + "; DPGA was measured faster at " + std::to_string(dpga_faster) + " of " +
         std::to_string(compared) + " sizes.";
}

// ------------------------------------------------------------------------------------------
// Measuring: each sweep size's geometry, A* on it, and (while the DP keeps within its limits)
// DP, GA and DPGA on the lattice tables.

namespace {

const RunConfig kDp{"dp", json::object(), "DP"};
const RunConfig kGa{"ga", json::object(), "GA"};
const RunConfig kAstar{"astar", json::object(), "A*"};

RunConfig dpga_config(int q) { return {"dpga", json{{"q", q}}, "DPGA q=" + std::to_string(q)}; }

// One size of a sweep as measured; the table fields exist only when the tables were built.
struct ScalingPoint {
  std::string sweep;
  int r = 0;
  std::string variant;
  int n = 0, l_y = 0, l_z = 0;
  double h_x_km = 0, h_y_km = 0, h_z_km = 0, min_segment_km = 0;
  double rows = 0, levels = 0;
  long nodes = 0, edges = 0;
  double geometry_s = 0;
  std::string astar_status;
  long astar_edge_checks = 0, astar_terrain_samples = 0, astar_expansions = 0;
  bool tables = false;
  long feasible_edges = 0, dp_states = 0, table_terrain_samples = 0;
  double memory_mb = 0, lattice_s = 0;
  int dpga_q = 0;
  std::string dp_status, dp_message;
};

json to_json(const ScalingPoint& p) {
  json j = {{"r", p.r},
            {"n", p.n},
            {"l_y", p.l_y},
            {"l_z", p.l_z},
            {"h_x_km", p.h_x_km},
            {"h_y_km", p.h_y_km},
            {"h_z_km", p.h_z_km},
            {"min_segment_km", p.min_segment_km},
            {"rows", p.rows},
            {"levels", p.levels},
            {"nodes", p.nodes},
            {"edges", p.edges},
            {"geometry_s", p.geometry_s},
            {"astar_status", p.astar_status},
            {"astar_edge_checks", p.astar_edge_checks},
            {"astar_terrain_samples", p.astar_terrain_samples},
            {"astar_expansions", p.astar_expansions},
            {"tables", p.tables}};
  if (p.tables) {
    j["feasible_edges"] = p.feasible_edges;
    j["dp_states"] = p.dp_states;
    j["table_terrain_samples"] = p.table_terrain_samples;
    j["memory_mb"] = p.memory_mb;
    j["lattice_s"] = p.lattice_s;
    j["dpga_q"] = p.dpga_q;
    j["dp_status"] = p.dp_status;
    j["dp_message"] = p.dp_message;
  }
  return j;
}

struct SweepRun {
  std::vector<ScalingPoint> points;
  std::string stop;  // why the sweep stopped where it did
};

// The tables' own estimate (core/budget.hpp), the one Lattice::build checks, in MB.
double table_estimate_mb(const Problem& shape, int threads) {
  LatticeOptions lo;
  lo.threads = threads;
  return estimate_lattice_memory(
             make_lattice_shape(shape.scenario(), shape.terrain().extent(), shape.start(),
                                shape.target(), shape.n(), shape.l_y(), shape.l_z()),
             lo)
             .bytes /
         1e6;
}

// The geometry's figures and A*'s run on it (A* needs no tables).
ScalingPoint geometry_point(Context& ctx, const Scenario& s,
                            const std::shared_ptr<const Problem>& shape_ptr,
                            const std::string& sweep, int r, const std::string& variant) {
  const Problem& shape = *shape_ptr;
  const Lattice& lat = shape.lattice_geometry();
  ScalingPoint p;
  p.sweep = sweep;
  p.r = r;
  p.variant = variant;
  p.n = shape.n();
  p.l_y = shape.l_y();
  p.l_z = shape.l_z();
  p.h_x_km = s.lattice.h_x_km;
  p.h_y_km = s.lattice.h_y_km;
  p.h_z_km = s.lattice.h_z_km;
  p.min_segment_km = s.constraints.min_segment_km;
  p.rows = lat.row_max() - lat.row_min() + 1;
  p.levels = lat.level_max() + 1;
  p.nodes = lat.stats().nodes;
  p.edges = lat.candidate_edges();
  p.geometry_s = ctx.lattice_seconds(shape);
  const std::size_t astar_idx = ctx.run_jobs({{shape_ptr, variant, kAstar, 0}}).front();
  const PlanResult& astar = ctx.records()[astar_idx].result;
  p.astar_status = to_string(astar.status);
  p.astar_edge_checks = astar.details.value("edge_checks", 0L);
  p.astar_terrain_samples = astar.details.value("terrain_samples", 0L);
  p.astar_expansions = astar.details.value("expansions", 0L);
  return p;
}

// DP, GA and DPGA on the tables of the size; returns the DP's record. The geometry `shape` is
// still held while the tables are built.
const RunRecord& run_tabled(Context& ctx, const Scenario& s, const Problem& shape,
                            ScalingPoint& p) {
  const ExperimentOptions& o = ctx.options();
  const std::shared_ptr<const Problem> problem =
      ctx.build_problem(s, static_cast<double>(shape.lattice_geometry().stats().memory_bytes));
  const int q = std::min(o.table4_q, problem->n() - 1);
  const double lattice_s = ctx.lattice_seconds(*problem);
  std::vector<RunJob> jobs;
  // The DP's limit covers build + search, so its search gets what the build left.
  jobs.push_back({problem, p.variant, kDp, 0, std::max(1e-3, o.dp_time_limit_s - lattice_s)});
  for (int run = 0; run < o.scaling_runs; ++run) {
    jobs.push_back({problem, p.variant, kGa, run});
    jobs.push_back({problem, p.variant, dpga_config(q), run});
  }
  const std::vector<std::size_t> idx = ctx.run_jobs(jobs);
  const RunRecord& dp_rec = ctx.records()[idx.front()];
  const LatticeStats& st = problem->lattice().stats();
  p.tables = true;
  p.feasible_edges = st.feasible_edges;
  p.dp_states = dp_rec.result.details.is_object() ? dp_rec.result.details.value("states", 0L) : 0L;
  p.table_terrain_samples = st.terrain_samples;
  p.memory_mb = st.memory_bytes / 1e6;
  p.lattice_s = lattice_s;
  p.dpga_q = q;
  p.dp_status = to_string(dp_rec.result.status);
  p.dp_message = dp_rec.result.message;
  return dp_rec;
}

SweepRun run_sweep(Context& ctx, const Sweep& sw) {
  const ExperimentOptions& o = ctx.options();
  SweepRun out;
  out.stop = "reached --max-r = " + std::to_string(o.max_r);
  // DP, GA and DPGA need the edge tables; once the DP has stopped (time or memory), the
  // best-first planner, which needs none, goes on alone up to --max-r.
  bool tabled = true;
  for (int r = 1; r <= o.max_r; ++r) {
    const Scenario s = refine(o.scenario, sw.key, r);
    const std::string variant = "sweep " + sw.key + " r=" + std::to_string(r);
    // Geometry first (no tables): the best-first planner runs on it, and it tells whether the
    // tables would fit in memory.
    ProblemOptions geo;
    geo.threads = o.threads;
    geo.lattice_tables = false;
    const auto shape_ptr = std::make_shared<const Problem>(Problem::build(s, geo));
    const Problem& shape = *shape_ptr;
    if (r == 1) ctx.require_table4_q(shape);  // n only grows with r
    const double est_mb = table_estimate_mb(shape, o.threads);
    if (tabled && est_mb > o.max_lattice_mb) {
      out.stop = "the DP stopped before r = " + std::to_string(r) + ", which would need about " +
                 fmt(est_mb, 0) +
                 " MB of lattice tables, over --max-lattice-mb = " + fmt(o.max_lattice_mb, 0);
      tabled = false;
    }
    out.points.push_back(geometry_point(ctx, s, shape_ptr, sw.key, r, variant));
    if (!tabled) continue;
    const RunRecord& dp_rec = run_tabled(ctx, s, shape, out.points.back());
    const bool dp_done = dp_rec.result.status != PlanStatus::budget_exhausted;
    if (!dp_done || dp_rec.total_s() > o.dp_time_limit_s) {
      out.stop = "the DP passed --dp-time-limit = " + fmt(o.dp_time_limit_s, 1) +
                 " s at r = " + std::to_string(r) + " (" + fmt(dp_rec.total_s(), 2) +
                 " s incl. lattice" + (dp_done ? ")" : ", stopped unfinished)");
      tabled = false;
    }
  }
  return out;
}

// The sweep as first stated (rows kept at h_y), at r = 2, to show why (b) refines rows too.
std::string literal_b_outcome(Context& ctx) {
  const Scenario s = refine(ctx.options().scenario, "b", 2, /*literal_b=*/true);
  const std::shared_ptr<const Problem> problem = ctx.build_problem(s);
  const std::vector<std::size_t> idx = ctx.run_jobs({{problem, "sweep b literal r=2", kDp, 0}});
  const RunRecord& rec = ctx.records()[idx.front()];
  return std::string(to_string(rec.result.status)) +
         (rec.solved() ? ", cost " + fmt(rec.cost(), 4) : ": " + rec.result.message);
}

// ------------------------------------------------------------------------------------------
// Reporting: per size the planners' group summaries and a table row; per sweep the growth
// exponents, the crossing sentence and the verdict line.

// The planners' summaries at one size; dp, ga and dpga only where the tables were built.
struct SizeSummaries {
  GroupSummary astar;
  std::optional<GroupSummary> dp, ga, dpga;

  const GroupSummary* of(const std::string& name) const {
    if (name == "astar") return &astar;
    const std::optional<GroupSummary>& g = name == "dp" ? dp : name == "ga" ? ga : dpga;
    return g ? &*g : nullptr;
  }
  json to_json() const {
    json pl = {{"astar", detail::to_json(astar)}};
    if (dp) pl["dp"] = detail::to_json(*dp);
    if (ga) pl["ga"] = detail::to_json(*ga);
    if (dpga) pl["dpga"] = detail::to_json(*dpga);
    return pl;
  }
};

SizeSummaries summaries_at(const Context& ctx, const ScalingPoint& p) {
  SizeSummaries s;
  s.astar = group_summary(ctx.select(p.variant, kAstar));
  if (p.tables) {
    s.dp = group_summary(ctx.select(p.variant, kDp));
    s.ga = group_summary(ctx.select(p.variant, kGa));
    s.dpga = group_summary(ctx.select(p.variant, RunConfig{"dpga", json{{"q", p.dpga_q}}, ""}));
  }
  return s;
}

// Counts over the sizes of one sweep, for the verdict.
struct SweepCounts {
  int dpga_faster_search = 0, dpga_faster_total = 0, compared = 0;
  int dpga_beats_astar = 0, compared_astar = 0;
};

const std::vector<std::string> kScalingPlanners = {"dp", "ga", "dpga", "astar"};

// The table row of one size; counts the comparisons of DPGA with the DP and A*.
std::vector<std::string> size_row(const ScalingPoint& p, const SizeSummaries& pl, SweepCounts& c) {
  const double as = pl.astar.median_s;
  const bool astar_ok = pl.astar.solved > 0;
  std::string dp_cell = "not run", lattice_cell = "-", memory_cell = "-";
  std::vector<std::string> tail = {"-", "-", "-", "-", "-", "-"};
  if (p.tables) {
    const double dps = pl.dp->median_s, dpt = pl.dp->median_total_s;
    const double gs = pl.dpga->median_s, gt = pl.dpga->median_total_s;
    const bool dp_ok = pl.dp->solved > 0;
    if (dp_ok && std::isfinite(gs)) {
      ++c.compared;
      if (gs < dps) ++c.dpga_faster_search;
      if (gt < dpt) ++c.dpga_faster_total;
    }
    // Equal quality: every DPGA run reached the optimum.
    if (astar_ok && std::isfinite(gs) && pl.dpga->solved > 0) {
      ++c.compared_astar;
      if (pl.dpga->all_optimal() && gs < as) ++c.dpga_beats_astar;
    }
    auto gap = [](const GroupSummary& g) {
      return pct(g.gap_median_pct, 1) + " [" + pct(g.gap_worst_pct, 1) + "]";
    };
    // An unfinished DP is a lower bound on its time, never a measurement of it.
    dp_cell = dp_ok ? fmt(dps, 4) : "unfinished (> " + fmt(dps, 1) + ")";
    lattice_cell = fmt(p.lattice_s, 3);
    memory_cell = fmt(p.memory_mb, 1);
    tail = {fmt(pl.ga->median_s, 4),
            gap(*pl.ga),
            fmt(gs, 4),
            gap(*pl.dpga),
            dp_ok ? fmt(gs / dps, 2) : "-",
            dp_ok ? fmt(gt / dpt, 2) : "-"};
  }
  std::vector<std::string> row = {std::to_string(p.r),
                                  std::to_string(p.n),
                                  fmt(p.rows, 0) + " x " + fmt(p.levels, 0),
                                  std::to_string(p.l_y) + ", " + std::to_string(p.l_z),
                                  std::to_string(p.nodes),
                                  std::to_string(p.edges),
                                  memory_cell,
                                  lattice_cell,
                                  dp_cell,
                                  astar_ok ? fmt(as, 4) : p.astar_status,
                                  std::to_string(p.astar_edge_checks)};
  row.insert(row.end(), tail.begin(), tail.end());
  return row;
}

// Per planner, over the sizes of a sweep: search and total times (NaN where not solved), the
// candidate edges and r.
struct Series {
  std::map<std::string, std::vector<double>> t_search, t_total, edges, r;
};

void add_to_series(Series& s, const ScalingPoint& p, const SizeSummaries& pl) {
  for (const std::string& name : kScalingPlanners) {
    const GroupSummary* g = pl.of(name);
    const bool ok = g != nullptr && g->solved > 0;
    s.t_search[name].push_back(ok ? g->median_s : kNaN);
    s.t_total[name].push_back(ok ? g->median_total_s : kNaN);
    s.edges[name].push_back(static_cast<double>(p.edges));
    s.r[name].push_back(p.r);
  }
}

// The growth exponents as JSON and as the markdown table's rows.
json exponents(Series& s, std::vector<std::vector<std::string>>& erows) {
  json exps = json::object();
  for (const std::string& name : kScalingPlanners) {
    const double se = loglog_slope(s.edges[name], s.t_search[name]);
    const double te = loglog_slope(s.edges[name], s.t_total[name]);
    const double sr = loglog_slope(s.r[name], s.t_search[name]);
    const double tr = loglog_slope(s.r[name], s.t_total[name]);
    exps[name] = {{"search_vs_edges", finite_or_null(se)},
                  {"total_vs_edges", finite_or_null(te)},
                  {"search_vs_r", finite_or_null(sr)},
                  {"total_vs_r", finite_or_null(tr)}};
    std::string upper = name == "astar" ? "A*" : name;
    std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
    erows.push_back({upper, fmt(sr, 2), fmt(tr, 2), fmt(se, 2), fmt(te, 2)});
  }
  return exps;
}

// Where the DP grows faster, the two fitted lines cross at some size: say where.
std::string crossing(Series& s, const SweepCounts& c) {
  std::vector<double> ed, td, eg, tg;
  for (std::size_t i = 0; i < s.edges["dp"].size(); ++i) {
    ed.push_back(s.edges["dp"][i]);
    td.push_back(s.t_search["dp"][i]);
    eg.push_back(s.edges["dpga"][i]);
    tg.push_back(s.t_search["dpga"][i]);
  }
  const auto [bd, ad] = loglog_fit(ed, td);
  const auto [bg, ag] = loglog_fit(eg, tg);
  return crossing_sentence(bd, ad, bg, ag, min_of(ed), max_of(ed), c.dpga_faster_search,
                           c.compared);
}

struct SweepReport {
  json data;
  std::string md;
  std::string verdict;
  int dpga_faster_search = 0;
  int dpga_beats_astar = 0, compared_astar = 0;
};

SweepReport report_sweep(const Context& ctx, const Sweep& sw, const SweepRun& run) {
  json pts = json::array();
  std::vector<std::vector<std::string>> rows;
  Series series;
  SweepCounts c;
  for (const ScalingPoint& p : run.points) {
    const SizeSummaries pl = summaries_at(ctx, p);
    json info = to_json(p);
    info["planners"] = pl.to_json();
    add_to_series(series, p, pl);
    rows.push_back(size_row(p, pl, c));
    pts.push_back(info);
  }
  std::vector<std::vector<std::string>> erows;
  SweepReport out;
  out.data = {{"key", sw.key},
              {"label", sw.label},
              {"points", pts},
              {"exponents", exponents(series, erows)},
              {"stopped", run.stop},
              {"dpga_faster_than_dp_search", c.dpga_faster_search},
              {"dpga_faster_than_dp_total", c.dpga_faster_total},
              {"sizes_compared", c.compared},
              {"dpga_optimal_and_faster_than_astar", c.dpga_beats_astar},
              {"sizes_compared_astar", c.compared_astar}};
  out.md = "### Sweep " + sw.label + "\n\n";
  out.md +=
      md_table({"r", "n", "rows x levels", "l_y, l_z", "nodes", "edges", "tables/MB", "lattice/s",
                "DP search/s", "A*/s", "A* edge checks", "GA/s", "GA gap median [worst]", "DPGA/s",
                "DPGA gap median [worst]", "DPGA/DP search", "DPGA/DP incl. lattice"},
               rows);
  out.md += "\nStopped: " + run.stop + ".\n\n";
  out.md +=
      "Growth exponents (least-squares slope of log time against log r and against log "
      "edges):\n\n";
  out.md += md_table(
      {"planner", "search vs r", "incl. lattice vs r", "search vs edges", "incl. lattice vs edges"},
      erows);
  out.md += "\n";
  out.verdict = "* Sweep (" + sw.key + "): DPGA was faster than the DP at " +
                std::to_string(c.dpga_faster_search) + " of " + std::to_string(c.compared) +
                " sizes in search time and at " + std::to_string(c.dpga_faster_total) + " of " +
                std::to_string(c.compared) + " including the lattice build." + crossing(series, c) +
                " Against the best-first exact planner (A*, no tables), sizes at which DPGA "
                "reached the optimum in every run and its search on prebuilt tables took less "
                "time than A*'s whole plan: " +
                std::to_string(c.dpga_beats_astar) + " of " + std::to_string(c.compared_astar) +
                ".\n";
  out.dpga_faster_search = c.dpga_faster_search;
  out.dpga_beats_astar = c.dpga_beats_astar;
  out.compared_astar = c.compared_astar;
  return out;
}

std::string scaling_intro(const ExperimentOptions& o, const std::string& literal_b_message) {
  std::string md = "## Scaling: how each planner's time grows with the lattice\n\n";
  md +=
      "The paper's claim is that DPGA avoids the DP's \"curse of dimension\". Here the "
      "planners run on the same lattice at growing sizes. At each size: the DP and the "
      "best-first exact planner (A*) once (both are deterministic), GA and DPGA " +
      std::to_string(o.scaling_runs) +
      " seeded runs each (median time, median and worst gap to the DP optimum). A* runs on the "
      "lattice's geometry without edge tables (its time includes its cost-to-go bound; "
      "\"lattice/s\" is the table build the others share). The DP's budget is "
      "--dp-time-limit = " +
      fmt(o.dp_time_limit_s, 1) +
      " s for lattice build + search; after the first size past it (or whose tables would "
      "exceed --max-lattice-mb) only A* goes on, up to --max-r; a DP stopped by the limit is "
      "shown as unfinished with the time it had used. DPGA uses "
      "q = " +
      std::to_string(o.table4_q) +
      " with its fixed default budget, the GA its "
      "defaults (100 x 200).\n\n";
  md +=
      "Sweep (b) also divides h_y by r: as first stated (h_x / r and L_min / r only) it has no "
      "feasible trajectory already at r = 2, because a one-row move of 5 km over 2.5 km of "
      "plane spacing turns by 63 deg > theta_1. Measured, DP at r = 2 with h_y kept: " +
      literal_b_message +
      (!literal_b_message.empty() && literal_b_message.back() == '.' ? "\n\n" : ".\n\n");
  return md;
}

std::string scaling_verdict(const std::string& verdict, int faster_anywhere) {
  std::string md = "### Verdict on \"DPGA beats DP\"\n\n" + verdict;
  md +=
      "\nOn this implementation the DP is a table-driven recursion whose work is states x "
      "decisions; the GA and DPGA read the same tables, and the lattice build (clearance "
      "sampling) is shared by all, so it cannot be what separates them. " +
      std::string(faster_anywhere == 0
                      ? "The paper's claim that DPGA beats DP does not hold at any size measured "
                        "here.\n\n"
                      : "The paper's claim that DPGA beats DP holds here only at the sizes "
                        "counted above as DPGA faster; at every other size measured it does "
                        "not.\n\n");
  return md;
}

// DPGA against the exact planner that is `plan`'s default, at equal quality.
std::string astar_verdict(int beats_astar_anywhere, int compared_astar_anywhere) {
  return "Against the exact planner that is `plan`'s default (A*), at equal quality (DPGA at "
         "the optimum in every run): " +
         (beats_astar_anywhere == 0
              ? "DPGA was faster at none of the " + std::to_string(compared_astar_anywhere) +
                    " sizes compared, even with its edge tables (which A* does not build) left "
                    "out of its time. Where DPGA wins, if anywhere, is outside what was "
                    "measured.\n\n"
              : "DPGA was faster at " + std::to_string(beats_astar_anywhere) + " of " +
                    std::to_string(compared_astar_anywhere) +
                    " sizes compared, with its edge tables (which A* does not build) left out of "
                    "its time; at the others it was not.\n\n");
}

}  // namespace

void scaling(Context& ctx) {
  const ExperimentOptions& o = ctx.options();
  const std::vector<Sweep> sweeps = {
      {"a", "(a) finer rows and levels: h_y / r, h_z / r, lambda * r (same planes)"},
      {"b", "(b) more planes: h_x / r, L_min / r, h_y / r, n - 1 = (n_1 - 1) r"}};
  ctx.begin("scaling", static_cast<long>(sweeps.size()) * o.max_r * (2 + 2 * o.scaling_runs) + 1);
  std::vector<SweepRun> measured;
  for (const Sweep& sw : sweeps) measured.push_back(run_sweep(ctx, sw));
  const std::string literal_b_message = literal_b_outcome(ctx);
  ctx.assign_gaps();

  json jsweeps = json::array();
  std::string md = scaling_intro(o, literal_b_message);
  std::string verdict;
  int faster_anywhere = 0;  // sizes, over both sweeps, where DPGA beat the DP in search time
  int beats_astar_anywhere = 0, compared_astar_anywhere = 0;  // the same against A*
  for (std::size_t i = 0; i < sweeps.size(); ++i) {
    SweepReport rep = report_sweep(ctx, sweeps[i], measured[i]);
    jsweeps.push_back(std::move(rep.data));
    md += rep.md;
    verdict += rep.verdict;
    faster_anywhere += rep.dpga_faster_search;
    beats_astar_anywhere += rep.dpga_beats_astar;
    compared_astar_anywhere += rep.compared_astar;
  }
  json& sum = ctx.summary("scaling");
  sum = {{"runs", o.scaling_runs}, {"dp_time_limit_s", o.dp_time_limit_s},
         {"max_r", o.max_r},       {"machine", machine_description()},
         {"sweeps", jsweeps},      {"literal_b_r2", literal_b_message}};
  const std::string data = ctx.data_path("scaling_summary.json");
  ctx.write_data(data, sum);
  ctx.plot("scaling.py", {data, ctx.figure_base("scaling_time")},
           {ctx.figure_base("scaling_time")});
  md += scaling_verdict(verdict, faster_anywhere);
  md += astar_verdict(beats_astar_anywhere, compared_astar_anywhere);
  md += ctx.figure_md(ctx.figure_base("scaling_time"),
                      "Scaling: time against lattice size (log axes)");
  ctx.add_section(md);
}

}  // namespace uavplan::detail
