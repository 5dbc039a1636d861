// Proves, at the paper's full size where brute force is out of reach, that the lattice nodes
// are docs/problem.md section 4's grid and that DP is exact over them. Nodes: plane x, rows i * 5
// in [0, 100], levels j * 0.5 in [0, 6], S and T alone on their planes at their true coordinates
// with the nearest row and level. Optimum: a deliberately naive DP over (plane, node, previous
// row) that reads no lattice table but node coordinates, recomputes every edge from docs/problem.md
// section 3 (3-D length, climb over the horizontal length, clearance at m + 1 equally spaced
// samples with m = ceil(horizontal / 0.05), eq. 4) and every turning angle from the horizontal
// projections, must reach the DP planner's cost at n = 20 and n = 10.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/planners/dp_planner.hpp"

namespace {

using namespace uavplan;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

const Problem& paper(int n) {
  static const Problem p20 = Problem::build(Scenario::paper());
  static const Problem p10 = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    return Problem::build(s);
  }();
  return n == 20 ? p20 : p10;
}

// Docs/problem.md section 3 for one segment a -> b; skip_first / skip_last leave out S and T, which
// the placement rule puts clear.
struct DirectEdge {
  bool feasible = false;
  double cost = kInf;
};

DirectEdge direct_edge(const Problem& p, const Vec3& a, const Vec3& b, bool skip_first,
                       bool skip_last) {
  const Constraints& c = p.scenario().constraints;
  const CostWeights& w = p.scenario().cost;
  DirectEdge out;
  const double dx = b.x - a.x, dy = b.y - a.y, dz = b.z - a.z;
  const double horizontal = std::sqrt(dx * dx + dy * dy);
  const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (length < c.min_segment_km) return out;
  if (std::atan(std::abs(dz) / horizontal) * 180.0 / kPi > c.max_climb_deg) return out;
  const int m = std::max(1, static_cast<int>(std::ceil(horizontal / c.sampling_step_km)));
  for (int s = skip_first ? 1 : 0; s <= (skip_last ? m - 1 : m); ++s) {
    const double t = static_cast<double>(s) / m;
    const double ground = p.terrain().height_km(a.x + dx * t, a.y + dy * t);
    const double margin = a.z + dz * t - (ground + c.clearance_km);
    if (margin < 0.0) return out;
  }
  out.feasible = true;
  out.cost = w.w1 * length * length + w.w2 * (a.z + b.z) / 2.0;
  return out;
}

TEST(LatticeReference, NodesAreTheSpecGrid) {
  const Problem& p = paper(20);
  const Lattice& lat = p.lattice();
  ASSERT_EQ(lat.planes(), 20);
  // S: nearest row round(5.4 / 5) = 1, level 2.0 / 0.5 = 4; T: row round(19.88) = 20, level 1.
  ASSERT_EQ(lat.plane_size(0), 1);
  ASSERT_EQ(lat.plane_size(19), 1);
  EXPECT_EQ(lat.row(0, 0), 1);
  EXPECT_EQ(lat.level(0, 0), 4);
  EXPECT_EQ(lat.row(19, 0), 20);
  EXPECT_EQ(lat.level(19, 0), 1);
  EXPECT_NEAR(lat.node(0, 0).y, 5.4, 1e-12);
  EXPECT_NEAR(lat.node(19, 0).y, 99.4, 1e-12);
  EXPECT_NEAR(lat.node(0, 0).z, 2.0, 1e-12);
  EXPECT_NEAR(lat.node(19, 0).z, 0.5, 1e-12);
  for (int k = 1; k < 19; ++k) {
    EXPECT_EQ(lat.plane_size(k), 21 * 13) << k;  // rows 0..20, levels 0..12
    std::vector<int> seen(21 * 13, 0);
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const Vec3& v = lat.node(k, u);
      const int i = lat.row(k, u), j = lat.level(k, u);
      ASSERT_TRUE(i >= 0 && i <= 20 && j >= 0 && j <= 12) << k << " " << u;
      ++seen[i * 13 + j];
      EXPECT_NEAR(v.x, 2.4 + k * 97.0 / 19.0, 1e-9);
      EXPECT_NEAR(v.y, 5.0 * i, 1e-9);
      EXPECT_NEAR(v.z, 0.5 * j, 1e-9);
      EXPECT_EQ(lat.node_at(k, i, j), u);
      // Node clearance: z >= terrain + 0.2.
      const double margin = v.z - (p.terrain().height_km(v.x, v.y) + 0.2);
      if (std::abs(margin) > 1e-9) {
        EXPECT_EQ(lat.node_clear(k, u), margin > 0.0) << k << " " << u;
      }
    }
    for (int c : seen) EXPECT_EQ(c, 1);
  }
}

// The naive reference optimum: cost over states (plane k, node u, row of the node on plane
// k - 1), edges recomputed by direct_edge, turning angle from the horizontal projections.
double reference_optimum(const Problem& p) {
  const Lattice& lat = p.lattice();
  const int n = lat.planes(), ly = lat.l_y(), lz = lat.l_z(), w = 2 * ly + 1;
  const int nd = w * (2 * lz + 1);
  const double max_turn = p.scenario().constraints.max_turn_deg;
  const double h_y = p.scenario().lattice.h_y_km;
  auto turn_deg = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double ux = b.x - a.x, uy = b.y - a.y, vx = c.x - b.x, vy = c.y - b.y;
    const double cosine = (ux * vx + uy * vy) / (std::hypot(ux, uy) * std::hypot(vx, vy));
    return std::acos(std::max(-1.0, std::min(1.0, cosine))) * 180.0 / kPi;
  };
  // Edges first, once each: edge[k][u * nd + (di + ly) * (2 lz + 1) + (dj + lz)].
  std::vector<std::vector<DirectEdge>> edge(n - 1);
  std::vector<std::vector<int>> target(n - 1);
  for (int k = 0; k + 1 < n; ++k) {
    edge[k].resize(static_cast<std::size_t>(lat.plane_size(k)) * nd);
    target[k].assign(edge[k].size(), -1);
    for (int u = 0; u < lat.plane_size(k); ++u) {
      for (int di = -ly; di <= ly; ++di) {
        for (int dj = -lz; dj <= lz; ++dj) {
          const int v = lat.node_at(k + 1, lat.row(k, u) + di, lat.level(k, u) + dj);
          if (v < 0) continue;
          const std::size_t e =
              static_cast<std::size_t>(u) * nd + (di + ly) * (2 * lz + 1) + dj + lz;
          target[k][e] = v;
          edge[k][e] = direct_edge(p, lat.node(k, u), lat.node(k + 1, v), k == 0, k + 2 == n);
        }
      }
    }
  }
  // value[k][u * w + (row of the node on plane k - 1) - row(k, u) + ly]; S has one state.
  std::vector<std::vector<double>> value(n);
  for (int k = 0; k < n; ++k) {
    value[k].assign(static_cast<std::size_t>(lat.plane_size(k)) * w, kInf);
  }
  value[0][ly] = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const Vec3& a = lat.node(k, u);
      const int row = lat.row(k, u);
      for (int pr = 0; pr < w; ++pr) {
        const double base = value[k][u * w + pr];
        if (!std::isfinite(base)) continue;
        // The previous node's horizontal position: S, or plane k - 1 at its row.
        const Vec3 prev =
            k == 1 ? lat.node(0, 0) : Vec3{p.plane_x(k - 1), (row + pr - ly) * h_y, 0.0};
        for (int di = -ly; di <= ly; ++di) {
          for (int dj = -lz; dj <= lz; ++dj) {
            const std::size_t e =
                static_cast<std::size_t>(u) * nd + (di + ly) * (2 * lz + 1) + dj + lz;
            const int v = target[k][e];
            if (v < 0 || !edge[k][e].feasible) continue;
            if (k > 0 && turn_deg(prev, a, lat.node(k + 1, v)) > max_turn) continue;
            // On plane k + 1 the previous row is row(k, u).
            const int slot = row - lat.row(k + 1, v) + ly;
            double& slot_value = value[k + 1][v * w + slot];
            slot_value = std::min(slot_value, base + edge[k][e].cost);
          }
        }
      }
    }
  }
  double best = kInf;
  for (double v : value[n - 1]) best = std::min(best, v);
  return best;
}

TEST(LatticeReference, NaiveReferenceDpMatchesPlannerN20) {
  const Problem& p = paper(20);
  const double ref = reference_optimum(p);
  ASSERT_TRUE(std::isfinite(ref));
  const PlanResult r = DpPlanner{}.plan(p, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.cost(), ref, 1e-9);
}

TEST(LatticeReference, NaiveReferenceDpMatchesPlannerN10) {
  const Problem& p = paper(10);
  const double ref = reference_optimum(p);
  ASSERT_TRUE(std::isfinite(ref));
  const PlanResult r = DpPlanner{}.plan(p, PlanRequest{});
  ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
  EXPECT_NEAR(r.cost(), ref, 1e-9);
}

}  // namespace
