// Trajectories as CSV: a header line "x,y,z" then one node per line, in km.
#pragma once

#include <istream>
#include <string>

#include "uavplan/model/evaluator.hpp"

namespace uavplan {

void write_trajectory_csv(const std::string& path, const Trajectory& nodes);
// InputError (field = path, with the line number) on a missing file, bad header or bad number;
// a FIFO, device or directory is refused before it is opened, lines are capped at kMaxLineBytes
// and echoed escaped (core/input_file.hpp).
Trajectory read_trajectory_csv(const std::string& path);
// The same from a stream; source names it in messages.
Trajectory read_trajectory_csv(std::istream& in, const std::string& source);

}  // namespace uavplan
