// Exact DP over the lattice (paper eq. 8): f_{k+1}(v, a') = min over (u, a) of f_k(u, a) + v_k(u, v),
// where a is the row offset of the incoming segment. Carrying a makes the turning angle at u a
// function of the state and the decision, so the optimum is exact under every constraint. Ties
// keep the first candidate in node/decision order, so the result is deterministic.
#include "uavplan/planners/dp_planner.hpp"

#include <cmath>
#include <sstream>

#include "uavplan/core/timer.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

namespace {

// Why plane `k` has no reachable state, counted over the edges leaving reachable states of
// plane k - 1 (spec: "no feasible trajectory: ..." with the reason).
std::string diagnose(const Problem& problem, const Lattice& lat, int k,
                     const std::vector<double>& f_prev, int dy) {
  long clearance = 0, min_seg = 0, climb = 0, no_node = 0, turn = 0;
  const int ly = lat.l_y();
  for (int u = 0; u < lat.plane_size(k - 1); ++u) {
    for (int a = 0; a < dy; ++a) {
      if (!std::isfinite(f_prev[u * dy + a])) continue;
      for (int d = 0; d < lat.decisions(); ++d) {
        switch (lat.edge_status(k - 1, u, d)) {
          case EdgeStatus::no_node: ++no_node; break;
          case EdgeStatus::min_segment: ++min_seg; break;
          case EdgeStatus::max_climb: ++climb; break;
          case EdgeStatus::clearance: ++clearance; break;
          case EdgeStatus::ok: {
            const int row = lat.row(k - 1, u);
            if (k - 1 > 0 &&
                !lat.turn_ok(k - 1, u, row - (a - ly), row + lat.decision_di(d))) {
              ++turn;
            }
            break;
          }
        }
      }
    }
  }
  int below = 0;
  for (int v = 0; v < lat.plane_size(k); ++v) below += lat.node_clear(k, v) ? 0 : 1;
  std::ostringstream os;
  const bool is_target = k == lat.planes() - 1;
  os << "no feasible trajectory: " << (is_target ? "the target T" : "plane " + std::to_string(k))
     << " (x = " << problem.plane_x(k) << " km) cannot be reached. ";
  if (!is_target) {
    os << below << " of " << lat.plane_size(k) << " nodes lie below terrain + clearance ("
       << problem.scenario().constraints.clearance_km << " km) or z_max; ";
  }
  os << "Of the candidate segments from the reachable nodes of plane " << (k - 1) << ": "
     << clearance << " fail clearance along the segment, " << min_seg
     << " are shorter than L_min, " << climb << " exceed the climb/dive angle, " << turn
     << " exceed the turning angle";
  if (no_node > 0) os << ", " << no_node << " leave the lattice (map edge or altitude band)";
  return os.str();
}

}  // namespace

PlanResult DpPlanner::plan(const Problem& problem, const PlanRequest& request) const {
  Stopwatch watch;
  PlanResult result;
  result.planner = name();
  result.options = options_json();
  result.seed = request.seed;
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const int ly = lat.l_y();
  const int dy = 2 * ly + 1;
  const int dcount = lat.decisions();
  constexpr double inf = Lattice::kInfinity;

  // f[k][u * dy + a]: cheapest cost from S to node u of plane k arriving with row offset a - ly.
  std::vector<std::vector<double>> f(n);
  std::vector<std::vector<int>> back(n);
  for (int k = 0; k < n; ++k) {
    f[k].assign(static_cast<std::size_t>(lat.plane_size(k)) * dy, inf);
    back[k].assign(f[k].size(), -1);
  }
  f[0][ly] = 0.0;
  long relaxations = 0;
  for (int k = 0; k + 1 < n; ++k) {
    const std::vector<double>& fk = f[k];
    std::vector<double>& fn = f[k + 1];
    std::vector<int>& bn = back[k + 1];
    bool any = false;
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const int row = lat.row(k, u);
      for (int a = 0; a < dy; ++a) {
        const double val = fk[u * dy + a];
        if (val == inf) continue;
        for (int d = 0; d < dcount; ++d) {
          const double c = lat.edge_cost(k, u, d);
          if (c == inf) continue;
          const int di = lat.decision_di(d);
          if (k > 0 && !lat.turn_ok(k, u, row - (a - ly), row + di)) continue;
          ++relaxations;
          const int idx = lat.edge_target(k, u, d) * dy + (di + ly);
          const double cand = val + c;
          if (cand < fn[idx]) {
            fn[idx] = cand;
            bn[idx] = u * dy + a;
            any = true;
          }
        }
      }
    }
    if (watch.seconds() > request.time_limit_s) {
      result.status = PlanStatus::budget_exhausted;
      result.message = "time limit of " + std::to_string(request.time_limit_s) +
                       " s reached after plane " + std::to_string(k + 1) + " of " +
                       std::to_string(n - 1);
      result.evaluations = relaxations;
      result.wall_seconds = watch.seconds();
      return result;
    }
    if (!any) {
      result.status = PlanStatus::infeasible;
      result.message = diagnose(problem, lat, k + 1, fk, dy);
      result.evaluations = relaxations;
      result.wall_seconds = watch.seconds();
      return result;
    }
  }

  int best = -1;
  for (int a = 0; a < dy; ++a) {
    if (f[n - 1][a] < inf && (best < 0 || f[n - 1][a] < f[n - 1][best])) best = a;
  }
  result.cost = f[n - 1][best];
  result.nodes.resize(n);
  int state = best;  // node 0 of the last plane
  for (int k = n - 1; k >= 0; --k) {
    result.nodes[k] = lat.node(k, state / dy);
    state = back[k][state];
  }
  result.status = PlanStatus::solved;
  result.message = "exact lattice optimum";
  result.evaluations = relaxations;
  result.wall_seconds = watch.seconds();
  result.details = {{"states", static_cast<long>(lat.stats().nodes) * dy},
                    {"relaxations", relaxations}};
  finalize_result(problem, result);
  return result;
}

}  // namespace uavplan
