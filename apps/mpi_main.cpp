// uavplan-mpi: `batch` and `experiment` across MPI ranks, one rank a process with its threads
// inside (`mpirun -np 4 uavplan-mpi batch jobs.jsonl --out DIR --threads 2`, `mpirun -np 4
// uavplan-mpi experiment table2 --out DIR`). Jobs (runs) go to ranks by index (job i to rank i
// mod ranks), each rank writes its own jobs' files atomically, and the outcomes are gathered
// (MPI_Gatherv): to rank 0, which writes the batch summary once; for an experiment, to rank 0 and
// then broadcast, since every rank continues the experiment from the same records and rank 0
// writes its files once. The files are the same whatever the number of ranks (docs/batch.md,
// docs/experiments.md). A job's own error is its outcome, so every rank reaches the gather; what
// fails before it (the jobs file, --out, a bad option) fails alike on every rank.
#include <mpi.h>

#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "batch_cmd.hpp"
#include "experiment_cmd.hpp"
#include "uavplan/core/version.hpp"

namespace {

using namespace uavplan;
using namespace uavplan::cli;

std::vector<std::string> gather_to_root(const std::string& text, int rank, int ranks) {
  const int length = static_cast<int>(text.size());
  std::vector<int> lengths(rank == 0 ? ranks : 0);
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::vector<int> offsets(lengths.size());
  long total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = static_cast<int>(total);
    total += lengths[r];
  }
  std::vector<char> all(static_cast<std::size_t>(total));
  MPI_Gatherv(text.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    out.emplace_back(all.data() + offsets[r], static_cast<std::size_t>(lengths[r]));
  }
  return out;
}

// Every rank's text on every rank: the gather to rank 0, then rank 0 broadcasts what it got.
std::vector<std::string> gather_to_all(const std::string& text, int rank, int ranks) {
  std::vector<std::string> all = gather_to_root(text, rank, ranks);
  std::vector<long> lengths(static_cast<std::size_t>(ranks));
  for (std::size_t r = 0; r < all.size(); ++r) lengths[r] = static_cast<long>(all[r].size());
  MPI_Bcast(lengths.data(), ranks, MPI_LONG, 0, MPI_COMM_WORLD);
  std::string joined;
  for (const std::string& t : all) joined += t;
  long total = 0;
  for (long l : lengths) total += l;
  joined.resize(static_cast<std::size_t>(total));
  MPI_Bcast(joined.data(), static_cast<int>(total), MPI_CHAR, 0, MPI_COMM_WORLD);
  all.clear();
  long offset = 0;
  for (long l : lengths) {
    all.push_back(joined.substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(l)));
    offset += l;
  }
  return all;
}

// Set once a rank has taken part in a gather: from then on an error on one rank alone would
// leave the others waiting in the next one (see main).
bool g_gathered = false;

int run(int argc, char** argv, int rank, int ranks) {
  CLI::App app{
      "uavplan-mpi: `uavplan batch` and `uavplan experiment` across MPI ranks (mpirun -np N "
      "uavplan-mpi batch JOBS --out DIR; mpirun -np N uavplan-mpi experiment NAME --out DIR). "
      "Same jobs, files and exit codes as `uavplan`; see docs/batch.md, docs/experiments.md."};
  app.set_version_flag("--version", uavplan_version());
  app.require_subcommand(1);
  BatchRanks ranks_info{rank, ranks, [rank, ranks](const std::string& text) {
                          g_gathered = true;
                          return gather_to_root(text, rank, ranks);
                        }};
  ExperimentRanks experiment_ranks{rank, ranks, [rank, ranks](const std::string& text) {
                                     g_gathered = true;
                                     return gather_to_all(text, rank, ranks);
                                   }};
  const Subcommand batch = add_batch_command(app, ranks_info);
  const Subcommand experiment = add_experiment_command(app, experiment_ranks);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // Every rank parses the same arguments; one message is enough.
    if (rank == 0) return app.exit(e) == 0 ? 0 : exit_code(ExitCode::bad_input);
    return e.get_exit_code() == 0 ? 0 : exit_code(ExitCode::bad_input);
  }
  return batch.app->parsed() ? batch.run() : experiment.run();
}

}  // namespace

int main(int argc, char** argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  int code = 0;
  try {
    code = run(argc, argv, rank, ranks);
  } catch (...) {
    // The same bad input (jobs file, --out, an option) fails on every rank before the gather:
    // each exits with its code, and rank 0 says why. After a gather an error of the experiment's
    // own logic is still every rank's (the same records, the same decisions), but a write that
    // failed (io: rank 0's files, or a disk full) or a bug (internal) may be one rank's alone:
    // that rank says so and ends the MPI job rather than leave the others waiting in a gather
    // (the files written so far are complete, each having been renamed into place).
    const ErrorExit e = exit_for(std::current_exception());
    code = exit_code(e.code);
    const bool alone =
        g_gathered && ranks > 1 && (e.code == ExitCode::io || e.code == ExitCode::internal);
    if (rank == 0 || alone) {
      std::cerr << (alone ? "rank " + std::to_string(rank) + ": " : std::string()) << e.message
                << '\n';
    }
    if (alone) MPI_Abort(MPI_COMM_WORLD, code);
  }
  MPI_Finalize();
  return code;
}
