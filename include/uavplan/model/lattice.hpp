// The lattice of docs/problem.md section 4 (paper eq. 5-6) and the tables every lattice planner
// shares: nodes per plane, the feasible edges between consecutive planes with their eq. 4 costs,
// and the turning-angle table per interior plane. Edge feasibility (segment length, climb angle,
// clearance at every sample) is decided by the same primitives as the evaluator
// (model/segment.hpp), so an edge accepted here is accepted there.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/cancel.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

struct Scenario;
struct Extent;
class Terrain;

// x of plane k (docs/problem.md section 4): n planes evenly spaced from S to T, the last exactly at
// T.
inline double lattice_plane_x(const Vec3& start, const Vec3& target, int n, int k) {
  if (k == n - 1) return target.x;
  return start.x + k * (target.x - start.x) / (n - 1);
}

// What a lattice is built over, as Problem::build made it (Problem::lattice_site()): the
// resolved km scenario, the terrain with its threats folded in, S and T placed, the plane count
// and the perturbation limits in rows / levels per plane. The lattice reads nothing else of the
// problem, so the problem, which owns its lattice, depends on the lattice and not the reverse.
// Shares ownership of the scenario and terrain (never null), so it stays valid on its own.
struct LatticeSite {
  std::shared_ptr<const Scenario> scenario;
  std::shared_ptr<const Terrain> terrain;
  Vec3 start;
  Vec3 target;
  int n = 0;
  int l_y = 1;
  int l_z = 1;
  // With a ceiling above ground (constraints.max_agl_km): the negated lower envelope of the
  // ground it is judged against (Problem::negated_floor); null otherwise.
  std::shared_ptr<const Terrain> negated_floor;
  double plane_x(int k) const { return lattice_plane_x(start, target, n, k); }
};

// Why an edge is absent; kept per edge so that "no feasible trajectory" can say why.
// max_climb covers dives too unless constraints.max_dive_deg is given; then a descending edge
// over the dive limit is max_dive. threat: the segment enters a no-fly cylinder. pruned: the
// edge cannot lie on any S-T path of the lattice because of the perturbation limits alone (its
// source is out of reach of S, or its target cannot reach T, in l_y rows and l_z levels per
// plane), so it was not evaluated (LatticeOptions::prune_unreachable).
enum class EdgeStatus : std::uint8_t {
  ok,
  no_node,
  min_segment,
  max_climb,
  clearance,
  threat,
  max_dive,
  pruned,
  ceiling,  // above constraints.max_agl_m over the ground somewhere along the segment
  // With a flight model: near one of its interior ends (within the largest corner distance d of
  // any turn allowed there) the flown path may be below clearance (or above the ceiling).
  corner

};

struct LatticeOptions {
  int threads = 1;  // worker threads for the edge tables; the tables do not depend on it
  // An edge must also be proven clear along its whole length (certify_segment); an undecided
  // certificate counts as a clearance failure.
  bool certified_edges = false;
  // Skip the edges of nodes no S-T path can visit (EdgeStatus::pruned). No planner's result can
  // change: every S-T path uses live nodes only. It halves the tables on the paper preset.
  bool prune_unreachable = true;
  // Build the edge tables. Without them the lattice holds its geometry (nodes, live ranges,
  // turn tables) only, and a planner decides edges on demand through EdgeChecker, with the
  // tables' own code; edge_cost / edge_status must not be called (has_tables()).
  bool tables = true;
  // Memory limit in bytes for the tables (core/budget.hpp); 0 = the default. build() throws
  // MemoryLimitError before allocating when estimate_lattice_memory exceeds it.
  std::uint64_t max_memory_bytes = 0;
  // Called (never concurrently) after each plane's tables are built, with the fraction of planes
  // done; may be empty. The tables do not depend on it.
  std::function<void(double fraction, const std::string& what)> progress = {};
  // Tripped from another thread, build() throws CancelledError within one row of a plane's turn
  // table or one column of its edges.
  CancelToken cancel = {};
};

struct LatticeStats {
  bool tables = true;  // edge tables built (LatticeOptions::tables); else only edges is set
  long nodes = 0;      // all nodes, S and T included
  long edges = 0;      // node pairs within the perturbation limits
  long feasible_edges = 0;
  long pruned_edges = 0;     // counted in edges, not evaluated (EdgeStatus::pruned)
  long terrain_samples = 0;  // terrain evaluations made to build the clearance tables
  std::size_t memory_bytes = 0;
  double build_seconds = 0.0;
};

// The sizes a lattice will have, in double so that no product of them wraps: planes, the row
// range [row_min, row_max], levels 0..levels - 1, the perturbation limits, the endpoints' row and
// level (which fix the live ranges) and the longest horizontal line a clearance buffer covers.
struct LatticeShape {
  double planes = 0.0, row_min = 0.0, row_max = 0.0, levels = 0.0, l_y = 1.0, l_z = 1.0;
  double start_row = 0.0, start_level = 0.0, target_row = 0.0, target_level = 0.0;
  double max_line_km = 0.0, sampling_step_km = 1.0;
};

// The shape of the lattice of a scenario whose km fields are resolved (Problem's scenario), on
// the terrain extent, with S and T placed, n planes and limits l_y, l_z (all before any cast).
LatticeShape make_lattice_shape(const Scenario& scenario, const Extent& extent, const Vec3& start,
                                const Vec3& target, double n, double l_y, double l_z);

// An upper bound of the bytes Lattice::build allocates for this shape: node arrays, table slots,
// edge cost and status tables of the live nodes (or all nodes without pruning), turn tables,
// per-worker clearance buffers. Tested against the built tables' capacities.
MemoryEstimate estimate_lattice_memory(const LatticeShape& shape, const LatticeOptions& options);

// The scenario keys that drive the lattice's size, for memory messages.
std::string lattice_size_keys(bool geo);

class Lattice {
 public:
  static constexpr double kInfinity = std::numeric_limits<double>::infinity();

  static std::shared_ptr<const Lattice> build(const LatticeSite& site,
                                              const LatticeOptions& options = {});

  int planes() const { return static_cast<int>(planes_.size()); }
  int plane_size(int k) const { return static_cast<int>(planes_[k].nodes.size()); }
  const Vec3& node(int k, int u) const { return planes_[k].nodes[u]; }
  int row(int k, int u) const { return planes_[k].rows[u]; }      // absolute row i: y = i * h_y
  int level(int k, int u) const { return planes_[k].levels[u]; }  // absolute level j: z = j * h_z
  int node_at(int k, int row, int level) const;                   // -1 when absent

  int l_y() const { return l_y_; }
  int l_z() const { return l_z_; }
  int decisions() const { return (2 * l_y_ + 1) * (2 * l_z_ + 1); }
  int decision(int di, int dj) const { return (di + l_y_) * (2 * l_z_ + 1) + (dj + l_z_); }
  // Row and level offsets of decision d (tables: the planners' inner loops ask for them often).
  int decision_di(int d) const { return decision_di_[d]; }
  int decision_dj(int d) const { return decision_dj_[d]; }

  // Edge from node u of plane k (0 <= k < planes() - 1) by decision d: the node of plane k + 1
  // it leads to (-1 when the perturbation limits, the altitude band or the map leave none), its
  // eq. 4 cost (+inf unless feasible) and why it is absent. Tables are kept for live nodes only
  // (live()); every edge of a node that is not live is pruned.
  int edge_target(int k, int u, int d) const {
    return node_at(k + 1, row(k, u) + decision_di(d), level(k, u) + decision_dj(d));
  }
  double edge_cost(int k, int u, int d) const {
    const int s = planes_[k].slot[u];
    return s < 0 ? kInfinity : planes_[k].edge_cost[static_cast<std::size_t>(s) * decisions() + d];
  }
  EdgeStatus edge_status(int k, int u, int d) const {
    const int s = planes_[k].slot[u];
    if (s >= 0) return planes_[k].edge_status[static_cast<std::size_t>(s) * decisions() + d];
    return edge_target(k, u, d) < 0 ? EdgeStatus::no_node : EdgeStatus::pruned;
  }
  // Turning angle at node u of interior plane k, arriving from row prev_row of plane k - 1 and
  // leaving to row next_row of plane k + 1, within theta_1. Rows must be within l_y of row(k, u).
  // With a flight model, also: the corner distance d of that turn is at most half of each of the
  // two horizontal legs (so neighbouring corners never overlap; model/flight.hpp).
  bool turn_ok(int k, int u, int prev_row, int next_row) const;
  // Node clearance: z >= terrain + clearance (interior planes; endpoints are placed clear).
  bool node_clear(int k, int u) const { return planes_[k].clear[u] != 0; }
  // With a flight model, at row `row` of interior plane k: the largest corner distance d of a
  // turn turn_ok allows there (0 at S and T, which are no corners).
  double corner_distance_km(int k, int row) const;
  // Whether some S-T path of the lattice can visit node u of plane k, by the perturbation limits
  // alone: |row - row(S)| <= l_y k, |row - row(T)| <= l_y (planes() - 1 - k), likewise levels.
  bool live(int k, int u) const;

  const LatticeStats& stats() const { return stats_; }
  bool has_tables() const { return has_tables_; }
  bool certified_edges() const { return certified_edges_; }
  // Candidate edges (node pairs within the perturbation limits, pruned ones included): what
  // stats().edges counts when the tables are built, computed from the geometry alone.
  long candidate_edges() const;
  int row_min() const { return row_min_; }
  int row_max() const { return row_max_; }
  int level_max() const { return level_max_; }

 private:
  struct Plane {
    std::vector<Vec3> nodes;
    std::vector<int> rows;
    std::vector<int> levels;
    std::vector<std::uint8_t> clear;
    // Edge tables, one row of decisions() entries per live node: slot[u] is node u's row, -1
    // when u is not live. Storing only live rows keeps the tables small (first-touching fresh
    // memory was a fifth of the build time).
    std::vector<int> slot;
    std::vector<double> edge_cost;  // [slot * decisions + d], +inf when not feasible
    std::vector<EdgeStatus> edge_status;
    std::vector<std::uint8_t> turn;  // [row - row_base][di_in][di_out], interior planes
    int turn_row_base = 0;
    // With a flight model, per row - row_base of an interior plane: the largest corner distance
    // an allowed turn takes, and the highest ground (planning grid) and lowest ground (lower
    // envelope, with a ceiling) within it of the node (the square of half-width d around it).
    std::vector<double> corner_d, corner_ground, corner_floor;
    // Live rows and levels (see live()); an empty range when the plane has no live node.
    int live_row_lo = 0, live_row_hi = -1, live_level_lo = 0, live_level_hi = -1;
  };
  friend struct LatticeBuilder;
  friend class EdgeChecker;
  long candidate_targets(int k, int u) const;  // candidate edges of node u of plane k
  std::vector<Plane> planes_;
  bool has_tables_ = false;
  bool certified_edges_ = false;
  int l_y_ = 1;
  int l_z_ = 1;
  std::vector<int> decision_di_, decision_dj_;
  int row_min_ = 0;
  int row_max_ = 0;
  int level_max_ = 0;
  LatticeStats stats_;
};

// The one edge check of the lattice: the table builder calls it for every edge, a planner that
// works without tables calls it for the edges it relaxes, so both accept exactly the same edges.
// Clearance is decided per horizontal line (a source column of plane k to a row of plane k + 1),
// whose terrain samples every altitude pair over it shares. A view for one call: it shares the
// site's scenario and terrain but borrows the lattice, so it lives only inside the table build or
// the search (A*'s, for one plan) that made it.
class EdgeChecker {
 public:
  EdgeChecker(const LatticeSite& site, const Lattice& lattice);

  // Lowest clear target level per source level of the line from column `row` of plane k to row
  // row + di of plane k + 1: lowest[lu] for the lu-th node of the column (lu = level on an
  // interior plane, 0 for S), or level_max() + 1 when no live target level within l_z is clear.
  // Entries of nodes that are not live are level_max() + 1. Clearance is monotone in both
  // altitudes, so every live target level at or above lowest[lu] is clear and every one below
  // is not. Returns the terrain samples evaluated (docs/problem.md section 3 samples, slope-bound
  // skipping).
  long lowest_clear_levels(int k, int row, int di, std::vector<int>& lowest) const;

  // Status of the edge from live node u of plane k by decision d, whose target exists, given
  // lowest = lowest_clear_levels(...)[lu] of its line; cost is the eq. 4 term when ok.
  EdgeStatus check(int k, int u, int d, int lowest, double& cost) const;

 private:
  // With a flight model: the corner rule at end b (node of plane kb, row rb) of the leg a -> b,
  // conservatively for every turn allowed there (Lattice::corner_distance_km).
  bool corner_end_clear(const Vec3& a, const Vec3& b, int kb, int rb) const;
  LatticeSite site_;
  const Lattice& lat_;
  ClimbLimit climb_;
  bool separate_dive_;
};

}  // namespace uavplan
