// An experiment's runs between processes and across restarts: a RunRecord as JSON and back, the
// key that names a run for --resume and the file it is kept in, and the zeroing of its measured
// times (--no-timings). The JSON carries what the planner returned except the evaluator's
// verdict, which the receiving side recomputes from the trajectory on the same problem (every
// rank builds the same problems): the evaluation is a pure function of the two, and most of its
// fields (infinities, NaN, samples) have no faithful JSON form.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/runner.hpp"

namespace uavplan::detail {

nlohmann::json record_to_json(const RunRecord& record);
// `problem` is the one the run was planned on (the job's).
RunRecord record_from_json(const nlohmann::json& j, const Problem& problem);

// What makes a run the same run: experiment, scenario (a hash of its JSON), variant, n,
// planner, options, run index, seed and timing mode.
nlohmann::json run_key(const ExperimentOptions& options, const std::string& experiment,
                       const RunJob& job, std::uint64_t seed);
// DIR/jobs/<experiment>-<hash of the key>.json.
std::string run_file(const std::string& out_dir, const std::string& experiment,
                     const nlohmann::json& key);

// --no-timings: planner and lattice times 0, every "*_seconds" key of the details removed.
void zero_timings(RunRecord& record);

}  // namespace uavplan::detail
