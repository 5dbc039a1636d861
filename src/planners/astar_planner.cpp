// Best-first search for the DP's optimum (paper eq. 8 with the incoming row offset in the
// state), expanding states in order of f = g + h, where g is the cost from S summed edge by edge
// in the DP's order and h a lower bound on the cost-to-go from the node alone:
//
//   h_k(u) = min over lattice moves u -> v of  c(u, v) + h_{k+1}(v),
//
// the exact cost-to-go of a relaxed problem that keeps the perturbation limits, the altitude
// band and the clearance of the nodes themselves (every interior node of a trajectory is its
// segments' sample s = 0 or m) but drops the clearance between nodes, the climb, dive, turn and
// minimum-segment limits and the no-fly cylinders. Every lattice edge is a relaxed move at the
// same eq. 4 cost, so h is admissible and consistent (h(u) <= c(u, v) + h(v)), and the first
// time T leaves the open list its cost is the lattice optimum. The eq. 4 term splits into
// w1 dx^2 + w1 dy^2 + w1 dz^2 + w2 z_u / 2 + w2 z_v / 2, so the min over moves is a separable
// min-convolution: along levels, then along rows, (2 l_z + 1) + (2 l_y + 1) operations per node
// instead of (2 l_y + 1)(2 l_z + 1). h is scaled by (1 - 1e-12) so that rounding (the split sum
// is not the evaluator's summation) cannot make it exceed the true cost.
//
// An edge is decided only when relaxing it would lower its target state's cost: then the line's
// lowest clear target levels (EdgeChecker::lowest_clear_levels, the tables' code, computed once
// per line and kept) and EdgeChecker::check give the tables' verdict. State storage is allocated
// per (plane, row) column on first touch.
#include "uavplan/planners/astar_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <queue>
#include <unordered_map>
#include <vector>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

namespace {

constexpr double kInf = Lattice::kInfinity;
constexpr double kHeuristicShrink = 1.0 - 1e-12;
// A node counts as below the terrain for the bound only when it misses the clearance by more
// than this (km): its sample on a segment is computed at a position that may differ from the
// node's by a rounding error, so the bound must not rule out a node the check could accept.
constexpr double kNodeSlack = 1e-9;

// h_k(u) for every node of every plane (see the file comment), unscaled.
std::vector<std::vector<double>> cost_to_go_bound(const Problem& problem, const Lattice& lat) {
  const int n = lat.planes();
  const int ly = lat.l_y(), lz = lat.l_z();
  const int levels = lat.level_max() + 1;
  const int rows = lat.row_max() - lat.row_min() + 1;
  const CostWeights& w = problem.scenario().cost;
  const double clearance = problem.scenario().constraints.clearance_km;
  const double h_y = problem.scenario().lattice.h_y_km;
  const double h_z = problem.scenario().lattice.h_z_km;
  std::vector<double> ky(2 * ly + 1), kz(2 * lz + 1);
  // A move of di rows spans at least |di| h_y less twice the boundary tolerance: the boundary
  // rule (model/boundary.hpp) may have snapped either end onto the map or z_max by up to it, and
  // a geo problem's nodes the mission inset further in.
  const double snap = kBoundaryToleranceKm + (problem.scenario().geo ? kMissionInsetKm : 0.0);
  auto step = [snap](int i, double h) {
    const double d = std::max(0.0, std::abs(i) * h - 2.0 * snap);
    return d * d;
  };
  for (int di = -ly; di <= ly; ++di) ky[di + ly] = w.w1 * step(di, h_y);
  for (int dj = -lz; dj <= lz; ++dj) kz[dj + lz] = w.w1 * step(dj, h_z);

  std::vector<std::vector<double>> h(n);
  h[n - 1].assign(1, 0.0);
  const Vec3& t = lat.node(n - 1, 0);
  // The plane before T: its only move is the edge to T.
  {
    const int k = n - 2;
    h[k].assign(lat.plane_size(k), kInf);
    for (int u = 0; u < lat.plane_size(k); ++u) {
      if (std::abs(lat.row(k, u) - lat.row(n - 1, 0)) <= ly &&
          std::abs(lat.level(k, u) - lat.level(n - 1, 0)) <= lz) {
        h[k][u] = segment_cost(lat.node(k, u), t, w);
      }
    }
  }
  std::vector<double> g(static_cast<std::size_t>(rows) * levels), a(g.size());
  for (int k = n - 3; k >= 1; --k) {
    // g: the part of h_k's minimand that depends on the target node v of plane k + 1, +inf where
    // v is below the terrain (one terrain height per column: all its levels share x and y).
    const std::vector<double>& hn = h[k + 1];
    const double x_next = problem.plane_x(k + 1);
    for (int r = 0; r < rows; ++r) {
      // The column's own y (the boundary rule may have snapped the edge row onto the map).
      const double y = lat.node(k + 1, r * levels).y;
      const double ground = problem.terrain().height_km(x_next, y) + clearance - kNodeSlack;
      for (int j = 0; j < levels; ++j) {
        const std::size_t v = static_cast<std::size_t>(r) * levels + j;
        const double z = lat.node(k + 1, static_cast<int>(v)).z;
        g[v] = z >= ground ? hn[v] + 0.5 * w.w2 * z : kInf;
      }
    }
    // Along levels, then along rows.
    for (int r = 0; r < rows; ++r) {
      const double* gr = &g[static_cast<std::size_t>(r) * levels];
      double* ar = &a[static_cast<std::size_t>(r) * levels];
      for (int j = 0; j < levels; ++j) {
        double best = kInf;
        const int lo = std::max(0, j - lz), hi = std::min(levels - 1, j + lz);
        for (int jj = lo; jj <= hi; ++jj) best = std::min(best, kz[jj - j + lz] + gr[jj]);
        ar[j] = best;
      }
    }
    std::vector<double>& hk = h[k];
    hk.assign(static_cast<std::size_t>(rows) * levels, kInf);
    const double dx = x_next - problem.plane_x(k);
    const double along = w.w1 * dx * dx;
    for (int r = 0; r < rows; ++r) {
      const int lo = std::max(0, r - ly), hi = std::min(rows - 1, r + ly);
      double* hr = &hk[static_cast<std::size_t>(r) * levels];
      for (int rr = lo; rr <= hi; ++rr) {
        const double* ar = &a[static_cast<std::size_t>(rr) * levels];
        const double kyr = ky[rr - r + ly];
        for (int j = 0; j < levels; ++j) hr[j] = std::min(hr[j], kyr + ar[j]);
      }
      for (int j = 0; j < levels; ++j) {
        // The node's own z (snapped onto z_max by the boundary rule at the top level).
        if (hr[j] < kInf) hr[j] += along + 0.5 * w.w2 * lat.node(k, r * levels + j).z;
      }
    }
  }
  // S: its moves into plane 1 (interior, n >= 3) one by one; S is off the grid in y and z.
  const Vec3& s = lat.node(0, 0);
  double best = kInf;
  for (int v = 0; v < lat.plane_size(1); ++v) {
    if (std::abs(lat.row(1, v) - lat.row(0, 0)) > ly ||
        std::abs(lat.level(1, v) - lat.level(0, 0)) > lz || !(h[1][v] < kInf)) {
      continue;
    }
    const Vec3& p = lat.node(1, v);
    if (p.z < problem.terrain().height_km(p.x, p.y) + clearance - kNodeSlack) continue;
    best = std::min(best, segment_cost(s, p, w) + h[1][v]);
  }
  h[0].assign(1, best);
  return h;
}

// Per-column state storage of one plane: cost from S, back-pointer (state index u * dy + a of
// the previous plane) and closed flag, indexed [a][level in column].
struct Column {
  std::vector<double> g;
  std::vector<std::uint32_t> parent;
  std::vector<std::uint8_t> closed;
};

struct OpenEntry {
  double f;
  double g;
  std::uint32_t k;
  std::uint32_t state;  // u * dy + a
};

// Smallest f first; among equal f the deeper (larger g) state, then a fixed order, so the
// expansion order never depends on the heap's internals.
struct OpenOrder {
  bool operator()(const OpenEntry& x, const OpenEntry& y) const {
    if (x.f != y.f) return x.f > y.f;
    if (x.g != y.g) return x.g < y.g;
    if (x.k != y.k) return x.k < y.k;
    return x.state > y.state;
  }
};

}  // namespace

std::size_t astar_memory_bytes(int n, long rows, long levels, int l_y) {
  const double dy = 2.0 * l_y + 1;
  const double nodes = static_cast<double>(n) * rows * levels;
  const double states = nodes * dy;
  const double per_state = sizeof(double) + sizeof(std::uint32_t) + 1 + sizeof(OpenEntry);
  const double lines = nodes * dy * sizeof(int);
  const double bound = nodes * sizeof(double) * 2;
  const double total = states * per_state + lines + bound;
  return total >= 1.8e19 ? static_cast<std::size_t>(-1) : static_cast<std::size_t>(total);
}

namespace {

// One run of the search: the lazily filled line memo, certified-edge verdicts and state columns,
// and the counters the result reports. Lives for one plan() call.
class AstarSearch {
 public:
  AstarSearch(const Problem& problem, const Lattice& lat, std::vector<std::vector<double>> h)
      : problem_(problem),
        lat_(lat),
        checker_(problem.lattice_site(), lat),
        h_(std::move(h)),
        n_(lat.planes()),
        ly_(lat.l_y()),
        lz_(lat.l_z()),
        dy_(2 * ly_ + 1),
        levels_(lat.level_max() + 1),
        rows_(lat.row_max() - lat.row_min() + 1),
        none_(lat.level_max() + 1),
        lines_(n_ - 1),
        columns_(n_),
        closed_per_plane_(n_, 0) {
    for (int k = 0; k + 1 < n_; ++k) lines_[k].resize(static_cast<std::size_t>(rows_) * dy_);
    for (int k = 0; k < n_; ++k) columns_[k].resize(k == 0 || k == n_ - 1 ? 1 : rows_);
  }

  // Expands states until T leaves the open list (true), the open list empties (false) or the
  // time limit strikes (budget_hit() then says so).
  bool run(const PlanRequest& request, const Deadline& deadline) {
    Column& s = column(0, lat_.row(0, 0));
    s.g[slot(0, 0, ly_)] = 0.0;
    push({h_[0][0] * kHeuristicShrink, 0.0, 0, static_cast<std::uint32_t>(ly_)});
    while (!open_.empty()) {
      // The token every expansion (one relaxed load), the clock every 1024.
      if (deadline.cancelled() || (expansions_ % 1024 == 0 && deadline.passed())) {
        budget_hit_ = true;
        return false;
      }
      const OpenEntry e = open_.top();
      open_.pop();
      const int k = static_cast<int>(e.k);
      Column& here = column(k, lat_.row(k, static_cast<int>(e.state) / dy_));
      const std::size_t hs = slot(k, static_cast<int>(e.state) / dy_, e.state % dy_);
      if (here.closed[hs] || e.g != here.g[hs]) continue;  // stale entry
      here.closed[hs] = 1;
      ++expansions_;
      ++closed_per_plane_[k];
      report_depth(k, request);
      if (k == n_ - 1) {
        goal_state_ = e.state;
        return true;
      }
      expand(e);
    }
    return false;
  }

  // The path to T by back-pointers, and its cost as summed by the search.
  Trajectory trace_back(double& cost) {
    Trajectory nodes(n_);
    std::uint32_t state = goal_state_;
    for (int k = n_ - 1; k >= 0; --k) {
      const int u = static_cast<int>(state) / dy_;
      nodes[k] = lat_.node(k, u);
      if (k == 0) break;
      const Column& c = column(k, lat_.row(k, u));
      if (k == n_ - 1) cost = c.g[slot(k, u, static_cast<int>(state) % dy_)];
      state = c.parent[slot(k, u, static_cast<int>(state) % dy_)];
    }
    return nodes;
  }

  // Every state reachable from S was expanded (states the bound proves dead end are still
  // queued, last), so the first plane without one is the DP's, and so is the report.
  std::string diagnose() {
    int k = 1;
    while (k < n_ && closed_per_plane_[k] > 0) ++k;
    std::vector<double> f_prev(static_cast<std::size_t>(lat_.plane_size(k - 1)) * dy_, kInf);
    for (int u = 0; u < lat_.plane_size(k - 1); ++u) {
      Column& c = column(k - 1, lat_.row(k - 1, u));
      for (int a = 0; a < dy_; ++a) {
        const std::size_t s = slot(k - 1, u, a);
        if (c.closed[s]) f_prev[static_cast<std::size_t>(u) * dy_ + a] = c.g[s];
      }
    }
    auto status = [&](int kk, int uu, int d) {
      if (lat_.edge_target(kk, uu, d) < 0) return EdgeStatus::no_node;
      if (!lat_.live(kk, uu)) return EdgeStatus::pruned;
      double cost = 0.0;
      const int lowest =
          line(kk, lat_.row(kk, uu), lat_.decision_di(d))[kk == 0 ? 0 : lat_.level(kk, uu)];
      return checker_.check(kk, uu, d, lowest, cost);
    };
    return diagnose_unreachable(problem_, lat_, k, f_prev, dy_, status);
  }

  bool budget_hit() const { return budget_hit_; }
  int deepest() const { return deepest_; }
  long expansions() const { return expansions_; }
  long edge_checks() const { return edge_checks_; }
  long samples() const { return samples_; }

  nlohmann::json details(double bound_s) const {
    return {{"expansions", expansions_},
            {"open_pushes", pushes_},
            {"edge_checks", edge_checks_},
            {"candidate_edges", lat_.candidate_edges()},
            {"lines_scanned", lines_scanned_},
            {"lines", static_cast<long>(n_ - 1) * rows_ * dy_},
            {"terrain_samples", samples_},
            {"states_allocated", states_allocated_},
            {"states", static_cast<long>(lat_.stats().nodes) * dy_},
            {"bound_seconds", bound_s}};
  }

 private:
  // Relaxes every lattice edge out of the expanded state e (paper eq. 8's transitions), deciding
  // an edge only when it would lower its target's cost.
  void expand(const OpenEntry& e) {
    const int k = static_cast<int>(e.k);
    const int u = static_cast<int>(e.state) / dy_;
    const int a = static_cast<int>(e.state) % dy_;
    const int row = lat_.row(k, u);
    const Vec3& p = lat_.node(k, u);
    const int lev = lat_.level(k, u);
    const int lu = k == 0 ? 0 : lev;
    const bool last = k + 1 == n_ - 1;
    const std::vector<double>& hn = h_[k + 1];
    const CostWeights& w = problem_.scenario().cost;
    for (int di = -ly_; di <= ly_; ++di) {
      const int trow = row + di;
      if (k > 0 && !lat_.turn_ok(k, u, row - (a - ly_), trow)) continue;
      if (last ? trow != lat_.row(n_ - 1, 0) : (trow < lat_.row_min() || trow > lat_.row_max())) {
        continue;
      }
      const int lowest = line(k, row, di)[lu];
      if (lowest == none_) continue;
      Column& there = column(k + 1, trow);
      const std::size_t a_off = static_cast<std::size_t>(di + ly_) * (last ? 1 : levels_);
      for (int dj = std::max(-lz_, lowest - lev); dj <= lz_; ++dj) {
        const int v = lat_.node_at(k + 1, trow, lev + dj);
        if (v < 0) continue;
        const std::size_t ts = a_off + (last ? 0 : lev + dj);
        if (there.closed[ts]) continue;
        const double cand = e.g + segment_cost(p, lat_.node(k + 1, v), w);
        if (!(cand < there.g[ts])) continue;
        if (!edge_ok(k, u, lat_.decision(di, dj), lowest)) continue;
        there.g[ts] = cand;
        there.parent[ts] = e.state;
        push({cand + hn[v] * kHeuristicShrink, cand, static_cast<std::uint32_t>(k + 1),
              static_cast<std::uint32_t>(v * dy_ + di + ly_)});
      }
    }
  }

  void push(const OpenEntry& e) {
    open_.push(e);
    ++pushes_;
  }

  void report_depth(int k, const PlanRequest& request) {
    if (k <= deepest_) return;
    deepest_ = k;
    if (request.progress) {
      request.progress(static_cast<double>(k) / (n_ - 1),
                       "astar: plane " + std::to_string(k) + " of " + std::to_string(n_ - 1));
    }
  }

  // Lowest clear target level per source level of line (k, row, di), computed on first use.
  const std::vector<int>& line(int k, int row, int di) {
    std::vector<int>& l =
        lines_[k][static_cast<std::size_t>(row - lat_.row_min()) * dy_ + di + ly_];
    if (l.empty()) {
      samples_ += checker_.lowest_clear_levels(k, row, di, l);
      ++lines_scanned_;
    }
    return l;
  }

  // Certified edges cost a certificate each; an edge is relaxed once per incoming offset of its
  // source, so the verdicts are kept.
  bool edge_ok(int k, int u, int d, int lowest) {
    double cost = 0.0;
    if (!lat_.certified_edges()) {
      ++edge_checks_;
      return checker_.check(k, u, d, lowest, cost) == EdgeStatus::ok;
    }
    const std::uint64_t key =
        (static_cast<std::uint64_t>(k) * rows_ * levels_ + u) * lat_.decisions() + d;
    auto it = certified_memo_.find(key);
    if (it != certified_memo_.end()) return it->second;
    ++edge_checks_;
    const bool ok = checker_.check(k, u, d, lowest, cost) == EdgeStatus::ok;
    certified_memo_.emplace(key, ok);
    return ok;
  }

  Column& column(int k, int row) {
    const bool endpoint = k == 0 || k == n_ - 1;
    std::unique_ptr<Column>& c = columns_[k][endpoint ? 0 : row - lat_.row_min()];
    if (!c) {
      c = std::make_unique<Column>();
      const std::size_t size = static_cast<std::size_t>(endpoint ? 1 : levels_) * dy_;
      c->g.assign(size, kInf);
      c->parent.assign(size, 0);
      c->closed.assign(size, 0);
      states_allocated_ += static_cast<long>(size);
    }
    return *c;
  }

  std::size_t slot(int k, int u, int a) const {
    const bool endpoint = k == 0 || k == n_ - 1;
    const int lu = endpoint ? 0 : lat_.level(k, u);
    return static_cast<std::size_t>(a) * (endpoint ? 1 : levels_) + lu;
  }

  const Problem& problem_;
  const Lattice& lat_;
  const EdgeChecker checker_;
  const std::vector<std::vector<double>> h_;
  const int n_, ly_, lz_, dy_, levels_, rows_, none_;
  // Memo of lines: [k][(row - row_min) * dy + di + ly], empty until first needed.
  std::vector<std::vector<std::vector<int>>> lines_;
  std::unordered_map<std::uint64_t, bool> certified_memo_;
  std::vector<std::vector<std::unique_ptr<Column>>> columns_;
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenOrder> open_;
  std::vector<long> closed_per_plane_;
  std::uint32_t goal_state_ = 0;
  int deepest_ = 0;
  bool budget_hit_ = false;
  long lines_scanned_ = 0, samples_ = 0, edge_checks_ = 0, states_allocated_ = 0;
  long expansions_ = 0, pushes_ = 0;
};

}  // namespace

PlanStep AstarPlanner::solve(const Problem& problem, const PlanRequest& request,
                             const Deadline& deadline) const {
  PlanStep result;
  const Lattice& lat = problem.lattice_geometry();
  const int n = lat.planes();
  const int dy = 2 * lat.l_y() + 1;
  const int levels = lat.level_max() + 1;
  const int rows = lat.row_max() - lat.row_min() + 1;
  if (static_cast<double>(rows) * levels * dy >= 4294967295.0) {
    throw InputError("lattice",
                     std::to_string(rows) + " rows x " + std::to_string(levels) + " levels x " +
                         std::to_string(dy) + " row offsets",
                     "more states per plane than the best-first search indexes (2^32)");
  }
  // Every state, line memo and the bound, said before any of it is allocated (core/budget.hpp).
  MemoryEstimate need;
  need.add(1.0, static_cast<double>(astar_memory_bytes(n, rows, levels, lat.l_y())));
  check_memory(need, request.max_memory_bytes, "astar: state, line and cost-to-go tables",
               lattice_size_keys(problem.geo_frame() != nullptr));
  std::vector<std::vector<double>> h = cost_to_go_bound(problem, lat);
  const double bound_s = deadline.elapsed_s();

  AstarSearch search(problem, lat, std::move(h));
  const bool found = search.run(request, deadline);
  auto finish = [&](PlanStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    result.evaluations = search.edge_checks();
    result.details = search.details(bound_s);
  };
  if (search.budget_hit()) {
    finish(PlanStatus::budget_exhausted,
           "time limit of " + format_number(request.time_limit_s) + " s reached after " +
               std::to_string(search.expansions()) + " expansions (deepest plane " +
               std::to_string(search.deepest()) + " of " + std::to_string(n - 1) + ")");
    return result;
  }
  if (!found) {
    finish(PlanStatus::infeasible, search.diagnose());
    return result;
  }
  result.nodes = search.trace_back(result.own_cost);
  if (request.progress) request.progress(1.0, "astar: reached T");
  finish(PlanStatus::solved,
         "exact lattice optimum (best-first: " + std::to_string(search.expansions()) +
             " states expanded, " + std::to_string(search.edge_checks()) + " of " +
             std::to_string(lat.candidate_edges()) + " candidate edges checked, " +
             std::to_string(search.samples()) + " terrain samples)");
  return result;
}

}  // namespace uavplan
