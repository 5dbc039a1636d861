// The scaling study: the "curse of dimension" the paper invokes but does not measure. Two sweeps
// over a refinement factor r: (a) finer rows and levels on the same planes, with the perturbation
// limits scaled so the same physical manoeuvres stay possible; (b) more planes, with the plane
// spacing, the minimum segment and the row spacing scaled together so the lattice keeps its
// shape. At each size DP, GA and DPGA run on the same lattice tables until the DP passes the time
// limit; growth exponents are log-log least-squares slopes of time against the lattice's size.
#include <algorithm>
#include <cmath>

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

// Planes of a scenario as the problem derives them (spec section 4).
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

double num(const json& j, const char* key) {
  return j.contains(key) && j.at(key).is_number() ? j.at(key).get<double>() : kNaN;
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
  const std::string at = fits + " cross at about " + fmt(e, 0) + " candidate edges";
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

void scaling(Context& ctx) {
  const ExperimentOptions& o = ctx.options();
  const int runs = o.scaling_runs;
  const std::vector<Sweep> sweeps = {
      {"a", "(a) finer rows and levels: h_y / r, h_z / r, lambda * r (same planes)"},
      {"b", "(b) more planes: h_x / r, L_min / r, h_y / r, n - 1 = (n_1 - 1) r"}};
  const Config dp{"dp", json::object(), "DP"};
  const Config ga{"ga", json::object(), "GA"};
  const Config astar{"astar", json::object(), "A*"};
  ctx.begin("scaling", static_cast<long>(sweeps.size()) * o.max_r * (2 + 2 * runs) + 1);

  struct Point {
    std::string sweep;
    int r;
    std::string variant;
    json info;
  };
  std::vector<Point> points;
  json stops = json::object();
  std::string literal_b_message;
  for (const Sweep& sw : sweeps) {
    std::string stop = "reached --max-r = " + std::to_string(o.max_r);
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
      const Problem shape = Problem::build(s, geo);
      if (r == 1) ctx.require_table4_q(shape);  // n only grows with r
      const Lattice& lat = shape.lattice_geometry();
      const double rows = lat.row_max() - lat.row_min() + 1;
      const double levels = lat.level_max() + 1;
      // The tables' own estimate (core/budget.hpp), the one Lattice::build checks.
      LatticeOptions lo;
      lo.threads = o.threads;
      const double est_mb =
          estimate_lattice_memory(
              make_lattice_shape(shape.scenario(), shape.terrain().extent(), shape.start(),
                                 shape.target(), shape.n(), shape.l_y(), shape.l_z()),
              lo)
              .bytes /
          1e6;
      if (tabled && est_mb > o.max_lattice_mb) {
        stop = "the DP stopped before r = " + std::to_string(r) + ", which would need about " +
               fmt(est_mb, 0) +
               " MB of lattice tables, over --max-lattice-mb = " + fmt(o.max_lattice_mb, 0);
        tabled = false;
      }
      const std::size_t astar_idx = ctx.run_jobs({{&shape, variant, astar, 0}}).front();
      const RunRecord& astar_rec = ctx.records()[astar_idx];
      json info = {{"r", r},
                   {"n", shape.n()},
                   {"l_y", shape.l_y()},
                   {"l_z", shape.l_z()},
                   {"h_x_km", s.lattice.h_x_km},
                   {"h_y_km", s.lattice.h_y_km},
                   {"h_z_km", s.lattice.h_z_km},
                   {"min_segment_km", s.constraints.min_segment_km},
                   {"rows", rows},
                   {"levels", levels},
                   {"nodes", lat.stats().nodes},
                   {"edges", lat.candidate_edges()},
                   {"geometry_s", shape.lattice_build_seconds()},
                   {"astar_status", to_string(astar_rec.result.status)},
                   {"astar_edge_checks", astar_rec.result.details.value("edge_checks", 0L)},
                   {"astar_terrain_samples", astar_rec.result.details.value("terrain_samples", 0L)},
                   {"astar_expansions", astar_rec.result.details.value("expansions", 0L)},
                   {"tables", tabled}};
      if (!tabled) {
        points.push_back({sw.key, r, variant, info});
        continue;
      }
      // The geometry above is still held while the tables are built.
      const std::unique_ptr<Problem> owned =
          ctx.build_problem(s, static_cast<double>(lat.stats().memory_bytes));
      const Problem* problem = owned.get();
      const int q = std::min(o.table4_q, problem->n() - 1);
      const Config dpga{"dpga", json{{"q", q}}, "DPGA q=" + std::to_string(q)};
      const double lattice_s = problem->lattice_build_seconds();
      std::vector<Job> jobs;
      // The DP's limit covers build + search, so its search gets what the build left.
      jobs.push_back({problem, variant, dp, 0, std::max(1e-3, o.dp_time_limit_s - lattice_s)});
      for (int run = 0; run < runs; ++run) {
        jobs.push_back({problem, variant, ga, run});
        jobs.push_back({problem, variant, dpga, run});
      }
      const std::vector<std::size_t> idx = ctx.run_jobs(jobs);
      const RunRecord& dp_rec = ctx.records()[idx.front()];
      const LatticeStats& st = problem->lattice().stats();
      info["feasible_edges"] = st.feasible_edges;
      info["dp_states"] =
          dp_rec.result.details.is_object() ? dp_rec.result.details.value("states", 0L) : 0L;
      info["table_terrain_samples"] = st.terrain_samples;
      info["memory_mb"] = st.memory_bytes / 1e6;
      info["lattice_s"] = lattice_s;
      info["dpga_q"] = q;
      info["dp_status"] = to_string(dp_rec.result.status);
      info["dp_message"] = dp_rec.result.message;
      points.push_back({sw.key, r, variant, info});
      const bool dp_done = dp_rec.result.status != PlanStatus::budget_exhausted;
      if (!dp_done || dp_rec.total_s() > o.dp_time_limit_s) {
        stop = "the DP passed --dp-time-limit = " + fmt(o.dp_time_limit_s, 1) +
               " s at r = " + std::to_string(r) + " (" + fmt(dp_rec.total_s(), 2) +
               " s incl. lattice" + (dp_done ? ")" : ", stopped unfinished)");
        tabled = false;
      }
    }
    stops[sw.key] = stop;
  }
  // The sweep as first stated (rows kept at h_y), at r = 2, to show why (b) refines rows too.
  {
    const Scenario s = refine(o.scenario, "b", 2, /*literal_b=*/true);
    std::unique_ptr<Problem> problem = ctx.build_problem(s);
    const std::vector<std::size_t> idx =
        ctx.run_jobs({{problem.get(), "sweep b literal r=2", dp, 0}});
    const RunRecord& rec = ctx.records()[idx.front()];
    literal_b_message = std::string(to_string(rec.result.status)) +
                        (rec.solved() ? ", cost " + fmt(rec.cost(), 4) : ": " + rec.result.message);
  }
  ctx.assign_gaps();

  json jsweeps = json::array();
  std::string md = "## Scaling: how each planner's time grows with the lattice\n\n";
  md +=
      "The paper's claim is that DPGA avoids the DP's \"curse of dimension\". Here the "
      "planners run on the same lattice at growing sizes. At each size: the DP and the "
      "best-first exact planner (A*) once (both are deterministic), GA and DPGA " +
      std::to_string(runs) +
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
  std::string verdict;
  int faster_anywhere = 0;  // sizes, over both sweeps, where DPGA beat the DP in search time
  int beats_astar_anywhere = 0, compared_astar_anywhere = 0;  // the same against A*
  for (const Sweep& sw : sweeps) {
    json pts = json::array();
    std::vector<std::vector<std::string>> rows;
    std::map<std::string, std::vector<double>> t_search, t_total, edges_of, r_of;
    int dpga_faster_search = 0, dpga_faster_total = 0, compared = 0;
    int dpga_beats_astar = 0, compared_astar = 0;
    for (const Point& p : points) {
      if (p.sweep != sw.key) continue;
      json info = p.info;
      json pl = json::object();
      const bool tabled = info["tables"].get<bool>();
      pl["astar"] = group_summary(ctx.select(p.variant, astar));
      if (tabled) {
        for (const Config& c : {dp, ga}) pl[c.planner] = group_summary(ctx.select(p.variant, c));
        const int q = info["dpga_q"].get<int>();
        pl["dpga"] = group_summary(ctx.select(p.variant, Config{"dpga", json{{"q", q}}, ""}));
      }
      info["planners"] = pl;
      for (const char* name : {"dp", "ga", "dpga", "astar"}) {
        const bool ok = pl.contains(name) && num(pl[name], "solved") > 0;
        t_search[name].push_back(ok ? num(pl[name], "median_s") : kNaN);
        t_total[name].push_back(ok ? num(pl[name], "median_total_s") : kNaN);
        edges_of[name].push_back(info["edges"].get<double>());
        r_of[name].push_back(p.r);
      }
      const double as = num(pl["astar"], "median_s");
      const bool astar_ok = num(pl["astar"], "solved") > 0;
      std::string dp_cell = "not run", lattice_cell = "-", memory_cell = "-";
      std::vector<std::string> tail = {"-", "-", "-", "-", "-", "-"};
      if (tabled) {
        const double dps = num(pl["dp"], "median_s"), dpt = num(pl["dp"], "median_total_s");
        const double gs = num(pl["dpga"], "median_s"), gt = num(pl["dpga"], "median_total_s");
        const bool dp_ok = num(pl["dp"], "solved") > 0;
        if (dp_ok && std::isfinite(gs)) {
          ++compared;
          if (gs < dps) ++dpga_faster_search;
          if (gt < dpt) ++dpga_faster_total;
        }
        // Equal quality: every DPGA run reached the optimum.
        if (astar_ok && std::isfinite(gs) && num(pl["dpga"], "solved") > 0) {
          ++compared_astar;
          const bool all_optimal = num(pl["dpga"], "optimal_runs") == num(pl["dpga"], "runs");
          if (all_optimal && gs < as) ++dpga_beats_astar;
        }
        auto gap = [&](const char* name) {
          const json& g = pl[name];
          return pct(num(g, "gap_median_pct"), 1) + " [" + pct(num(g, "gap_worst_pct"), 1) + "]";
        };
        // An unfinished DP is a lower bound on its time, never a measurement of it.
        dp_cell = dp_ok ? fmt(dps, 4) : "unfinished (> " + fmt(dps, 1) + ")";
        lattice_cell = fmt(info["lattice_s"].get<double>(), 3);
        memory_cell = fmt(info["memory_mb"].get<double>(), 1);
        tail = {fmt(num(pl["ga"], "median_s"), 4),
                gap("ga"),
                fmt(gs, 4),
                gap("dpga"),
                dp_ok ? fmt(gs / dps, 2) : "-",
                dp_ok ? fmt(gt / dpt, 2) : "-"};
      }
      std::vector<std::string> row = {
          std::to_string(p.r),
          std::to_string(info["n"].get<int>()),
          fmt(info["rows"].get<double>(), 0) + " x " + fmt(info["levels"].get<double>(), 0),
          std::to_string(info["l_y"].get<int>()) + ", " + std::to_string(info["l_z"].get<int>()),
          std::to_string(info["nodes"].get<long>()),
          std::to_string(info["edges"].get<long>()),
          memory_cell,
          lattice_cell,
          dp_cell,
          astar_ok ? fmt(as, 4) : info["astar_status"].get<std::string>(),
          std::to_string(info["astar_edge_checks"].get<long>())};
      row.insert(row.end(), tail.begin(), tail.end());
      rows.push_back(row);
      pts.push_back(info);
    }
    json exps = json::object();
    std::vector<std::vector<std::string>> erows;
    for (const char* name : {"dp", "ga", "dpga", "astar"}) {
      const double se = loglog_slope(edges_of[name], t_search[name]);
      const double te = loglog_slope(edges_of[name], t_total[name]);
      const double sr = loglog_slope(r_of[name], t_search[name]);
      const double tr = loglog_slope(r_of[name], t_total[name]);
      exps[name] = {{"search_vs_edges", finite_or_null(se)},
                    {"total_vs_edges", finite_or_null(te)},
                    {"search_vs_r", finite_or_null(sr)},
                    {"total_vs_r", finite_or_null(tr)}};
      std::string upper = name == std::string("astar") ? "A*" : name;
      std::transform(upper.begin(), upper.end(), upper.begin(), ::toupper);
      erows.push_back({upper, fmt(sr, 2), fmt(tr, 2), fmt(se, 2), fmt(te, 2)});
    }
    jsweeps.push_back({{"key", sw.key},
                       {"label", sw.label},
                       {"points", pts},
                       {"exponents", exps},
                       {"stopped", stops[sw.key]},
                       {"dpga_faster_than_dp_search", dpga_faster_search},
                       {"dpga_faster_than_dp_total", dpga_faster_total},
                       {"sizes_compared", compared},
                       {"dpga_optimal_and_faster_than_astar", dpga_beats_astar},
                       {"sizes_compared_astar", compared_astar}});
    md += "### Sweep " + sw.label + "\n\n";
    md +=
        md_table({"r", "n", "rows x levels", "l_y, l_z", "nodes", "edges", "tables/MB", "lattice/s",
                  "DP search/s", "A*/s", "A* edge checks", "GA/s", "GA gap median [worst]",
                  "DPGA/s", "DPGA gap median [worst]", "DPGA/DP search", "DPGA/DP incl. lattice"},
                 rows);
    md += "\nStopped: " + stops[sw.key].get<std::string>() + ".\n\n";
    md +=
        "Growth exponents (least-squares slope of log time against log r and against log "
        "edges):\n\n";
    md += md_table({"planner", "search vs r", "incl. lattice vs r", "search vs edges",
                    "incl. lattice vs edges"},
                   erows);
    md += "\n";
    // Where the DP grows faster, the two fitted lines cross at some size: say where.
    std::string cross;
    {
      std::vector<double> ed, td, eg, tg;
      for (std::size_t i = 0; i < edges_of["dp"].size(); ++i) {
        ed.push_back(edges_of["dp"][i]);
        td.push_back(t_search["dp"][i]);
        eg.push_back(edges_of["dpga"][i]);
        tg.push_back(t_search["dpga"][i]);
      }
      const auto [bd, ad] = loglog_fit(ed, td);
      const auto [bg, ag] = loglog_fit(eg, tg);
      cross =
          crossing_sentence(bd, ad, bg, ag, min_of(ed), max_of(ed), dpga_faster_search, compared);
    }
    verdict += "* Sweep (" + sw.key + "): DPGA was faster than the DP at " +
               std::to_string(dpga_faster_search) + " of " + std::to_string(compared) +
               " sizes in search time and at " + std::to_string(dpga_faster_total) + " of " +
               std::to_string(compared) + " including the lattice build." + cross +
               " Against the best-first exact planner (A*, no tables), sizes at which DPGA reached "
               "the optimum in every run and its search on prebuilt tables took less time than "
               "A*'s whole plan: " +
               std::to_string(dpga_beats_astar) + " of " + std::to_string(compared_astar) + ".\n";
    faster_anywhere += dpga_faster_search;
    beats_astar_anywhere += dpga_beats_astar;
    compared_astar_anywhere += compared_astar;
  }
  json& sum = ctx.summary("scaling");
  sum = {{"runs", runs},      {"dp_time_limit_s", o.dp_time_limit_s},
         {"max_r", o.max_r},  {"machine", machine_description()},
         {"sweeps", jsweeps}, {"literal_b_r2", literal_b_message}};
  const std::string data = ctx.data_path("scaling_summary.json");
  write_json_file(data, sum);
  ctx.plot("scaling.py", {data, ctx.figure_base("scaling_time")},
           {ctx.figure_base("scaling_time")});

  md += "### Verdict on \"DPGA beats DP\"\n\n" + verdict;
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
  md +=
      "Against the exact planner that is `plan`'s default (A*), at equal quality (DPGA at "
      "the optimum in every run): " +
      (beats_astar_anywhere == 0
           ? "DPGA was faster at none of the " + std::to_string(compared_astar_anywhere) +
                 " sizes compared, even with its edge tables (which A* does not build) left out "
                 "of its time. Where DPGA wins, if anywhere, is outside what was measured.\n\n"
           : "DPGA was faster at " + std::to_string(beats_astar_anywhere) + " of " +
                 std::to_string(compared_astar_anywhere) +
                 " sizes compared, with its edge tables (which A* does not build) left out of "
                 "its time; at the others it was not.\n\n");
  md += ctx.figure_md(ctx.figure_base("scaling_time"),
                      "Scaling: time against lattice size (log axes)");
  ctx.add_section(md);
}

}  // namespace uavplan::detail
