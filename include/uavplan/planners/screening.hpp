// How DPGA screens boundary states and targets before a stage's GA runs (docs/planners.md), with
// its names as the options read and write them (Ceres types.h style). Apart from the planner's
// header so that the options tables (src/planners/detail/options_json.hpp) can name the type
// without including a planner.
#pragma once

#include <string>

namespace uavplan {

enum class Screening {
  bound,   // this project: f + an admissible cost-to-go bound
  pareto,  // the paper: non-inferior (cost so far, M of eq. 10)
};
const char* to_string(Screening screening);
// False (and *out unchanged) when value names no rule.
bool from_string(const std::string& value, Screening* out);
std::string screening_names();  // "bound, pareto", for messages

}  // namespace uavplan
