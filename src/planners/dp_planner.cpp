// Exact DP over the lattice (paper eq. 8): f_{k+1}(v, a') = min over (u, a) of f_k(u, a) + v_k(u,
// v), where a is the row offset of the incoming segment. Carrying a makes the turning angle at u a
// function of the state and the decision, so the optimum is exact under every constraint. Ties
// keep the first candidate in node/decision order, so the result is deterministic.
#include "uavplan/planners/dp_planner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "planners/detail/diagnose.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

namespace detail {

// Whether a segment steeper than any lattice move (a level change beyond l_z, within the
// aircraft's climb and dive limits) from a reachable node of plane k - 1 to a node of plane k
// passes every segment constraint (length, climb/dive, no-fly, clearance at the spec's samples,
// with the evaluator's primitives). True means the lattice's climb cap, not the terrain, is what
// closes plane k: a planner with finer levels or a larger lambda_z could pass. The turning angle
// is not considered (it needs the predecessor; the message says so).
bool steeper_move_passes(const Problem& problem, const Lattice& lat, int k,
                         const std::vector<double>& f_prev, int dy) {
  const Constraints& c = problem.scenario().constraints;
  const ClimbLimit climb(c);
  const std::vector<NoFlyCylinder>& cylinders = problem.scenario().threats.no_fly_cylinders;
  const bool first = k - 1 == 0, last = k == lat.planes() - 1;
  std::vector<double> ground;
  for (int u = 0; u < lat.plane_size(k - 1); ++u) {
    bool reachable = false;
    for (int a = 0; a < dy && !reachable; ++a) reachable = std::isfinite(f_prev[u * dy + a]);
    if (!reachable) continue;
    const Vec3& p = lat.node(k - 1, u);
    const int row = lat.row(k - 1, u), lev = lat.level(k - 1, u);
    for (int v = 0; v < lat.plane_size(k); ++v) {
      if (std::abs(lat.row(k, v) - row) > lat.l_y()) continue;
      if (std::abs(lat.level(k, v) - lev) <= lat.l_z()) continue;  // a lattice move: tabled
      if (!lat.node_clear(k, v)) continue;
      const Vec3& q = lat.node(k, v);
      if (distance(p, q) < c.min_segment_km || !climb.allows(p, q)) continue;
      if (!cylinders.empty() && first_cylinder_hit(p, q, cylinders) >= 0) continue;
      const int m = sample_intervals(horizontal_distance(p, q), c.sampling_step_km);
      terrain_profile(problem.terrain(), p.x, p.y, q.x, q.y, m, ground);
      bool clear = true;
      for (int s = first ? 1 : 0; s <= (last ? m - 1 : m) && clear; ++s) {
        clear = sample_altitude(p.z, q.z, s, m) >= ground[s] + c.clearance_km;
      }
      if (clear) return true;
    }
  }
  return false;
}

// Why plane `k` has no reachable state, in terms a pilot can act on: per constraint, how many
// nodes of the plane and how many candidate edges from the reachable states of plane k - 1 it
// removes, and the smallest change of clearance or z_max that would make the plane passable where
// one can be read off the lattice (spec: "no feasible trajectory: ..." with the reason). Lengths
// are printed in km, and also in metres for a geo-referenced scenario.
std::string diagnose_unreachable(const Problem& problem, const Lattice& lat, int k,
                                 const std::vector<double>& f_prev, int dy,
                                 const EdgeStatusFn& edge_status) {
  const Scenario& sc = problem.scenario();
  const Constraints& c = sc.constraints;
  const Terrain& terrain = problem.terrain();
  const bool geo = sc.geo.has_value();
  // Before any constraint: can the lattice's moves span S to T at all?
  const int last = lat.planes() - 1;
  // In 64 bits: rows span up to 2^32 and l_y * (n - 1) can exceed an int.
  const long long drow = std::llabs(static_cast<long long>(lat.row(last, 0)) - lat.row(0, 0));
  const long long dlevel = std::llabs(static_cast<long long>(lat.level(last, 0)) - lat.level(0, 0));
  const long long span_rows = static_cast<long long>(lat.l_y()) * last;
  const long long span_levels = static_cast<long long>(lat.l_z()) * last;
  if (drow > span_rows || dlevel > span_levels) {
    std::ostringstream os;
    os << "no feasible trajectory: T cannot be reached from S within the perturbation limits, "
          "whatever the terrain: "
       << last << " moves of at most l_y = " << lat.l_y() << " rows and l_z = " << lat.l_z()
       << " levels span " << span_rows << " rows and " << span_levels << " levels, but S and T are "
       << drow << " rows and " << dlevel
       << " levels apart (raise lattice.lambda_y / lambda_z or n).";
    return os.str();
  }
  auto len = [geo](double km) {
    std::ostringstream os;
    os << km << " km";
    if (geo) os << " (" << std::lround(km * 1000.0) << " m)";
    return os.str();
  };
  const std::string z_max_key = length_key(sc, LengthField::z_max);
  const std::string clearance_key = length_key(sc, LengthField::clearance);
  long clearance = 0, min_seg = 0, climb = 0, dive = 0, threat = 0, no_node = 0, turn = 0,
       pruned = 0;
  // Largest clearance that some candidate edge failing only clearance would still meet.
  double best_edge_clearance = -Lattice::kInfinity;
  std::vector<double> ground;
  const int ly = lat.l_y();
  for (int u = 0; u < lat.plane_size(k - 1); ++u) {
    bool reachable = false;
    for (int a = 0; a < dy; ++a) {
      if (!std::isfinite(f_prev[u * dy + a])) continue;
      reachable = true;
      for (int d = 0; d < lat.decisions(); ++d) {
        switch (edge_status(k - 1, u, d)) {
          case EdgeStatus::no_node:
            ++no_node;
            break;
          case EdgeStatus::pruned:
            ++pruned;
            break;
          case EdgeStatus::min_segment:
            ++min_seg;
            break;
          case EdgeStatus::max_climb:
            ++climb;
            break;
          case EdgeStatus::max_dive:
            ++dive;
            break;
          case EdgeStatus::threat:
            ++threat;
            break;
          case EdgeStatus::clearance:
            ++clearance;
            break;
          case EdgeStatus::ok: {
            const int row = lat.row(k - 1, u);
            if (k - 1 > 0 && !lat.turn_ok(k - 1, u, row - (a - ly), row + lat.decision_di(d))) {
              ++turn;
            }
            break;
          }
        }
      }
    }
    if (!reachable) continue;
    // Once per reachable node: the clearance each of its clearance-failed edges actually has.
    for (int d = 0; d < lat.decisions(); ++d) {
      if (edge_status(k - 1, u, d) != EdgeStatus::clearance) continue;
      const Vec3& p = lat.node(k - 1, u);
      const Vec3& q = lat.node(k, lat.edge_target(k - 1, u, d));
      const int m = sample_intervals(horizontal_distance(p, q), c.sampling_step_km);
      terrain_profile(terrain, p.x, p.y, q.x, q.y, m, ground);
      double worst = Lattice::kInfinity;
      const int s0 = k - 1 == 0 ? 1 : 0, s1 = k == lat.planes() - 1 ? m - 1 : m;
      for (int s = s0; s <= s1; ++s)
        worst = std::min(worst, sample_altitude(p.z, q.z, s, m) - ground[s]);
      best_edge_clearance = std::max(best_edge_clearance, worst);
    }
  }
  const bool is_target = k == lat.planes() - 1;
  const double h_z = sc.lattice.h_z_km;
  const double top = lat.level_max() * h_z;  // highest lattice level
  int below = 0, in_zone = 0;
  // Over the rows of the plane: the lowest level that clears the terrain, and the most
  // clearance the top level has.
  double zmax_needed = Lattice::kInfinity, clearance_possible = -Lattice::kInfinity;
  for (int v = 0; v < lat.plane_size(k); ++v) {
    const Vec3& p = lat.node(k, v);
    below += lat.node_clear(k, v) ? 0 : 1;
    for (const NoFlyCylinder& z : sc.threats.no_fly_cylinders) {
      const double dx = p.x - z.x_km, dy_ = p.y - z.y_km;
      if (dx * dx + dy_ * dy_ < z.radius_km * z.radius_km && p.z > z.floor_km &&
          p.z < z.ceiling_km) {
        ++in_zone;
        break;
      }
    }
    if (lat.level(k, v) == 0) {
      const double g = terrain.height_km(p.x, p.y);
      zmax_needed = std::min(zmax_needed, std::ceil((g + c.clearance_km) / h_z - 1e-9) * h_z);
      clearance_possible = std::max(clearance_possible, top - g);
    }
  }
  std::ostringstream os;
  os << "no feasible trajectory: " << (is_target ? "the target T" : "plane " + std::to_string(k))
     << " (x = " << problem.plane_x(k) << " km) cannot be reached. ";
  if (!is_target) {
    os << "Nodes of the plane: " << lat.plane_size(k) << "; terrain (below terrain + clearance "
       << len(c.clearance_km) << "): " << below
       << "; threats (inside a no-fly cylinder): " << in_zone << ". ";
  }
  os << "Candidate segments from the reachable nodes of plane " << (k - 1) << ": terrain "
     << clearance << ", threats " << threat << ", climb " << climb << ", dive " << dive << ", turn "
     << turn << ", min segment " << min_seg
     << ", outside the perturbation limits, altitude band or map edge " << no_node
     << ", into nodes from which T is out of reach within the perturbation limits " << pruned
     << ".";
  // The lattice's own limits first: when its steps cap the climb or dive below the aircraft's
  // and a steeper segment would pass, the steps are what closes the plane, not the terrain.
  const std::vector<LatticeCap>& caps = problem.lattice_caps();
  bool vertical_cap = false;
  for (const LatticeCap& cap : caps) vertical_cap |= cap.kind != LatticeCap::Kind::turn;
  const bool cap_binds = vertical_cap && steeper_move_passes(problem, lat, k, f_prev, dy);
  if (cap_binds) {
    os << " A segment steeper than the lattice's moves, within the aircraft's limits, would "
          "pass here (its turning angle not considered): the lattice settings, not the terrain, "
          "close this plane.";
  }
  for (const LatticeCap& cap : caps) {
    if (cap.kind == LatticeCap::Kind::turn || cap_binds) {
      os << " Note: " << cap.message << ".";
    }
  }
  // Smallest changes, where the tables give them.
  if (!cap_binds && !is_target && below == lat.plane_size(k) && std::isfinite(zmax_needed)) {
    os << " Every node of the plane is below terrain + clearance: " << z_max_key
       << " >= " << len(zmax_needed) << " (now " << len(c.z_max_km) << ")";
    if (clearance_possible >= 0.0)
      os << " or " << clearance_key << " <= " << len(clearance_possible);
    os << " would give it a clear node.";
  }
  if (!cap_binds && std::isfinite(best_edge_clearance) && best_edge_clearance >= 0.0 &&
      best_edge_clearance < c.clearance_km) {
    os << " " << clearance_key << " = " << len(best_edge_clearance) << " (now "
       << len(c.clearance_km)
       << ") would let a candidate segment pass the terrain check (its turning angle not "
          "considered).";
  }
  return os.str();
}

}  // namespace detail

PlanResult DpPlanner::plan(const Problem& problem, const PlanRequest& request) const {
  Stopwatch watch;
  PlanResult result = make_result(*this, request);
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
    if (watch.seconds() > request.time_limit_s) {
      result.status = PlanStatus::budget_exhausted;
      result.message = "time limit of " + format_number(request.time_limit_s) +
                       " s reached after plane " + std::to_string(k + 1) + " of " +
                       std::to_string(n - 1);
      result.evaluations = relaxations;
      result.wall_seconds = watch.seconds();
      return result;
    }
    if (!any) {
      result.status = PlanStatus::infeasible;
      result.message = detail::diagnose_unreachable(
          problem, lat, k + 1, fk, dy,
          [&lat](int kk, int uu, int dd) { return lat.edge_status(kk, uu, dd); });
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
