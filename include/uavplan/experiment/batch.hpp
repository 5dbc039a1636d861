// Batch planning: a list of jobs (a JSON-lines file, one job a line, or a folder of scenario
// files), each planned exactly as `uavplan plan` plans it, each result written atomically into
// DIR/jobs/<id>.json the moment it is known, and a summary of every job in list order. A job's
// output is complete only once renamed into place, so a resumed run skips exactly the jobs whose
// file exists; a job that fails (bad scenario, unknown planner, memory) is recorded with its id
// and reason and the others go on. Jobs are assigned to workers statically by index (job i to
// rank i mod ranks), so what a job computes never depends on how many processes share the list
// (docs/batch.md); the MPI program (apps/mpi_main.cpp) only adds the ranks and the gather.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace uavplan {

// One line of the list (or one file of the folder) as read: its id and the job object. A line
// that is not a JSON object keeps its reason in `error` and fails when run, not when read.
struct BatchJob {
  std::size_t index = 0;  // 0-based position in the list
  std::string id;         // file-name safe: [A-Za-z0-9._-], at most 100 characters
  nlohmann::json spec;    // {"scenario" | "preset", "n", "algo", "seed", "options", ...}
  std::string error;
};

struct BatchJobList {
  std::string source;    // the jobs file or folder as given
  std::string base_dir;  // relative scenario paths are resolved against it
  std::vector<BatchJob> jobs;
};

// Reads a JSON-lines file (blank lines and lines starting with # skipped) or a folder's *.json
// files (sorted by name; id = the file's stem). InputError (field "JOBS") for a missing or empty
// list, an id that is not file-name safe and ids given twice.
BatchJobList read_batch_jobs(const std::string& path);

struct BatchOptions {
  std::string out_dir;
  int threads = 1;                     // per job (lattice build and planner)
  std::uint64_t max_memory_bytes = 0;  // per job, as `plan --max-memory` (0 = default)
  bool timings = true;                 // false: every "*_seconds" key is left out of the files
  bool retry_failed = false;           // rerun jobs whose recorded outcome is a failure
};

// What became of one job: its summary row ({"id", "status", "exit_code", "cost", "feasible",
// "file"; "error" when failed}) and whether this run planned it or found it done.
struct BatchOutcome {
  std::size_t index = 0;
  std::string id;
  int exit_code = 0;  // as `uavplan plan` would exit: 0 solved, 1 no feasible trajectory, 2 ...
  bool skipped = false;
  nlohmann::json row;
};

// DIR/jobs/<id>.json.
std::string batch_result_path(const BatchOptions& options, const BatchJob& job);

// Plans the job unless its result file already exists (then reads the row back from it), writes
// the result file atomically, and returns the outcome. Errors of the job itself are its outcome,
// never an exception; only a result file that cannot be written throws (IoError).
BatchOutcome run_batch_job(const BatchJob& job, const BatchJobList& list,
                           const BatchOptions& options);

// A finished unit of work's file read back (a batch job's result, an experiment run's record):
// its content, or nothing when it is missing or not a complete JSON object (then the unit is
// done again). Every such file is written by write_file_atomic, so one that exists is complete;
// the test for "complete" is only a guard against a file written by something else.
std::optional<nlohmann::json> read_finished_file(const std::string& path);

// True when job `index` belongs to `rank` of `ranks`: the static assignment of batch jobs and
// of an experiment's runs (within each group of runs it plans together).
inline bool batch_job_is_mine(std::size_t index, int rank, int ranks) {
  return static_cast<int>(index % static_cast<std::size_t>(ranks)) == rank;
}

// Creates DIR and DIR/jobs; InputError (field "--out") when it cannot.
void prepare_batch_dir(const BatchOptions& options);

// The summary of every job (outcomes in any order, one per job): counts, the batch's exit code
// (the largest of its jobs') and the rows in list order. Written to DIR/summary.json atomically.
nlohmann::json batch_summary(const BatchJobList& list, std::vector<BatchOutcome> outcomes);
void write_batch_summary(const BatchOptions& options, const nlohmann::json& summary);

// Outcomes to and from text, for a gather between processes.
std::string outcomes_to_text(const std::vector<BatchOutcome>& outcomes);
std::vector<BatchOutcome> outcomes_from_text(const std::string& text);

// Removes every key ending in "_seconds", at any depth (what --no-timings leaves out).
void strip_timings(nlohmann::json& j);

}  // namespace uavplan
