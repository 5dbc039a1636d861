// The experiment runner and the files it writes. Runs are executed one at a time, run-major
// (run 0 of every configuration, then run 1, ...), so that the time-left estimate sees every
// configuration early and slow drifts of a shared machine spread over all of them alike.
#include "experiment/context.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/core/version.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/planners/registry.hpp"

namespace uavplan {

namespace fs = std::filesystem;
using nlohmann::json;

// ------------------------------------------------------------------------------------------
// Options

void ExperimentOptions::validate() const {
  scenario.validate();
  if (runs < 0) throw InputError("--runs", std::to_string(runs), "must be >= 1");
  if (threads < 1) throw InputError("--threads", std::to_string(threads), "must be >= 1");
  if (out_dir.empty()) throw InputError("--out", "", "must name a directory");
  if (table2_n.empty()) throw InputError("--table2-n", "", "needs at least one n");
  for (int n : table2_n) {
    if (n < 3) throw InputError("--table2-n", std::to_string(n), "every n must be >= 3");
  }
  if (stages_q.empty()) throw InputError("--stages-q", "", "needs at least one q");
  for (int q : stages_q) {
    if (q < 1) throw InputError("--stages-q", std::to_string(q), "every q must be >= 1");
  }
  if (table4_q < 1) throw InputError("--table4-q", std::to_string(table4_q), "must be >= 1");
  if (threads > kMaxThreads) {
    throw InputError("--threads", std::to_string(threads),
                     "must be in [1, " + std::to_string(kMaxThreads) + "]");
  }
  if (!(dp_time_limit_s > 0.0) || !std::isfinite(dp_time_limit_s)) {
    throw InputError("--dp-time-limit", format_number(dp_time_limit_s), "must be > 0 seconds");
  }
  if (max_r < 1) throw InputError("--max-r", std::to_string(max_r), "must be >= 1");
  if (scaling_runs < 1) {
    throw InputError("--scaling-runs", std::to_string(scaling_runs), "must be >= 1");
  }
  if (!(max_lattice_mb > 0.0)) {
    throw InputError("--max-lattice-mb", format_number(max_lattice_mb), "must be > 0");
  }
}

const std::vector<std::string>& experiment_names() {
  static const std::vector<std::string> names = {"table2", "stages", "table4", "scaling", "all"};
  return names;
}

std::string machine_description() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  int cpus = 0;
  while (std::getline(in, line)) {
    if (line.rfind("processor", 0) == 0) ++cpus;
    if (model.empty() && line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) model = line.substr(colon + 2);
    }
  }
  if (model.empty()) return "unknown";
  return model + " (" + std::to_string(cpus) + " logical CPUs)";
}

namespace detail {

// ------------------------------------------------------------------------------------------
// Statistics and formatting

namespace {
std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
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

std::string fmt(double v, int digits) { return format_fixed(v, digits); }

std::string pct(double v, int digits) { return std::isfinite(v) ? fmt(v, digits) + " %" : "-"; }

std::string md_table(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string s = "|";
  for (const auto& h : header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s += " --- |";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : r) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json group_summary(const std::vector<const RunRecord*>& runs) {
  std::vector<double> cost, gap, wall, total, evals;
  long solved = 0, optimal = 0;
  for (const RunRecord* r : runs) {
    if (r->solved()) ++solved;
    if (r->optimal) ++optimal;
    cost.push_back(r->cost());
    gap.push_back(r->gap_pct);
    wall.push_back(r->wall_s());
    total.push_back(r->total_s());
    evals.push_back(static_cast<double>(r->result.evaluations));
  }
  const long n = static_cast<long>(runs.size());
  const bool have_gap = !finite(gap).empty();
  const auto [lo, hi] = wilson(optimal, n);
  json j = {
      {"runs", n},
      {"solved", solved},
      {"best", finite_or_null(min_of(cost))},
      {"mean", finite_or_null(mean(cost))},
      {"median", finite_or_null(median(cost))},
      {"worst", finite_or_null(max_of(cost))},
      {"gap_best_pct", finite_or_null(min_of(gap))},
      {"gap_mean_pct", finite_or_null(mean(gap))},
      {"gap_median_pct", finite_or_null(median(gap))},
      {"gap_worst_pct", finite_or_null(max_of(gap))},
      {"optimal_runs", have_gap ? json(optimal) : json(nullptr)},
      {"p_optimal", have_gap && n > 0 ? json(static_cast<double>(optimal) / n) : json(nullptr)},
      {"p_optimal_low", have_gap ? finite_or_null(lo) : json(nullptr)},
      {"p_optimal_high", have_gap ? finite_or_null(hi) : json(nullptr)},
      {"median_s", finite_or_null(median(wall))},
      {"mean_s", finite_or_null(mean(wall))},
      {"min_s", finite_or_null(min_of(wall))},
      {"max_s", finite_or_null(max_of(wall))},
      {"median_total_s", finite_or_null(median(total))},
      {"median_evaluations", finite_or_null(median(evals))}};
  if (!runs.empty()) {
    j["planner"] = runs.front()->config.planner;
    j["label"] = runs.front()->config.label;
    j["options"] = runs.front()->config.options;
    j["options_used"] = runs.front()->result.options;
    j["lattice_s"] = runs.front()->lattice_s;
  }
  return j;
}

// ------------------------------------------------------------------------------------------
// Context

Context::Context(const ExperimentOptions& options, std::vector<std::string> experiments)
    : options_(options), experiments_(std::move(experiments)), out_dir_(options.out_dir) {
  options_.validate();
  // Plotting is checked before any run so that a missing matplotlib fails in a second, not
  // after a quarter of an hour of experiments.
  if (options_.plots) plot_env_ = find_plot_environment(options_.plots_dir);
  check_output_dir(out_dir_, "--out");
  check_output_dir((fs::path(out_dir_) / "data").string(), "--out");
  check_output_dir((fs::path(out_dir_) / "figures").string(), "--out");
  // From here on the folder says what it holds: a summary.json of an earlier run beside the
  // runs of this one would be a lie, so it goes; report.md says the run is in progress until
  // finish() replaces it.
  std::error_code ec;
  fs::remove(fs::path(out_dir_) / "summary.json", ec);
  std::string names;
  for (const std::string& e : experiments_) names += (names.empty() ? "" : ", ") + e;
  write_file_atomic((fs::path(out_dir_) / "report.md").string(),
                    "# uavplan experiments: " + names +
                        " (in progress)\n\nThis run has not finished. If this is still the "
                        "report after the command has exited, the run was killed before it "
                        "could write its report (SIGKILL, a crash, a power loss): runs.csv "
                        "holds the runs completed up to at most 10 s before that.\n");
  checkpoint(true);
}

std::string Context::data_path(const std::string& file) const {
  return (fs::path(out_dir_) / "data" / file).string();
}

std::string Context::figure_base(const std::string& stem) const {
  return (fs::path(out_dir_) / "figures" / stem).string();
}

std::uint64_t Context::run_seed(int run) const {
  // The same seed for run i of every configuration: paired comparisons (common random numbers).
  return derive_seed(options_.seed, {static_cast<std::uint64_t>(run)});
}

std::unique_ptr<Problem> Context::build_problem(const Scenario& scenario, double held_bytes) const {
  ProblemOptions po;
  po.threads = options_.threads;
  const double limit = static_cast<double>(resolve_memory_limit(options_.max_memory_bytes));
  po.max_memory_bytes = static_cast<std::uint64_t>(std::max(1.0, limit - held_bytes));
  return std::make_unique<Problem>(Problem::build(scenario, po));
}

void Context::require_table4_q(const Problem& problem) const {
  if (options_.table4_q <= problem.n() - 1) return;
  throw InputError("--table4-q", std::to_string(options_.table4_q),
                   "must be in [1, n - 1 = " + std::to_string(problem.n() - 1) +
                       "] for this scenario (one lattice edge per stage at least)");
}

void Context::begin(const std::string& experiment, long total) {
  experiment_ = experiment;
  ++experiment_index_;
  total_ = total;
  done_ = 0;
  done_seconds_ = 0.0;
  begun_s_ = clock_.seconds();
  group_time_.clear();
  report_progress("starting");
}

std::string Context::group_key(const Job& job) {
  return job.variant + "|" + job.config.planner + "|" + job.config.options.dump();
}

double Context::estimate_left(const std::vector<Job>& jobs, std::size_t next) const {
  if (done_ == 0) return -1.0;
  const double overall = done_seconds_ / done_;
  double left = 0.0;
  for (std::size_t i = next; i < jobs.size(); ++i) {
    const auto it = group_time_.find(group_key(jobs[i]));
    left += it == group_time_.end() ? overall : it->second.first / it->second.second;
  }
  // Runs expected beyond this batch (scaling's later sizes) at the overall mean: a rough guess.
  const long beyond = total_ - done_ - static_cast<long>(jobs.size() - next);
  if (beyond > 0) left += beyond * overall;
  return left;
}

void Context::report_progress(const std::string& what) {
  if (!options_.progress) return;
  ExperimentProgress p;
  p.experiment = experiment_;
  p.experiment_index = experiment_index_;
  p.experiment_count = static_cast<int>(experiments_.size());
  p.done = done_;
  p.total = total_;
  p.elapsed_s = clock_.seconds();
  p.what = what;
  options_.progress(p);
}

std::vector<std::size_t> Context::run_jobs(const std::vector<Job>& jobs) {
  std::map<std::string, std::unique_ptr<Planner>> planners;
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (options_.interrupted) {
      if (const int sig = options_.interrupted(); sig != 0) throw Interrupted{sig};
    }
    const Job& job = jobs[i];
    const std::string key = job.config.planner + job.config.options.dump();
    auto it = planners.find(key);
    if (it == planners.end()) {
      it = planners.emplace(key, make_planner(job.config.planner, job.config.options)).first;
    }
    Stopwatch watch;
    PlanRequest request;
    request.seed = run_seed(job.run);
    request.threads = options_.threads;
    request.time_limit_s = job.time_limit_s;
    request.max_memory_bytes = options_.max_memory_bytes;
    RunRecord rec;
    rec.experiment = experiment_;
    rec.scenario = options_.scenario_label;
    rec.variant = job.variant;
    rec.n = job.problem->n();
    rec.config = job.config;
    rec.run = job.run;
    rec.seed = request.seed;
    rec.lattice_s = job.problem->lattice_build_seconds();
    rec.result = it->second->plan(*job.problem, request);
    records_.push_back(std::move(rec));
    out.push_back(records_.size() - 1);

    const double took = watch.seconds();
    checkpoint(false);
    ++done_;
    done_seconds_ += took;
    auto& g = group_time_[group_key(job)];
    g.first += took;
    g.second += 1;
    if (options_.progress) {
      ExperimentProgress p;
      p.experiment = experiment_;
      p.experiment_index = experiment_index_;
      p.experiment_count = static_cast<int>(experiments_.size());
      p.done = done_;
      p.total = std::max(total_, done_);
      p.elapsed_s = clock_.seconds();
      p.eta_s = estimate_left(jobs, i + 1);
      p.what = job.config.label + ", " + job.variant + ", run " + std::to_string(job.run + 1);
      options_.progress(p);
    }
  }
  return out;
}

double Context::dp_optimum(const std::string& variant) const {
  double best = kNaN;
  for (const RunRecord& r : records_) {
    if (r.experiment == experiment_ && r.variant == variant && r.config.planner == "dp" &&
        r.solved()) {
      best = std::isfinite(best) ? std::min(best, r.cost()) : r.cost();
    }
  }
  return best;
}

void Context::assign_gaps() {
  std::map<std::string, double> opt;
  for (RunRecord& r : records_) {
    if (r.experiment != experiment_) continue;
    if (!opt.count(r.variant)) opt[r.variant] = dp_optimum(r.variant);
    const double o = opt[r.variant];
    if (std::isfinite(o) && r.solved()) {
      r.gap_pct = 100.0 * (r.cost() - o) / o;
      // Same lattice, same cost tables: the optimum is reached exactly, up to the order of a
      // floating-point sum.
      r.optimal = r.cost() <= o + 1e-9 * std::max(1.0, std::abs(o));
    }
  }
}

std::vector<const RunRecord*> Context::select(const std::string& variant,
                                              const Config& config) const {
  std::vector<const RunRecord*> out;
  for (const RunRecord& r : records_) {
    if (r.experiment == experiment_ && r.variant == variant && r.config.planner == config.planner &&
        r.config.options == config.options) {
      out.push_back(&r);
    }
  }
  return out;
}

void Context::plot(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& figures) {
  if (!plot_env_) return;
  report_progress("drawing " + script);
  // A failed figure must not cost the runs already made: note it, keep going, report it.
  try {
    run_plot_script(*plot_env_, script, args);
  } catch (const ToolError& e) {
    warnings_.push_back(e.what());
    return;
  }
  for (const std::string& f : figures) add_figures({f + ".png", f + ".svg"});
}

void Context::add_figures(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) figures_.push_back(p);
}

std::string Context::figure_md(const std::string& base, const std::string& caption) const {
  if (!plot_env_) return "*(figure " + caption + " not drawn: run without --no-plots)*\n";
  const std::string rel = fs::relative(base + ".png", out_dir_).string();
  const std::string rel_svg = fs::relative(base + ".svg", out_dir_).string();
  return "![" + caption + "](" + rel + ")\n\n*" + caption + "* ([SVG](" + rel_svg + "))\n";
}

namespace {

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

std::string Context::runs_csv_text() const {
  std::ostringstream csv;
  {
    csv << "experiment,scenario,variant,n,planner,options,run,seed,status,cost,gap_pct,optimal,"
           "evaluations,lattice_s,wall_s,total_s\n";
    for (const RunRecord& r : records_) {
      csv << csv_field(r.experiment) << ',' << csv_field(r.scenario) << ',' << csv_field(r.variant)
          << ',' << r.n << ',' << csv_field(r.config.planner) << ','
          << csv_field(r.config.options.dump()) << ',' << r.run << ',' << r.seed << ','
          << to_string(r.result.status) << ',' << csv_number(r.cost()) << ','
          << csv_number(r.gap_pct) << ','
          << (std::isfinite(r.gap_pct) ? (r.optimal ? "1" : "0") : "") << ','
          << r.result.evaluations << ',' << csv_number(r.lattice_s) << ',' << csv_number(r.wall_s())
          << ',' << csv_number(r.total_s()) << '\n';
    }
  }
  return csv.str();
}

void Context::checkpoint(bool force) {
  const double now = clock_.seconds();
  // The first run is written at once, so that even a run killed early shows it began.
  if (!force && records_.size() != 1 && now - last_checkpoint_s_ < 10.0) return;
  last_checkpoint_s_ = now;
  write_file_atomic((fs::path(out_dir_) / "runs.csv").string(), runs_csv_text());
}

void Context::mark_interrupted(int signal_number, const std::string& experiment) {
  interrupted_by_ = signal_number;
  warnings_.push_back("interrupted by signal " + std::to_string(signal_number) +
                      (experiment.empty() ? "" : " during experiment `" + experiment + "`") +
                      " after " + std::to_string(records_.size()) +
                      " runs. runs.csv holds every run completed before it; the sections below "
                      "are those of the experiments that finished.");
}

ExperimentOutput Context::finish() {
  ExperimentOutput out;
  out.runs_csv = (fs::path(out_dir_) / "runs.csv").string();
  out.summary_json = (fs::path(out_dir_) / "summary.json").string();
  out.report_md = (fs::path(out_dir_) / "report.md").string();
  write_file_atomic(out.runs_csv, runs_csv_text());

  out.wall_seconds = clock_.seconds();
  json summary = {
      {"uavplan_version", uavplan_version()},
      {"machine", machine_description()},
      {"scenario", options_.scenario_label},
      {"scenario_json", scenario_to_json(options_.scenario)},
      {"seed", options_.seed},
      {"threads", options_.threads},
      {"runs_option", options_.runs},
      {"interrupted_by_signal", interrupted_by_ != 0 ? json(interrupted_by_) : json(nullptr)},
      {"experiments", summary_},
      {"wall_seconds", out.wall_seconds}};
  write_json_file(out.summary_json, summary);
  out.summary = summary;

  std::ostringstream md;
  std::string names;
  for (const std::string& e : experiments_) names += (names.empty() ? "" : ", ") + e;
  md << "# uavplan experiments: " << names << (interrupted_by_ != 0 ? " (INTERRUPTED)" : "")
     << "\n\n"
     << "Reproduction of section V of \"3D Trajectory Planning of UAV Based on DPGA\" with "
        "uavplan "
     << uavplan_version() << ".\n\n"
     << "* Our machine: " << machine_description() << "; " << options_.threads
     << (options_.threads == 1 ? " thread" : " threads") << " per run, runs one at a time.\n"
     << "* Paper's machine: " << PaperNumbers::machine << ".\n"
     << "* Scenario: " << options_.scenario_label << " (" << options_.scenario.name
     << "); base seed " << options_.seed
     << "; run i of every configuration uses the seed derive_seed(base, {i}).\n"
     << "* Wall time of this report: " << fmt(out.wall_seconds, 1) << " s (measured).\n\n"
     << "**What can be compared.** The paper's values (37.51, 39.89, 37.64, ...) come from a "
        "normalisation of eq. 4 it does not give (spec section 3); our costs are the spec's eq. 4 "
        "in km. Absolute values and absolute times (other machine, other code) cannot be "
        "compared; gaps to the optimum in percent, probabilities of reaching it, and time "
        "ratios can, and the tables set those side by side.\n\n"
     << "**Time accounting.** DP, GA and DPGA all read the same precomputed lattice tables "
        "(edges, costs, turn verdicts). `search` times are the planner alone; `incl. lattice` "
        "adds the one lattice build of that problem to every planner alike, which is what a "
        "user running one planner once pays.\n\n";
  for (const std::string& w : warnings_) md << "**Warning:** " << w << "\n\n";
  for (const std::string& s : sections_) md << s << "\n";
  md << "## Files\n\n"
     << "* `runs.csv`: one row per run: experiment, scenario, variant (which problem), n, "
        "planner, options (JSON as passed), run, seed, status, cost (eq. 4, empty when not "
        "solved), gap_pct (to the DP optimum of the same problem), optimal (1/0), evaluations, "
        "lattice_s (build of the shared lattice), wall_s (planner), total_s (sum).\n"
     << "* `summary.json`: every table of this report as data.\n"
     << "* `data/`: the inputs of the figures (terrain grids, trajectories with the terrain "
        "sampled under them, result JSON of the plotted runs).\n"
     << "* `figures/`: PNG and SVG, drawn by `scripts/plots/*.py` (matplotlib).\n";
  write_file_atomic(out.report_md, md.str());
  out.figures = figures_;
  out.warnings = warnings_;
  out.interrupted_by = interrupted_by_;
  return out;
}

}  // namespace detail

// ------------------------------------------------------------------------------------------
// Entry points

namespace {

ExperimentOutput run_list(const ExperimentOptions& options, const std::vector<std::string>& list) {
  detail::Context ctx(options, list);
  std::string current;
  try {
    for (const std::string& e : list) {
      current = e;
      if (e == "table2") detail::table2(ctx);
      if (e == "stages") detail::stages(ctx);
      if (e == "table4") detail::table4(ctx);
      if (e == "scaling") detail::scaling(ctx);
    }
  } catch (const detail::Interrupted& stop) {
    // Not an error: the user asked to stop. What was measured is written, marked as such.
    ctx.mark_interrupted(stop.signal_number, current);
    return ctx.finish();
  } catch (const std::exception& error) {
    // Keep what was measured: write the runs so far (and the sections of the experiments that
    // finished), then let the error reach the caller as before.
    ctx.add_warning("experiment `" + current + "` stopped by an error: " + error.what() +
                    ". runs.csv holds every run completed before it; the sections below are "
                    "those of the experiments that finished.");
    try {
      ctx.finish();
    } catch (const std::exception&) {
      // The original error is the one to report.
    }
    throw;
  }
  return ctx.finish();
}

}  // namespace

ExperimentOutput run_table2(const ExperimentOptions& o) { return run_list(o, {"table2"}); }
ExperimentOutput run_stages(const ExperimentOptions& o) { return run_list(o, {"stages"}); }
ExperimentOutput run_table4(const ExperimentOptions& o) { return run_list(o, {"table4"}); }
ExperimentOutput run_scaling(const ExperimentOptions& o) { return run_list(o, {"scaling"}); }
ExperimentOutput run_all(const ExperimentOptions& o) {
  return run_list(o, {"table2", "stages", "table4", "scaling"});
}

ExperimentOutput run_experiment(const std::string& name, const ExperimentOptions& options) {
  if (name == "all") return run_all(options);
  for (const std::string& n : experiment_names()) {
    if (n == name) return run_list(options, {name});
  }
  throw InputError("NAME", name, "unknown experiment; known: table2, stages, table4, scaling, all");
}

}  // namespace uavplan
