// The genetic algorithm shared by the GA planner (one segment: S to T) and the DPGA planner (one
// segment per pair of stage-boundary nodes, paper Algorithm 1 lines 27-43). An individual is a
// lattice path, one node per plane from the segment's source to its target; its fitness is the
// segment's eq. 4 cost (eq. 12 for a stage segment) summed edge by edge from the precomputed
// lattice tables, with infeasible paths ranked below every feasible one. Feasibility of the
// initial population comes from a backward boolean reachability over (node, incoming row offset)
// (one bit per target, so one pass serves every target of a DPGA stage); the operators keep
// individuals feasible by construction.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/cancel.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/planners/ga_operators.hpp"

namespace uavplan::detail {

// Row offset index a in [0, 2 l_y]: the incoming segment changed the row by a - l_y.
inline int offset_count(const Lattice& lat) { return 2 * lat.l_y() + 1; }

// Decision from node u of plane k to node v of plane k + 1, or -1 when v is out of reach.
inline int decision_between(const Lattice& lat, int k, int u, int v) {
  const int di = lat.row(k + 1, v) - lat.row(k, u);
  const int dj = lat.level(k + 1, v) - lat.level(k, u);
  if (di < -lat.l_y() || di > lat.l_y() || dj < -lat.l_z() || dj > lat.l_z()) return -1;
  const int d = lat.decision(di, dj);
  return lat.edge_target(k, u, d) == v ? d : -1;
}

// Backward reachability to T over the whole lattice: reach[k][u * dy + a] != 0 when node u of
// plane k, entered with row offset a, has a feasible continuation to T (edges and turns).
std::vector<std::vector<std::uint8_t>> reach_to_target(const Lattice& lat);

// Per-target reachability for planes k0..k1 (a bit per target node of plane k1):
// bit t of at(k, u, a) is set when (u, a) on plane k reaches targets[t] on plane k1 and arrives
// with an offset a' for which end_ok[targets[t] * dy + a'] holds (null end_ok: any offset).
class ReachMask {
 public:
  ReachMask(const Lattice& lat, int k0, int k1, const std::vector<int>& targets,
            const std::uint8_t* end_ok);
  bool test(int k, int u, int a, int t) const { return (at(k, u, a)[t >> 6] >> (t & 63)) & 1u; }
  int k0() const { return k0_; }
  int k1() const { return k1_; }

 private:
  const std::uint64_t* at(int k, int u, int a) const {
    return &bits_[k - k0_][(static_cast<std::size_t>(u) * dy_ + a) * words_];
  }
  int k0_, k1_, dy_, words_;
  std::vector<std::vector<std::uint64_t>> bits_;
};

// One run's operators and size (the GA's M x N, or a DPGA stage's M1 x N1).
struct GaParams {
  GaOperatorOptions operators;
  int population = 100;
  int generations = 200;
};

// A segment: from node u0 of plane k0 (entered with offset a0 when k0 > 0) to node u1 of plane
// k1, which is bit `target` of `mask`; end_ok (may be null) restricts the arrival offset.
struct Segment {
  int k0 = 0, k1 = 0;
  int u0 = 0, a0 = 0;
  int u1 = 0, target = 0;
};

// What the caller controls of one GA run besides its parameters. The wall-clock budget of the
// plan() call (PlanRequest::time_limit_s): runs check it before each generation and stop once it
// has passed, keeping the best of what they made, so a stopped run still returns a feasible path
// (its initial population is feasible by construction); the default never passes, and only then
// does a run depend on its seed alone. on_generation (may be empty) is called after each
// generation with its number and the best cost so far, from the thread that called the run.
struct GaControl {
  const Deadline* deadline = nullptr;  // the plan's time limit and cancel token; null: none
  std::function<void(int generation, double best_cost)> on_generation;
  bool deadline_passed() const { return deadline != nullptr && deadline->passed(); }
};

struct SegmentResult {
  bool feasible = false;
  bool stopped = false;              // the time limit passed before every generation had run
  double cost = Lattice::kInfinity;  // edge costs summed in order from the segment's source
  std::vector<int> path;             // nodes of planes k0..k1
  std::vector<double> history;       // best cost after the initial population and each generation
  long evaluations = 0;              // individuals scored
  // Best path found per arrival offset a' at u1 (DPGA keeps these so that the turn at the next
  // boundary can use any of them); filled only when asked.
  std::vector<double> arrival_cost;
  std::vector<std::vector<int>> arrival_path;
};

// Upper bound of the bytes one run_segment_ga call allocates: two populations of `population`
// paths of `planes` nodes, their fitness, the sort order, the history of generations + 1 costs
// (push_back: up to twice that) and, when tracking arrivals, a path per arrival offset.
MemoryEstimate segment_ga_memory(const Lattice& lat, double population, double generations,
                                 double planes, bool track_arrivals);
// Upper bound of reach_to_target's tables (a byte per state) and of a ReachMask over planes
// k0..k1 for `targets` targets (a bit per target per state, in 64-bit words).
MemoryEstimate reach_memory(const Lattice& lat);
MemoryEstimate reach_mask_memory(const Lattice& lat, int k0, int k1, double targets);

// Runs the GA on one segment. Randomness comes only from `stream` (derived per stage and run by
// the caller), sub-divided per (generation, individual), so `threads` changes nothing but speed.
SegmentResult run_segment_ga(const Lattice& lat, const Segment& seg, const ReachMask& mask,
                             const std::uint8_t* end_ok, const GaParams& params,
                             std::uint64_t stream, int threads, bool track_arrivals,
                             const GaControl& control = {});

// Cost of a whole lattice path (one node per plane from plane 0), summed edge by edge from S in
// the evaluator's order; +inf when an edge or a turn is infeasible.
double path_cost(const Lattice& lat, const std::vector<int>& nodes);

}  // namespace uavplan::detail
