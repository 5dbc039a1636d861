// What DPGA knows about a boundary node before (or instead of) planning through it:
//  * best_state_value: the paper's best-trajectory-state value M of eq. 10, M = |s - T| / N(s, T),
//    where N counts the points of the straight line s -> T at the lattice planes beyond s (T
//    included) that lie at or above terrain + clearance ("not inside the obstacle"). The paper
//    counts "grid points on the line"; the line meets the lattice's x-planes at these points.
//  * cost_to_go_bound h(s, a): a lower bound on the eq. 4 cost from state (s, a) to T, the larger
//    of two relaxations: the exact cost-to-go over the lattice's own edge tables without the turn
//    limit (a backward DP over nodes, one pass over the edges), and a backward DP over the relaxed
//    lattice of (plane, row, incoming offset) that keeps the turn table but takes each plane-row's
//    lowest clear level as its altitude, plus the Cauchy-Schwarz bound w1 (z_s - z_T)^2 / r on the
//    squared climbs over the r segments left.
// Both relaxations only drop constraints, so the bound is admissible (docs/planners.md).
#pragma once

#include <vector>

#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan::detail {

class StageBounds {
 public:
  explicit StageBounds(const Problem& problem);
  double cost_to_go_bound(int k, int u, int a) const;
  double best_state_value(int k, int u) const;  // eq. 10

 private:
  const Problem& problem_;
  const Lattice& lat_;
  double w1_, w2_;
  int rows_, dy_;
  std::vector<std::vector<double>> zlb_;   // [k][row - row_min]: lowest clear z, +inf if none
  std::vector<std::vector<double>> g_;     // [k][(row - row_min) * dy + a]
  std::vector<std::vector<double>> free_;  // [k][u]: cost-to-go over the tables, no turn limit
  int row_index(int k, int u) const;
};

}  // namespace uavplan::detail
