// The run table (experiment/run_table.hpp): statistics over runs, the typed group summary, the
// gaps to the DP optimum and the runs.csv text.
#include "experiment/run_table.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <sstream>

namespace uavplan::detail {

using nlohmann::json;

namespace {

std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_number(double v) {
  if (!std::isfinite(v)) return "";
  std::ostringstream out;
  out.precision(17);
  out << v;
  return out.str();
}

}  // namespace

double median(std::vector<double> v) {
  v = finite(v);
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double mean(const std::vector<double>& v) {
  const std::vector<double> f = finite(v);
  if (f.empty()) return kNaN;
  return std::accumulate(f.begin(), f.end(), 0.0) / f.size();
}

double min_of(const std::vector<double>& v) {
  const std::vector<double> f = finite(v);
  return f.empty() ? kNaN : *std::min_element(f.begin(), f.end());
}

double max_of(const std::vector<double>& v) {
  const std::vector<double> f = finite(v);
  return f.empty() ? kNaN : *std::max_element(f.begin(), f.end());
}

std::pair<double, double> wilson(long k, long n) {
  if (n <= 0) return {kNaN, kNaN};
  const double z = 1.959963984540054;
  const double p = static_cast<double>(k) / n;
  const double d = 1.0 + z * z / n;
  const double c = (p + z * z / (2.0 * n)) / d;
  const double h = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / d;
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

GroupSummary group_summary(const std::vector<const RunRecord*>& runs) {
  std::vector<double> cost, gap, wall, total, evals;
  long optimal = 0;
  GroupSummary g;
  for (const RunRecord* r : runs) {
    if (r->solved()) ++g.solved;
    if (r->optimal) ++optimal;
    cost.push_back(r->cost());
    gap.push_back(r->gap_pct);
    wall.push_back(r->wall_s());
    total.push_back(r->total_s());
    evals.push_back(static_cast<double>(r->result.evaluations));
  }
  g.runs = static_cast<long>(runs.size());
  g.best = min_of(cost);
  g.mean = mean(cost);
  g.median = median(cost);
  g.worst = max_of(cost);
  g.gap_best_pct = min_of(gap);
  g.gap_mean_pct = mean(gap);
  g.gap_median_pct = median(gap);
  g.gap_worst_pct = max_of(gap);
  if (!finite(gap).empty()) {
    g.optimal_runs = optimal;
    const auto [lo, hi] = wilson(optimal, g.runs);
    g.p_optimal = static_cast<double>(optimal) / g.runs;
    g.p_optimal_low = lo;
    g.p_optimal_high = hi;
  }
  g.median_s = median(wall);
  g.mean_s = mean(wall);
  g.min_s = min_of(wall);
  g.max_s = max_of(wall);
  g.median_total_s = median(total);
  g.median_evaluations = median(evals);
  if (!runs.empty()) {
    g.config = runs.front()->config;
    g.options_used = runs.front()->result.options;
    g.lattice_s = runs.front()->lattice_s;
  }
  return g;
}

json to_json(const GroupSummary& g) {
  json j = {{"runs", g.runs},
            {"solved", g.solved},
            {"best", finite_or_null(g.best)},
            {"mean", finite_or_null(g.mean)},
            {"median", finite_or_null(g.median)},
            {"worst", finite_or_null(g.worst)},
            {"gap_best_pct", finite_or_null(g.gap_best_pct)},
            {"gap_mean_pct", finite_or_null(g.gap_mean_pct)},
            {"gap_median_pct", finite_or_null(g.gap_median_pct)},
            {"gap_worst_pct", finite_or_null(g.gap_worst_pct)},
            {"optimal_runs", g.optimal_runs ? json(*g.optimal_runs) : json(nullptr)},
            {"p_optimal", finite_or_null(g.p_optimal)},
            {"p_optimal_low", finite_or_null(g.p_optimal_low)},
            {"p_optimal_high", finite_or_null(g.p_optimal_high)},
            {"median_s", finite_or_null(g.median_s)},
            {"mean_s", finite_or_null(g.mean_s)},
            {"min_s", finite_or_null(g.min_s)},
            {"max_s", finite_or_null(g.max_s)},
            {"median_total_s", finite_or_null(g.median_total_s)},
            {"median_evaluations", finite_or_null(g.median_evaluations)}};
  if (g.config) {
    j["planner"] = g.config->planner;
    j["label"] = g.config->label;
    j["options"] = g.config->options;
    j["options_used"] = g.options_used;
    j["lattice_s"] = g.lattice_s;
  }
  return j;
}

std::vector<const RunRecord*> RunTable::select(const std::string& experiment,
                                               const std::string& variant,
                                               const RunConfig& config) const {
  std::vector<const RunRecord*> out;
  for (const RunRecord& r : records_) {
    if (r.experiment == experiment && r.variant == variant && r.config.planner == config.planner &&
        r.config.options == config.options) {
      out.push_back(&r);
    }
  }
  return out;
}

double RunTable::dp_optimum(const std::string& experiment, const std::string& variant) const {
  double best = kNaN;
  for (const RunRecord& r : records_) {
    if (r.experiment == experiment && r.variant == variant && r.config.planner == "dp" &&
        r.solved()) {
      best = std::isfinite(best) ? std::min(best, r.cost()) : r.cost();
    }
  }
  return best;
}

void RunTable::assign_gaps(const std::string& experiment) {
  std::map<std::string, double> opt;
  for (RunRecord& r : records_) {
    if (r.experiment != experiment) continue;
    if (!opt.count(r.variant)) opt[r.variant] = dp_optimum(experiment, r.variant);
    const double o = opt[r.variant];
    if (std::isfinite(o) && r.solved()) {
      r.gap_pct = 100.0 * (r.cost() - o) / o;
      // Same lattice, same cost tables: the optimum is reached exactly, up to the order of a
      // floating-point sum.
      r.optimal = r.cost() <= o + 1e-9 * std::max(1.0, std::abs(o));
    }
  }
}

std::string RunTable::csv_text() const {
  std::ostringstream csv;
  csv << "experiment,scenario,variant,n,planner,options,run,seed,status,cost,gap_pct,optimal,"
         "evaluations,lattice_s,wall_s,total_s\n";
  for (const RunRecord& r : records_) {
    csv << csv_field(r.experiment) << ',' << csv_field(r.scenario) << ',' << csv_field(r.variant)
        << ',' << r.n << ',' << csv_field(r.config.planner) << ','
        << csv_field(r.config.options.dump()) << ',' << r.run << ',' << r.seed << ','
        << to_string(r.result.status) << ',' << csv_number(r.cost()) << ',' << csv_number(r.gap_pct)
        << ',' << (std::isfinite(r.gap_pct) ? (r.optimal ? "1" : "0") : "") << ','
        << r.result.evaluations << ',' << csv_number(r.lattice_s) << ',' << csv_number(r.wall_s())
        << ',' << csv_number(r.total_s()) << '\n';
  }
  return csv.str();
}

}  // namespace uavplan::detail
