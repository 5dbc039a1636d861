// The infeasibility diagnosis (model/diagnosis.hpp): which constraint closes the first plane that
// no state reaches, counted over the candidate edges and nodes, with the smallest change of the
// scenario that would open it where the lattice shows one.
#include "uavplan/model/diagnosis.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <sstream>

#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

// Whether a segment steeper than any lattice move (a level change beyond l_z, within the
// aircraft's climb and dive limits) from a reachable node of plane k - 1 to a node of plane k
// passes every segment constraint (length, climb/dive, no-fly, clearance at the problem statement's
// samples, with the evaluator's primitives). True means the lattice's climb cap, not the terrain,
// is what closes plane k: a planner with finer levels or a larger lambda_z could pass. The turning
// angle is not considered (it needs the predecessor; the message says so).
namespace {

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
      const SampleRange samples = clearance_samples(first, last, m);
      for (int s = samples.first; s <= samples.last && clear; ++s) {
        clear = sample_altitude(p.z, q.z, s, m) >= ground[s] + c.clearance_km;
      }
      if (clear) return true;
    }
  }
  return false;
}

// The voids of unknown ground in the strip between planes k - 1 and k (the source sampled every
// half source cell, at most about 4e5 points), named for the message; empty when there are none.
std::string unknown_voids_between(const Problem& problem, int k) {
  const SourceRaster* src = problem.source_raster();
  if (src == nullptr || !src->has_voids() || problem.geo_raster_info().unknown_voids == 0)
    return "";
  const Extent e = problem.terrain().extent();
  const double x0 = problem.plane_x(k - 1), x1 = problem.plane_x(k);
  const double area = std::max(1e-9, (x1 - x0) * (e.y_max_km - e.y_min_km));
  const double step =
      std::max({0.5e-3 * problem.geo_raster_info().source_cell_m, 1e-3, std::sqrt(area / 4e5)});
  const int nx = static_cast<int>(std::ceil((x1 - x0) / step)) + 1;
  const int ny = static_cast<int>(std::ceil((e.y_max_km - e.y_min_km) / step)) + 1;
  std::vector<double> xs, ys, zs;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      xs.push_back(std::min(x1, x0 + i * step));
      ys.push_back(std::min(e.y_max_km, e.y_min_km + j * step));
    }
  }
  zs.resize(xs.size());
  std::vector<std::int32_t> ids(xs.size());
  src->sample(static_cast<int>(xs.size()), xs.data(), ys.data(), zs.data(), ids.data());
  std::set<std::int32_t> unknown;
  for (const std::int32_t id : ids) {
    if (id >= 0 && src->void_unknown(id)) unknown.insert(id);
  }
  std::ostringstream os;
  for (const std::int32_t id : unknown) {
    os << (os.tellp() > 0 ? "; " : "") << src->void_info(id).describe(id);
  }
  return os.str();
}

// Before any constraint: can the lattice's moves span S to T at all? Empty when they can.
std::string span_report(const Lattice& lat) {
  const int last = lat.planes() - 1;
  // In 64 bits: rows span up to 2^32 and l_y * (n - 1) can exceed an int.
  const long long drow = std::llabs(static_cast<long long>(lat.row(last, 0)) - lat.row(0, 0));
  const long long dlevel = std::llabs(static_cast<long long>(lat.level(last, 0)) - lat.level(0, 0));
  const long long span_rows = static_cast<long long>(lat.l_y()) * last;
  const long long span_levels = static_cast<long long>(lat.l_z()) * last;
  if (drow <= span_rows && dlevel <= span_levels) return {};
  std::ostringstream os;
  os << "no feasible trajectory: T cannot be reached from S within the perturbation limits, "
        "whatever the terrain: "
     << last << " moves of at most l_y = " << lat.l_y() << " rows and l_z = " << lat.l_z()
     << " levels span " << span_rows << " rows and " << span_levels << " levels, but S and T are "
     << drow << " rows and " << dlevel << " levels apart (raise lattice.lambda_y / lambda_z or n).";
  return os.str();
}

// Per reason, the candidate edges from the reachable states of plane k - 1 it removes.
struct EdgeCounts {
  long clearance = 0, min_seg = 0, climb = 0, dive = 0, threat = 0, no_node = 0, turn = 0,
       pruned = 0, ceiling = 0, corner = 0;
  // Largest clearance that some candidate edge failing only clearance would still meet.
  double best_edge_clearance = -Lattice::kInfinity;
};

void count_edge(EdgeCounts& n, EdgeStatus status, const Lattice& lat, int k, int u, int a, int d) {
  switch (status) {
    case EdgeStatus::no_node:
      ++n.no_node;
      break;
    case EdgeStatus::pruned:
      ++n.pruned;
      break;
    case EdgeStatus::min_segment:
      ++n.min_seg;
      break;
    case EdgeStatus::max_climb:
      ++n.climb;
      break;
    case EdgeStatus::max_dive:
      ++n.dive;
      break;
    case EdgeStatus::threat:
      ++n.threat;
      break;
    case EdgeStatus::clearance:
      ++n.clearance;
      break;
    case EdgeStatus::ceiling:
      ++n.ceiling;
      break;
    case EdgeStatus::corner:
      ++n.corner;
      break;
    case EdgeStatus::ok: {
      const int row = lat.row(k - 1, u), ly = lat.l_y();
      if (k - 1 > 0 && !lat.turn_ok(k - 1, u, row - (a - ly), row + lat.decision_di(d))) ++n.turn;
      break;
    }
  }
}

EdgeCounts count_edges(const Problem& problem, const Lattice& lat, int k,
                       const std::vector<double>& f_prev, int dy, const EdgeStatusFn& edge_status) {
  const Constraints& c = problem.scenario().constraints;
  EdgeCounts n;
  std::vector<double> ground;
  for (int u = 0; u < lat.plane_size(k - 1); ++u) {
    bool reachable = false;
    for (int a = 0; a < dy; ++a) {
      if (!std::isfinite(f_prev[u * dy + a])) continue;
      reachable = true;
      for (int d = 0; d < lat.decisions(); ++d)
        count_edge(n, edge_status(k - 1, u, d), lat, k, u, a, d);
    }
    if (!reachable) continue;
    // Once per reachable node: the clearance each of its clearance-failed edges actually has.
    for (int d = 0; d < lat.decisions(); ++d) {
      if (edge_status(k - 1, u, d) != EdgeStatus::clearance) continue;
      const Vec3& p = lat.node(k - 1, u);
      const Vec3& q = lat.node(k, lat.edge_target(k - 1, u, d));
      const int m = sample_intervals(horizontal_distance(p, q), c.sampling_step_km);
      terrain_profile(problem.terrain(), p.x, p.y, q.x, q.y, m, ground);
      double worst = Lattice::kInfinity;
      const SampleRange samples = clearance_samples(k - 1 == 0, k == lat.planes() - 1, m);
      for (int s = samples.first; s <= samples.last; ++s)
        worst = std::min(worst, sample_altitude(p.z, q.z, s, m) - ground[s]);
      n.best_edge_clearance = std::max(n.best_edge_clearance, worst);
    }
  }
  return n;
}

// Over the nodes of plane k: how many lie below terrain + clearance or inside a cylinder; over its
// rows, the lowest level that clears the terrain and the most clearance the top level has.
struct PlaneCounts {
  int below = 0, in_zone = 0;
  double zmax_needed = Lattice::kInfinity, clearance_possible = -Lattice::kInfinity;
};

PlaneCounts count_plane(const Problem& problem, const Lattice& lat, int k) {
  const Scenario& sc = problem.scenario();
  const Constraints& c = sc.constraints;
  const double h_z = sc.lattice.h_z_km;
  const double top = lat.level_max() * h_z;  // highest lattice level
  PlaneCounts n;
  for (int v = 0; v < lat.plane_size(k); ++v) {
    const Vec3& p = lat.node(k, v);
    n.below += lat.node_clear(k, v) ? 0 : 1;
    for (const NoFlyCylinder& z : sc.threats.no_fly_cylinders) {
      const double dx = p.x - z.x_km, dy_ = p.y - z.y_km;
      if (dx * dx + dy_ * dy_ < z.radius_km * z.radius_km && p.z > z.floor_km &&
          p.z < z.ceiling_km) {
        ++n.in_zone;
        break;
      }
    }
    if (lat.level(k, v) == 0) {
      const double g = problem.terrain().height_km(p.x, p.y);
      n.zmax_needed = std::min(n.zmax_needed, std::ceil((g + c.clearance_km) / h_z - 1e-9) * h_z);
      n.clearance_possible = std::max(n.clearance_possible, top - g);
    }
  }
  return n;
}

}  // namespace

// Why plane `k` has no reachable state, in terms a pilot can act on: per constraint, how many
// nodes of the plane and how many candidate edges from the reachable states of plane k - 1 it
// removes, and the smallest change of clearance or z_max that would make the plane passable where
// one can be read off the lattice (problem statement: "no feasible trajectory: ..." with the
// reason). Lengths are printed in km, and also in metres for a geo-referenced scenario.
std::string diagnose_unreachable(const Problem& problem, const Lattice& lat, int k,
                                 const std::vector<double>& f_prev, int dy,
                                 const EdgeStatusFn& edge_status) {
  if (std::string span = span_report(lat); !span.empty()) return span;
  const Scenario& sc = problem.scenario();
  const Constraints& c = sc.constraints;
  const bool geo = sc.geo.has_value();
  auto len = [geo](double km) {
    std::ostringstream os;
    os << km << " km";
    if (geo) os << " (" << std::lround(km * 1000.0) << " m)";
    return os.str();
  };
  const EdgeCounts e = count_edges(problem, lat, k, f_prev, dy, edge_status);
  const PlaneCounts pc = count_plane(problem, lat, k);
  const bool is_target = k == lat.planes() - 1;
  std::ostringstream os;
  os << "no feasible trajectory: " << (is_target ? "the target T" : "plane " + std::to_string(k))
     << " (x = " << problem.plane_x(k) << " km) cannot be reached. ";
  if (!is_target) {
    os << "Nodes of the plane: " << lat.plane_size(k) << "; terrain (below terrain + clearance "
       << len(c.clearance_km) << "): " << pc.below
       << "; threats (inside a no-fly cylinder): " << pc.in_zone << ". ";
  }
  os << "Candidate segments from the reachable nodes of plane " << (k - 1) << ": terrain "
     << e.clearance << ", threats " << e.threat << ", climb " << e.climb << ", dive " << e.dive
     << ", turn " << e.turn << ", min segment " << e.min_seg
     << ", outside the perturbation limits, altitude band or map edge " << e.no_node
     << ", into nodes from which T is out of reach within the perturbation limits " << e.pruned;
  if (c.max_agl_km) {
    os << ", above the ceiling (constraints.max_agl_m less constraints.dem_error_m, "
       << len(*c.max_agl_km) << " above ground) " << e.ceiling;
  }
  if (c.flight) {
    os << ", a corner as flown (vehicle.flight, radius " << len(c.flight->radius_km)
       << ") not clear near an end " << e.corner;
  }
  os << ".";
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
  if (const std::string voids = unknown_voids_between(problem, k); !voids.empty()) {
    os << " Unknown ground between planes " << (k - 1) << " and " << k << ": " << voids
       << "; no leg may touch a void whose ground is unknown: state an upper bound of it with "
          "terrain.void_ground_max_m or terrain.void_rim_allowance_m.";
  }
  // Smallest changes, where the tables give them.
  const std::string clearance_key = length_key(sc, LengthField::clearance);
  if (!cap_binds && !is_target && pc.below == lat.plane_size(k) && std::isfinite(pc.zmax_needed)) {
    os << " Every node of the plane is below terrain + clearance: "
       << length_key(sc, LengthField::z_max) << " >= " << len(pc.zmax_needed) << " (now "
       << len(c.z_max_km) << ")";
    if (pc.clearance_possible >= 0.0)
      os << " or " << clearance_key << " <= " << len(pc.clearance_possible);
    os << " would give it a clear node.";
  }
  if (!cap_binds && std::isfinite(e.best_edge_clearance) && e.best_edge_clearance >= 0.0 &&
      e.best_edge_clearance < c.clearance_km) {
    os << " " << clearance_key << " = " << len(e.best_edge_clearance) << " (now "
       << len(c.clearance_km)
       << ") would let a candidate segment pass the terrain check (its turning angle not "
          "considered).";
  }
  return os.str();
}

std::string diagnose_infeasible(const Problem& problem) {
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const int ly = lat.l_y();
  const int dy = 2 * ly + 1;
  // reach[u * dy + a]: 0 when node u of plane k is reached arriving with row offset a - ly, as
  // the DP's finite f_k (diagnose_unreachable reads finiteness only).
  std::vector<double> reach(static_cast<std::size_t>(lat.plane_size(0)) * dy, Lattice::kInfinity);
  reach[ly] = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    std::vector<double> next(static_cast<std::size_t>(lat.plane_size(k + 1)) * dy,
                             Lattice::kInfinity);
    bool any = false;
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const int row = lat.row(k, u);
      for (int a = 0; a < dy; ++a) {
        if (reach[u * dy + a] == Lattice::kInfinity) continue;
        for (int d = 0; d < lat.decisions(); ++d) {
          if (lat.edge_cost(k, u, d) == Lattice::kInfinity) continue;
          const int di = lat.decision_di(d);
          if (k > 0 && !lat.turn_ok(k, u, row - (a - ly), row + di)) continue;
          next[lat.edge_target(k, u, d) * dy + (di + ly)] = 0.0;
          any = true;
        }
      }
    }
    if (!any) {
      return diagnose_unreachable(problem, lat, k + 1, reach, dy, [&lat](int kk, int uu, int dd) {
        return lat.edge_status(kk, uu, dd);
      });
    }
    reach.swap(next);
  }
  return "no feasible trajectory found, although the lattice has a path from S to T under the "
         "edge and turn limits (the planner missed it)";
}

}  // namespace uavplan
