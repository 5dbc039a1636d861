// The GA's operator options, shared by the `ga` planner, DPGA's stage GA and the segment GA that
// both run (src/planners/detail/segment_ga.hpp): the same keys and rules everywhere. A header of
// its own so that the segment GA can use it without including a planner. Held as a member
// (`operators`), not inherited, so that GaOptions and DpgaOptions stay aggregates:
// `GaOptions{.operators = {.elites = 2}, .population = 50}`.
#pragma once

namespace uavplan {

struct GaOperatorOptions {
  double crossover_probability = 0.9;  // p_c
  double mutation_probability = 1.0;   // p_m, per child: one node moved
  int tournament_size = 3;             // selection pressure
  int elites = 1;                      // individuals copied unchanged (>= 1: Theorem 1)
};

}  // namespace uavplan
