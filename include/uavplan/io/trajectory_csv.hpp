// Trajectories as CSV: a header line "x,y,z" then one node per line, in km.
#pragma once

#include <string>

#include "uavplan/model/evaluator.hpp"

namespace uavplan {

void write_trajectory_csv(const std::string& path, const Trajectory& nodes);
// InputError (field = path, with the line number) on a missing file, bad header or bad number.
Trajectory read_trajectory_csv(const std::string& path);

}  // namespace uavplan
