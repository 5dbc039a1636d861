// `experiment` as both programs run it: `uavplan experiment` in one process, `uavplan-mpi
// experiment` across MPI ranks (apps/mpi_main.cpp). What differs is only who this process is
// among how many and how the run records reach every rank (ExperimentRanks); the experiments,
// their files and the exit codes are the same code.
#pragma once

#include "cli.hpp"
#include "uavplan/experiment/experiment.hpp"

namespace uavplan::cli {

Subcommand add_experiment_command(CLI::App& app, ExperimentRanks ranks);

}  // namespace uavplan::cli
