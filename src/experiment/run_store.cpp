// Run records as JSON, run keys and run files (run_store.hpp). Doubles are written by
// nlohmann's shortest round-trip form and read back by strtod, so a finite value comes back
// bit for bit; NaN and the infinities, which JSON lacks, travel as the strings "nan", "inf" and
// "-inf".
#include "experiment/run_store.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "uavplan/experiment/batch.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/evaluator.hpp"

namespace uavplan::detail {

using nlohmann::json;

namespace {

json number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double number_of(const json& j) {
  if (j.is_number()) return j.get<double>();
  const std::string s = j.get<std::string>();
  if (s == "inf") return std::numeric_limits<double>::infinity();
  if (s == "-inf") return -std::numeric_limits<double>::infinity();
  return std::numeric_limits<double>::quiet_NaN();
}

PlanStatus status_of(const std::string& s) {
  for (PlanStatus p : {PlanStatus::solved, PlanStatus::infeasible, PlanStatus::budget_exhausted}) {
    if (s == to_string(p)) return p;
  }
  throw std::runtime_error("run record: unknown status \"" + s + "\"");
}

// FNV-1a, 64 bits: names a file after its key; the key itself is in the file and compared.
std::string hash_hex(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

json result_to_record_json(const PlanResult& r) {
  json nodes = json::array();
  for (const Vec3& p : r.nodes) nodes.push_back({number(p.x), number(p.y), number(p.z)});
  json history = json::array();
  for (double h : r.history) history.push_back(number(h));
  return {{"planner", r.planner},
          {"options", r.options},
          {"status", to_string(r.status)},
          {"message", r.message},
          {"nodes", nodes},
          {"seed", r.seed},
          {"evaluations", r.evaluations},
          {"wall_seconds", number(r.wall_seconds)},
          {"history", history},
          {"details", r.details}};
}

PlanResult result_from_record_json(const json& j, const Problem& problem) {
  PlanResult r;
  r.planner = j.at("planner").get<std::string>();
  r.options = j.at("options");
  r.status = status_of(j.at("status").get<std::string>());
  r.message = j.at("message").get<std::string>();
  for (const json& p : j.at("nodes")) {
    r.nodes.push_back({number_of(p.at(0)), number_of(p.at(1)), number_of(p.at(2))});
  }
  r.seed = j.at("seed").get<std::uint64_t>();
  r.evaluations = j.at("evaluations").get<long>();
  r.wall_seconds = number_of(j.at("wall_seconds"));
  for (const json& h : j.at("history")) r.history.push_back(number_of(h));
  r.details = j.at("details");
  // As Planner::plan's re-check (finalize_result) computed it: a pure function of the problem
  // and the trajectory, and the cost (PlanResult::cost()) is the evaluation's.
  if (!r.nodes.empty()) r.evaluation = evaluate(problem, r.nodes);
  return r;
}

}  // namespace

json record_to_json(const RunRecord& rec) {
  return {{"experiment", rec.experiment},
          {"scenario", rec.scenario},
          {"variant", rec.variant},
          {"n", rec.n},
          {"config",
           {{"planner", rec.config.planner},
            {"options", rec.config.options},
            {"label", rec.config.label}}},
          {"run", rec.run},
          {"seed", rec.seed},
          {"lattice_s", number(rec.lattice_s)},
          {"result", result_to_record_json(rec.result)}};
}

RunRecord record_from_json(const json& j, const Problem& problem) {
  RunRecord rec;
  rec.experiment = j.at("experiment").get<std::string>();
  rec.scenario = j.at("scenario").get<std::string>();
  rec.variant = j.at("variant").get<std::string>();
  rec.n = j.at("n").get<int>();
  const json& c = j.at("config");
  rec.config = {c.at("planner").get<std::string>(), c.at("options"),
                c.at("label").get<std::string>()};
  rec.run = j.at("run").get<int>();
  rec.seed = j.at("seed").get<std::uint64_t>();
  rec.lattice_s = number_of(j.at("lattice_s"));
  rec.result = result_from_record_json(j.at("result"), problem);
  return rec;
}

json run_key(const ExperimentOptions& options, const std::string& experiment, const RunJob& job,
             std::uint64_t seed) {
  return {{"experiment", experiment},
          {"scenario", hash_hex(scenario_to_json(options.scenario).dump())},
          {"variant", job.variant},
          {"n", job.problem->n()},
          {"planner", job.config.planner},
          {"options", job.config.options},
          {"run", job.run},
          {"seed", seed},
          {"timings", options.timings}};
}

std::string run_file(const std::string& out_dir, const std::string& experiment, const json& key) {
  return (std::filesystem::path(out_dir) / "jobs" /
          (experiment + "-" + hash_hex(key.dump()) + ".json"))
      .string();
}

void zero_timings(RunRecord& rec) {
  rec.result.wall_seconds = 0.0;
  rec.lattice_s = 0.0;
  strip_timings(rec.result.details);
}

}  // namespace uavplan::detail
