// Exact DP over the lattice (paper eq. 8): f_{k+1}(v, a') = min over (u, a) of f_k(u, a) + v_k(u,
// v), where a is the row offset of the incoming segment. Carrying a makes the turning angle at u a
// function of the state and the decision, so the optimum is exact under every constraint. Ties
// keep the first candidate in node/decision order, so the result is deterministic.
#include "uavplan/planners/dp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

PlanStep DpPlanner::solve(const Problem& problem, const PlanRequest& request,
                          const Deadline& deadline) const {
  PlanStep result;
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const int ly = lat.l_y();
  const int dy = 2 * ly + 1;
  const int dcount = lat.decisions();
  constexpr double inf = Lattice::kInfinity;

  // f[k][u * dy + a]: cheapest cost from S to node u of plane k arriving with row offset a - ly.
  MemoryEstimate need;
  for (int k = 0; k < n; ++k)
    need.add(static_cast<double>(lat.plane_size(k)) * dy, sizeof(double) + sizeof(int));
  check_memory(need.add(n, 2 * sizeof(std::vector<double>)), request.max_memory_bytes,
               "dp: cost and back-pointer tables",
               lattice_size_keys(problem.geo_frame() != nullptr));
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
    if (request.progress) {
      request.progress(static_cast<double>(k + 1) / (n - 1),
                       "dp: plane " + std::to_string(k + 1) + " of " + std::to_string(n - 1));
    }
    if (deadline.passed()) {
      result.status = PlanStatus::budget_exhausted;
      result.message = "time limit of " + format_number(request.time_limit_s) +
                       " s reached after plane " + std::to_string(k + 1) + " of " +
                       std::to_string(n - 1);
      result.evaluations = relaxations;
      return result;
    }
    if (!any) {
      result.status = PlanStatus::infeasible;
      result.message = diagnose_unreachable(
          problem, lat, k + 1, fk, dy,
          [&lat](int kk, int uu, int dd) { return lat.edge_status(kk, uu, dd); });
      result.evaluations = relaxations;
      return result;
    }
  }

  int best = -1;
  for (int a = 0; a < dy; ++a) {
    if (f[n - 1][a] < inf && (best < 0 || f[n - 1][a] < f[n - 1][best])) best = a;
  }
  result.own_cost = f[n - 1][best];
  result.nodes.resize(n);
  int state = best;  // node 0 of the last plane
  for (int k = n - 1; k >= 0; --k) {
    result.nodes[k] = lat.node(k, state / dy);
    state = back[k][state];
  }
  result.status = PlanStatus::solved;
  result.message = "exact lattice optimum";
  result.evaluations = relaxations;
  result.details = {{"states", static_cast<long>(lat.stats().nodes) * dy},
                    {"relaxations", relaxations}};
  return result;
}

}  // namespace uavplan
