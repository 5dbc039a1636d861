// Batch planning (experiment/batch.hpp): reading the job list, planning one job the way `uavplan
// plan` does (same scenario loading, planner, problem options and result file), the resume rule
// (a job is done when its result file exists) and the summary in list order.
#include "uavplan/experiment/batch.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxIdChars = 100;

bool id_is_safe(const std::string& id) {
  if (id.empty() || id.size() > kMaxIdChars || id == "." || id == "..") return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
  });
}

// One JSON-lines line: its object, or the reason it is not one (the job then fails when run).
BatchJob parse_line(const std::string& line, std::size_t index, std::size_t line_no) {
  BatchJob job;
  job.index = index;
  job.id = "line-" + std::to_string(line_no);
  try {
    job.spec = read_json(line, "JOBS line " + std::to_string(line_no));
    if (!job.spec.is_object()) {
      job.error = "JOBS line " + std::to_string(line_no) + ": " + printable(line, 60) +
                  ": a job must be a JSON object";
    } else if (job.spec.contains("id")) {
      const json& id = job.spec["id"];
      if (!id.is_string() || !id_is_safe(id.get<std::string>())) {
        throw InputError("JOBS line " + std::to_string(line_no) + ": id", printable(id.dump(), 60),
                         "must be a string of 1 to 100 letters, digits, '.', '_' or '-' (it "
                         "names the job's result file)");
      }
      job.id = id.get<std::string>();
    }
  } catch (const InputError& e) {
    if (job.spec.is_object() && job.spec.contains("id")) throw;  // ids are checked up front
    job.error = e.what();
  }
  return job;
}

std::vector<BatchJob> read_lines(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("JOBS", path, "cannot be read");
  std::vector<BatchJob> jobs;
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    jobs.push_back(parse_line(line, jobs.size(), line_no));
  }
  return jobs;
}

// A folder: each *.json file is a scenario, planned with the defaults of `plan`.
std::vector<BatchJob> read_folder(const std::string& path) {
  std::vector<fs::path> files;
  for (const fs::directory_entry& e : fs::directory_iterator(path)) {
    if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<BatchJob> jobs;
  for (const fs::path& f : files) {
    BatchJob job;
    job.index = jobs.size();
    job.id = f.stem().string();
    if (!id_is_safe(job.id)) {
      throw InputError("JOBS", f.string(),
                       "a scenario file's name (its job id) must be letters, digits, '.', '_' "
                       "or '-'");
    }
    job.spec = {{"scenario", f.filename().string()}};
    jobs.push_back(std::move(job));
  }
  return jobs;
}

const json* member(const json& spec, const char* key) {
  const auto it = spec.find(key);
  return it == spec.end() ? nullptr : &*it;
}

// The keys a job may have, each with its type rule; anything else is refused by name.
void check_job_keys(const BatchJob& job) {
  static const std::set<std::string> known = {
      "id",     "scenario", "preset",          "n",           "algo", "seed", "options",
      "refine", "no_prune", "certified_edges", "time_limit_s"};
  for (const auto& [key, value] : job.spec.items()) {
    if (!known.count(key)) {
      throw InputError("job " + job.id + ": " + key, printable(value.dump(), 60),
                       "unknown key; known: id, scenario, preset, n, algo, seed, options, refine, "
                       "no_prune, certified_edges, time_limit_s");
    }
  }
}

template <class T>
T job_value(const BatchJob& job, const char* key, T fallback, const char* rule) {
  const json* v = member(job.spec, key);
  if (v == nullptr) return fallback;
  try {
    if constexpr (std::is_same_v<T, std::uint64_t>) {
      if (!v->is_number_unsigned()) throw std::runtime_error(rule);
    }
    return v->get<T>();
  } catch (const std::exception&) {
    throw InputError("job " + job.id + ": " + key, printable(v->dump(), 60), rule);
  }
}

Scenario job_scenario(const BatchJob& job, const BatchJobList& list) {
  Scenario s;
  const json* file = member(job.spec, "scenario");
  if (file != nullptr && file->is_string()) {
    fs::path p = file->get<std::string>();
    if (p.is_relative()) p = fs::path(list.base_dir) / p;
    s = load_scenario_file(p.string());
  } else if (file != nullptr && file->is_object()) {
    s = scenario_from_json(*file, list.base_dir);
  } else if (file != nullptr) {
    throw InputError("job " + job.id + ": scenario", printable(file->dump(), 60),
                     "must be a scenario file's path or a scenario object");
  } else {
    s = scenario_preset(job_value<std::string>(job, "preset", "paper", "must be a preset's name"));
  }
  if (member(job.spec, "n") != nullptr) {
    s.lattice.n = job_value<int>(job, "n", 0, "must be an integer >= 3");
    if (*s.lattice.n < 3) {
      throw InputError("job " + job.id + ": n", std::to_string(*s.lattice.n), "must be >= 3");
    }
    s.validate();
  }
  return s;
}

// The job as `uavplan plan --scenario ... --algo ... --seed ... --out FILE` would write FILE.
json plan_job(const BatchJob& job, const BatchJobList& list, const BatchOptions& options,
              int& exit_code) {
  if (!job.error.empty()) throw InputError("job " + job.id, "", job.error);
  check_job_keys(job);
  const Scenario scenario = job_scenario(job, list);
  const std::string algo = job_value<std::string>(job, "algo", "astar", "must be a planner name");
  const json planner_options = job_value<json>(job, "options", json::object(), "an object");
  if (!planner_options.is_object()) {
    throw InputError("job " + job.id + ": options", printable(planner_options.dump(), 60),
                     "must be an object of planner options (as --opt KEY=VALUE)");
  }
  const std::unique_ptr<Planner> planner = make_planner(algo, planner_options);
  const bool refine_it = job_value<bool>(job, "refine", false, "must be true or false");
  RefineOptions refine_options;
  refine_options.validate();
  ProblemOptions po;
  po.threads = options.threads;
  po.certified_edges = job_value<bool>(job, "certified_edges", false, "must be true or false");
  po.prune_unreachable = !job_value<bool>(job, "no_prune", false, "must be true or false");
  po.lattice_tables = planner->needs_lattice_tables();
  po.max_memory_bytes = options.max_memory_bytes;
  const Problem problem = Problem::build(scenario, po);

  PlanRequest request;
  request.seed = job_value<std::uint64_t>(job, "seed", 1, "must be an integer in [0, 2^64 - 1]");
  request.threads = options.threads;
  request.time_limit_s =
      job_value<double>(job, "time_limit_s", std::numeric_limits<double>::infinity(),
                        "must be a number of seconds > 0");
  if (!(request.time_limit_s > 0.0)) {
    throw InputError("job " + job.id + ": time_limit_s", format_number(request.time_limit_s),
                     "must be > 0 seconds");
  }
  request.max_memory_bytes = options.max_memory_bytes;
  const PlanResult result = planner->plan(problem, request);
  std::optional<RefineResult> refined;
  if (refine_it && !result.nodes.empty()) refined = refine(problem, result.nodes, refine_options);
  exit_code =
      static_cast<int>(result.status == PlanStatus::solved ? ExitCode::ok : ExitCode::no_solution);
  return result_to_json(problem, result, refined ? &*refined : nullptr);
}

// The summary row of a result (or failure) file's content.
json row_of(const BatchJob& job, const json& file, int& exit_code) {
  json row = {{"id", job.id}, {"file", "jobs/" + job.id + ".json"}};
  if (file.value("batch_status", "") == "failed") {
    exit_code = file.value("exit_code", static_cast<int>(ExitCode::internal));
    row["status"] = "failed";
    row["exit_code"] = exit_code;
    row["error"] = file.value("error", "");
    return row;
  }
  const std::string status = file.value("status", "");
  exit_code = static_cast<int>(status == "solved" ? ExitCode::ok : ExitCode::no_solution);
  row["status"] = status;
  row["exit_code"] = exit_code;
  row["cost"] = file.contains("cost") ? file["cost"] : json(nullptr);
  row["feasible"] =
      file.contains("evaluation") ? file["evaluation"].value("feasible", false) : false;
  if (file.contains("wall_seconds")) row["wall_seconds"] = file["wall_seconds"];
  return row;
}

std::string file_text(const json& j) {
  // As write_json_file writes a result, so that a job's file equals `plan --out`'s.
  return j.dump(2, ' ', false, json::error_handler_t::replace) + '\n';
}

}  // namespace

std::optional<json> read_finished_file(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  std::ifstream in(path, std::ios::binary);
  json j = json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::nullopt;
  return j;
}

BatchJobList read_batch_jobs(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError("JOBS", path, "does not exist");
  BatchJobList list;
  list.source = path;
  const bool folder = fs::is_directory(path, ec);
  list.base_dir = folder ? path : fs::absolute(path).parent_path().string();
  list.jobs = folder ? read_folder(path) : read_lines(path);
  if (list.jobs.empty()) {
    throw InputError("JOBS", path,
                     folder ? "the folder holds no *.json scenario file" : "holds no job line");
  }
  std::set<std::string> ids;
  for (const BatchJob& j : list.jobs) {
    if (!ids.insert(j.id).second) {
      throw InputError("JOBS", path,
                       "job id \"" + j.id +
                           "\" is given twice (ids name the result "
                           "files)");
    }
  }
  return list;
}

std::string batch_result_path(const BatchOptions& options, const BatchJob& job) {
  return (fs::path(options.out_dir) / "jobs" / (job.id + ".json")).string();
}

BatchOutcome run_batch_job(const BatchJob& job, const BatchJobList& list,
                           const BatchOptions& options) {
  BatchOutcome out;
  out.index = job.index;
  out.id = job.id;
  const std::string path = batch_result_path(options, job);
  if (const std::optional<json> done = read_finished_file(path)) {
    const bool failed = done->value("batch_status", "") == "failed";
    if (!failed || !options.retry_failed) {
      out.skipped = true;
      out.row = row_of(job, *done, out.exit_code);
      return out;
    }
  }
  json file;
  try {
    int code = 0;
    file = plan_job(job, list, options, code);
  } catch (...) {
    const ErrorExit e = exit_for(std::current_exception());
    file = {{"id", job.id},
            {"batch_status", "failed"},
            {"exit_code", static_cast<int>(e.code)},
            {"error", e.message},
            {"job", job.spec}};
  }
  if (!options.timings) strip_timings(file);
  write_file_atomic(path, file_text(file));
  out.row = row_of(job, file, out.exit_code);
  return out;
}

void prepare_batch_dir(const BatchOptions& options) {
  check_output_dir(options.out_dir, "--out");
  check_output_dir((fs::path(options.out_dir) / "jobs").string(), "--out");
}

json batch_summary(const BatchJobList& list, std::vector<BatchOutcome> outcomes) {
  std::sort(outcomes.begin(), outcomes.end(),
            [](const BatchOutcome& a, const BatchOutcome& b) { return a.index < b.index; });
  json rows = json::array();
  long solved = 0, not_solved = 0, failed = 0;
  int worst = 0;
  for (const BatchOutcome& o : outcomes) {
    rows.push_back(o.row);
    const std::string status = o.row.value("status", "");
    (status == "failed" ? failed : status == "solved" ? solved : not_solved) += 1;
    worst = std::max(worst, o.exit_code);
  }
  return {{"jobs", list.jobs.size()}, {"solved", solved},   {"not_solved", not_solved},
          {"failed", failed},         {"exit_code", worst}, {"results", rows}};
}

void write_batch_summary(const BatchOptions& options, const json& summary) {
  write_file_atomic((fs::path(options.out_dir) / "summary.json").string(), file_text(summary));
}

std::string outcomes_to_text(const std::vector<BatchOutcome>& outcomes) {
  json a = json::array();
  for (const BatchOutcome& o : outcomes) {
    a.push_back({{"index", o.index},
                 {"id", o.id},
                 {"exit_code", o.exit_code},
                 {"skipped", o.skipped},
                 {"row", o.row}});
  }
  return a.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::vector<BatchOutcome> outcomes_from_text(const std::string& text) {
  std::vector<BatchOutcome> out;
  for (const json& o : json::parse(text)) {
    BatchOutcome b;
    b.index = o.at("index").get<std::size_t>();
    b.id = o.at("id").get<std::string>();
    b.exit_code = o.at("exit_code").get<int>();
    b.skipped = o.at("skipped").get<bool>();
    b.row = o.at("row");
    out.push_back(std::move(b));
  }
  return out;
}

void strip_timings(json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (it.key().ends_with("_seconds")) {
        it = j.erase(it);
      } else {
        strip_timings(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (json& v : j) strip_timings(v);
  }
}

}  // namespace uavplan
