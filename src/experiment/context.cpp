// The experiment context: options, the output folder, the runs in order with their progress,
// and the entry points. Runs are executed one at a time, run-major (run 0 of every
// configuration, then run 1, ...), so that the time-left estimate sees every configuration early
// and slow drifts of a shared machine spread over all of them alike. Across ranks
// (ExperimentRanks) each rank runs its share of every group of runs and the records are
// exchanged at the group's end, so every rank's table is the same; rank 0 alone writes. The
// records go to the run table (run_table.cpp), the written side to the report (report.cpp).
#include "experiment/context.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <optional>

#include "experiment/run_store.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/core/version.hpp"
#include "uavplan/experiment/batch.hpp"
#include "uavplan/experiment/ompl_log.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_json.hpp"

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
  (void)figure_formats(figure_format);  // InputError for a format that is not png, svg or pdf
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
// Context

namespace {

// Validated first, then plotting: a missing matplotlib fails in a second, not after a quarter
// of an hour of experiments.
std::optional<PlotEnvironment> plot_environment(const ExperimentOptions& options) {
  options.validate();
  // Only rank 0 draws (and writes); the other ranks need no matplotlib.
  if (!options.plots || options.ranks.rank != 0) return std::nullopt;
  PlotEnvironment env = find_plot_environment(options.plots_dir);
  env.formats = figure_formats(options.figure_format);
  return env;
}

}  // namespace

Context::Context(const ExperimentOptions& options, std::vector<std::string> experiments)
    : options_(options),
      experiments_(std::move(experiments)),
      out_dir_(options.out_dir),
      runner_(options.threads, options.max_memory_bytes),
      report_(options.out_dir, plot_environment(options)) {
  check_output_dir(out_dir_, "--out");
  check_output_dir((fs::path(out_dir_) / "data").string(), "--out");
  check_output_dir((fs::path(out_dir_) / "figures").string(), "--out");
  if (options.resume) check_output_dir((fs::path(out_dir_) / "jobs").string(), "--out");
  if (!writer()) return;
  // From here on the folder says what it holds: a summary.json of an earlier run beside the
  // runs of this one would be a lie, so it goes; report.md says the run is in progress until
  // finish() replaces it.
  std::error_code ec;
  fs::remove(fs::path(out_dir_) / "summary.json", ec);
  for (fs::directory_iterator it(fs::path(out_dir_) / "data", ec), end; !ec && it != end;
       it.increment(ec)) {
    if (it->is_regular_file(ec)) earlier_data_.insert(it->path().filename().string());
  }
  std::string names;
  for (const std::string& e : experiments_) names += (names.empty() ? "" : ", ") + e;
  std::string earlier;
  if (!earlier_data_.empty()) {
    earlier = "\nThe files " + earlier_data_list() +
              " in data/ are from an earlier run into this folder; this run replaces those it "
              "writes again.\n";
  }
  write_file_atomic((fs::path(out_dir_) / "report.md").string(),
                    "# uavplan experiments: " + names +
                        " (in progress)\n\nThis run has not finished. If this is still the "
                        "report after the command has exited, the run was killed before it "
                        "could write its report (SIGKILL, a crash, a power loss): runs.csv "
                        "holds the runs completed up to at most 10 s before that.\n" +
                        earlier);
  checkpoint(true);
}

std::string Context::earlier_data_list() const {
  std::string out;
  std::size_t shown = 0;
  for (const std::string& name : earlier_data_) {
    if (shown == 20) {
      out += " and " + std::to_string(earlier_data_.size() - shown) + " more";
      break;
    }
    out += (shown++ == 0 ? "" : ", ") + ("`" + name + "`");
  }
  return out;
}

std::string Context::data_path(const std::string& file) const {
  earlier_data_.erase(file);
  return (fs::path(out_dir_) / "data" / file).string();
}

std::string Context::figure_base(const std::string& stem) const {
  return (fs::path(out_dir_) / "figures" / stem).string();
}

std::uint64_t Context::run_seed(int run) const {
  // The same seed for run i of every configuration: paired comparisons (common random numbers).
  return derive_seed(options_.seed, {static_cast<std::uint64_t>(run)});
}

double Context::lattice_seconds(const Problem& problem) const {
  return options_.timings ? problem.lattice_build_seconds() : 0.0;
}

void Context::write_data(const std::string& path, const json& j) const {
  if (!writer()) return;
  if (options_.timings) return write_json_file(path, j);
  json copy = j;
  strip_timings(copy);
  write_json_file(path, copy);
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

std::string Context::group_key(const RunJob& job) {
  return job.variant + "|" + job.config.planner + "|" + job.config.options.dump();
}

double Context::estimate_left(const std::vector<RunJob>& jobs, std::size_t next) const {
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

ExperimentProgress Context::progress_now() const {
  ExperimentProgress p;
  p.experiment = experiment_;
  p.experiment_index = experiment_index_;
  p.experiment_count = static_cast<int>(experiments_.size());
  p.done = done_;
  p.total = total_;
  p.elapsed_s = clock_.seconds();
  return p;
}

void Context::report_progress(const std::string& what) {
  if (!options_.progress) return;
  ExperimentProgress p = progress_now();
  p.what = what;
  options_.progress(p);
}

RunOutcome Context::run_one(const RunJob& job, std::size_t index) {
  RunOutcome out;
  out.index = index;
  const std::uint64_t seed = run_seed(job.run);
  json key;
  std::string path;
  if (options_.resume) {
    key = run_key(options_, experiment_, job, seed);
    path = run_file(out_dir_, experiment_, key);
    const std::optional<json> done = read_finished_file(path);
    if (done && done->value("key", json()) == key && done->contains("record")) {
      try {
        out.record = record_from_json(done->at("record"), *job.problem);
        out.resumed = true;
        return out;
      } catch (const std::exception&) {
        // A record this program did not write (edited, another version): planned again.
      }
    }
  }
  try {
    RunRecord rec = runner_.run(job, seed);
    rec.experiment = experiment_;
    rec.scenario = options_.scenario_label;
    if (!options_.timings) zero_timings(rec);
    // A run's file that cannot be written is that run's failure, as a batch job's: every rank
    // still reaches the exchange.
    if (options_.resume) {
      write_file_atomic(path, json{{"key", key}, {"record", record_to_json(rec)}}.dump() + "\n");
    }
    out.record = std::move(rec);
  } catch (...) {
    const ErrorExit e = exit_for(std::current_exception());
    out.exit_code = static_cast<int>(e.code);
    const std::string message =
        e.message.rfind("error: ", 0) == 0 ? e.message.substr(7) : e.message;
    out.error = experiment_ + " " + job.config.label + ", " + job.variant + ", run " +
                std::to_string(job.run + 1) + " failed: " + message;
  }
  return out;
}

void Context::add_outcome(RunOutcome& o, std::vector<std::size_t>& indices, RunsFailed& failed) {
  if (!o.record) {
    failed.messages.push_back(o.error);
    failed.exit_code = std::max(failed.exit_code, o.exit_code);
    return;
  }
  (o.resumed ? runs_resumed_ : runs_planned_) += 1;
  table_.add(std::move(*o.record));
  indices.push_back(table_.size() - 1);
}

std::vector<RunOutcome> Context::exchange(std::vector<RunOutcome> mine,
                                          const std::vector<RunJob>& jobs, int& stop) {
  json sent = {{"stop", stop}, {"outcomes", json::array()}};
  for (const RunOutcome& o : mine) {
    sent["outcomes"].push_back({{"index", o.index},
                                {"resumed", o.resumed},
                                {"record", o.record ? record_to_json(*o.record) : json(nullptr)},
                                {"exit_code", o.exit_code},
                                {"error", o.error}});
  }
  const std::vector<std::string> texts =
      options_.ranks.all_gather(sent.dump(-1, ' ', false, json::error_handler_t::replace));
  for (std::size_t r = 0; r < texts.size(); ++r) {
    const json got = json::parse(texts[r]);
    if (stop == 0) stop = got.at("stop").get<int>();
    if (static_cast<int>(r) == options_.ranks.rank) continue;  // its own records, as planned
    for (const json& o : got.at("outcomes")) {
      RunOutcome b;
      b.index = o.at("index").get<std::size_t>();
      b.resumed = o.at("resumed").get<bool>();
      if (!o.at("record").is_null()) {
        b.record = record_from_json(o["record"], *jobs.at(b.index).problem);
      }
      b.exit_code = o.at("exit_code").get<int>();
      b.error = o.at("error").get<std::string>();
      mine.push_back(std::move(b));
    }
  }
  std::sort(mine.begin(), mine.end(),
            [](const RunOutcome& a, const RunOutcome& b) { return a.index < b.index; });
  return mine;
}

std::vector<std::size_t> Context::run_jobs(const std::vector<RunJob>& jobs) {
  const ExperimentRanks& rk = options_.ranks;
  const bool shared = rk.ranks > 1;
  std::vector<std::size_t> out;
  std::vector<RunOutcome> mine;
  RunsFailed failed;
  int stop = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (!batch_job_is_mine(i, rk.rank, rk.ranks)) continue;
    if (options_.interrupted && (stop = options_.interrupted()) != 0) break;
    const RunJob& job = jobs[i];
    Stopwatch watch;
    RunOutcome o = run_one(job, i);
    if (shared) {
      mine.push_back(std::move(o));
    } else {
      add_outcome(o, out, failed);
      checkpoint(false);
    }
    const double took = watch.seconds();
    ++done_;
    done_seconds_ += took;
    auto& g = group_time_[group_key(job)];
    g.first += took;
    g.second += 1;
    report_run(job, jobs, i + 1);
  }
  if (shared) {
    const std::size_t own = mine.size();
    for (RunOutcome& o : exchange(std::move(mine), jobs, stop)) add_outcome(o, out, failed);
    done_ += static_cast<long>(out.size() + failed.messages.size() - own);
    checkpoint(false);
  }
  if (!failed.messages.empty()) throw failed;
  if (stop != 0) throw Interrupted{stop};
  return out;
}

void Context::report_run(const RunJob& job, const std::vector<RunJob>& jobs, std::size_t next) {
  if (!options_.progress) return;
  ExperimentProgress p = progress_now();
  p.total = std::max(total_, done_);
  p.eta_s = estimate_left(jobs, next);
  p.what = job.config.label + ", " + job.variant + ", run " + std::to_string(job.run + 1);
  options_.progress(p);
}

void Context::plot(const std::string& script, const std::vector<std::string>& args,
                   const std::vector<std::string>& figures) {
  if (!report_.plotting()) return;
  report_progress("drawing " + script);
  report_.plot(script, args, figures);
}

void Context::checkpoint(bool force) {
  if (!writer()) return;
  const double now = clock_.seconds();
  // The first run is written at once, so that even a run killed early shows it began.
  if (!force && table_.size() != 1 && now - last_checkpoint_s_ < 10.0) return;
  last_checkpoint_s_ = now;
  write_file_atomic((fs::path(out_dir_) / "runs.csv").string(), table_.csv_text());
}

namespace {

std::string host_name() {
  char buf[256] = {};
  return gethostname(buf, sizeof buf - 1) == 0 && buf[0] != '\0' ? std::string(buf) : "unknown";
}

// The experiment's start in UTC, ISO 8601.
std::string start_date(double elapsed_s) {
  const std::time_t start = std::chrono::system_clock::to_time_t(
      std::chrono::system_clock::now() -
      std::chrono::duration_cast<std::chrono::system_clock::duration>(
          std::chrono::duration<double>(elapsed_s)));
  std::tm utc{};
  gmtime_r(&start, &utc);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buf;
}

}  // namespace

// One OMPL benchmark log per experiment (experiment/ompl_log.hpp), beside runs.csv.
void Context::write_ompl_logs() const {
  OmplLogHeader h;
  h.host = host_name();
  h.date = options_.timings ? start_date(clock_.seconds()) : "unrecorded";
  h.setup = {"uavplan " + std::string(uavplan_version()), "scenario " + options_.scenario_label,
             "threads " + std::to_string(options_.threads), "machine " + machine_description()};
  h.seed = options_.seed;
  h.time_limit_s = std::numeric_limits<double>::infinity();
  h.memory_limit_mb = static_cast<double>(resolve_memory_limit(options_.max_memory_bytes)) / 1e6;
  h.total_s = wall_seconds();
  for (const std::string& e : experiments_) {
    h.experiment = e;
    write_file_atomic((fs::path(out_dir_) / ("benchmark_" + e + ".log")).string(),
                      ompl_benchmark_log(h, table_.records()));
  }
}

ExperimentOutput Context::finish() {
  ExperimentOutput out;
  if (writer()) {
    if (!earlier_data_.empty()) {
      add_warning("data/ also holds " + earlier_data_list() +
                  ", from an earlier run into this folder: this run did not write them.");
    }
    write_file_atomic((fs::path(out_dir_) / "runs.csv").string(), table_.csv_text());
    write_ompl_logs();
    out = report_.write(options_, experiments_, wall_seconds());
  }
  out.runs_planned = runs_planned_;
  out.runs_resumed = runs_resumed_;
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
  } catch (const detail::RunsFailed& failed) {
    // Like a batch's failed job: the failure is reported with the run, the others' records are
    // kept; the experiment stops after the group (its tables would lack the failed runs).
    for (const std::string& m : failed.messages) ctx.add_warning("run " + m);
    ctx.add_warning("experiment `" + current +
                    "` stopped after the group of runs holding the "
                    "failed run; runs.csv holds every run completed, the sections below are "
                    "those of the experiments that finished.");
    ExperimentOutput out = ctx.finish();
    out.failed_runs = failed.messages;
    out.failed_exit_code = failed.exit_code;
    return out;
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
