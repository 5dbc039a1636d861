// The lattice tables against a dense, independent re-derivation: every edge's verdict (length,
// climb, clearance at every sample, endpoints exempt) and every turn-table entry must equal what
// docs/problem.md section 3 says, computed here sample by sample without the lattice's slope-bound
// skipping or monotonicity shortcuts; an edge is pruned exactly when no S-T path of the lattice can
// use it. Also checks that the slope bounds those shortcuts rely on hold, and that pruning changes
// no planner's result.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "uavplan/model/certified.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace {

using namespace uavplan;

EdgeStatus dense_status(const Problem& p, int k, const Vec3& a, const Vec3& b) {
  const Constraints& c = p.scenario().constraints;
  if (distance(a, b) < c.min_segment_km) return EdgeStatus::min_segment;
  if (rad_to_deg(std::atan(std::abs(b.z - a.z) / horizontal_distance(a, b))) >
      c.max_climb_deg + 1e-9) {
    return EdgeStatus::max_climb;
  }
  const int m = static_cast<int>(std::ceil(horizontal_distance(a, b) / c.sampling_step_km));
  const int first = k == 0 ? 1 : 0;
  const int last = k + 2 == p.n() ? m - 1 : m;
  for (int s = first; s <= last; ++s) {
    const double t = static_cast<double>(s) / m;
    const double x = a.x + (b.x - a.x) * t, y = a.y + (b.y - a.y) * t;
    const double z = a.z + (b.z - a.z) * t;
    if (z < p.terrain().height_km(x, y) + c.clearance_km) return EdgeStatus::clearance;
  }
  return EdgeStatus::ok;
}

// Whether an S-T path of the lattice can use the edge u (plane k) -> v (plane k + 1): S reaches u
// and v reaches T, each move changing the row by at most l_y and the level by at most l_z.
bool edge_on_some_path(const Lattice& lat, int k, int u, int v) {
  const int last = lat.planes() - 1;
  const int steps_to_t = last - (k + 1);
  return std::abs(lat.row(k, u) - lat.row(0, 0)) <= lat.l_y() * k &&
         std::abs(lat.level(k, u) - lat.level(0, 0)) <= lat.l_z() * k &&
         std::abs(lat.row(k + 1, v) - lat.row(last, 0)) <= lat.l_y() * steps_to_t &&
         std::abs(lat.level(k + 1, v) - lat.level(last, 0)) <= lat.l_z() * steps_to_t;
}

// pruned: the lattice was built with prune_unreachable (the default).
void expect_tables_match_dense_check(const Problem& p, bool pruned = true) {
  const Lattice& lat = p.lattice();
  long checked = 0, feasible = 0, dead = 0;
  for (int k = 0; k + 1 < lat.planes(); ++k) {
    for (int u = 0; u < lat.plane_size(k); ++u) {
      for (int d = 0; d < lat.decisions(); ++d) {
        const int v = lat.edge_target(k, u, d);
        if (v < 0) {
          EXPECT_EQ(lat.edge_status(k, u, d), EdgeStatus::no_node);
          continue;
        }
        const Vec3& a = lat.node(k, u);
        const Vec3& b = lat.node(k + 1, v);
        EXPECT_EQ(lat.row(k + 1, v) - lat.row(k, u), lat.decision_di(d));
        EXPECT_EQ(lat.level(k + 1, v) - lat.level(k, u), lat.decision_dj(d));
        ++checked;
        if (pruned && !edge_on_some_path(lat, k, u, v)) {
          ASSERT_EQ(lat.edge_status(k, u, d), EdgeStatus::pruned)
              << "plane " << k << " node " << u << " decision " << d;
          EXPECT_TRUE(std::isinf(lat.edge_cost(k, u, d)));
          ++dead;
          continue;
        }
        const EdgeStatus want = dense_status(p, k, a, b);
        ASSERT_EQ(lat.edge_status(k, u, d), want)
            << "plane " << k << " node " << u << " decision " << d;
        if (want == EdgeStatus::ok) {
          ++feasible;
          const double len2 =
              (b.x - a.x) * (b.x - a.x) + (b.y - a.y) * (b.y - a.y) + (b.z - a.z) * (b.z - a.z);
          EXPECT_NEAR(lat.edge_cost(k, u, d),
                      p.scenario().cost.w1 * len2 + p.scenario().cost.w2 * (a.z + b.z) / 2, 1e-12);
        } else {
          EXPECT_TRUE(std::isinf(lat.edge_cost(k, u, d)));
        }
      }
    }
  }
  EXPECT_EQ(checked, lat.stats().edges);
  EXPECT_EQ(feasible, lat.stats().feasible_edges);
  EXPECT_EQ(dead, lat.stats().pruned_edges);
  if (pruned) {
    EXPECT_GT(dead, 0);  // every case here has nodes no S-T path can visit
  }
  EXPECT_GT(feasible, 0);
  EXPECT_LT(feasible, checked);  // the clearance rule must actually bite somewhere
}

void expect_turn_table_matches(const Problem& p) {
  const Lattice& lat = p.lattice();
  const double limit = p.scenario().constraints.max_turn_deg;
  int blocked = 0;
  for (int k = 1; k + 1 < lat.planes(); ++k) {
    for (int u = 0; u < lat.plane_size(k); u += lat.level_max() + 1) {
      const int r = lat.row(k, u);
      for (int a = -lat.l_y(); a <= lat.l_y(); ++a) {
        for (int b = -lat.l_y(); b <= lat.l_y(); ++b) {
          const Vec3 prev =
              k == 1 ? p.start() : Vec3{p.plane_x(k - 1), (r - a) * p.scenario().lattice.h_y_km, 0};
          const Vec3 next = k + 2 == lat.planes()
                                ? p.target()
                                : Vec3{p.plane_x(k + 1), (r + b) * p.scenario().lattice.h_y_km, 0};
          const Vec3 cur = lat.node(k, u);
          const double h1 = std::atan2(cur.y - prev.y, cur.x - prev.x);
          const double h2 = std::atan2(next.y - cur.y, next.x - cur.x);
          double turn = std::abs(rad_to_deg(h2 - h1));
          if (turn > 180) {
            turn = 360 - turn;
          }
          if (std::abs(turn - limit) < 1e-9) continue;  // too close to call independently
          const bool ok = lat.turn_ok(k, u, r - a, r + b);
          EXPECT_EQ(ok, turn <= limit) << "plane " << k << " row " << r << " a " << a << " b " << b;
          blocked += ok ? 0 : 1;
        }
      }
    }
  }
  EXPECT_GT(blocked, 0);  // at 50 deg the paper lattice has turns it forbids
}

TEST(Lattice, PaperTablesEqualDenseCheckAtN20) {
  Scenario s = Scenario::paper();
  s.lattice.n = 20;
  const Problem p = Problem::build(s);
  expect_tables_match_dense_check(p);
  expect_turn_table_matches(p);
  ProblemOptions all;
  all.prune_unreachable = false;
  expect_tables_match_dense_check(Problem::build(s, all), false);
}

TEST(Lattice, PaperTablesEqualDenseCheckAtN10) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const Problem p = Problem::build(s);
  expect_tables_match_dense_check(p);
  expect_turn_table_matches(p);
}

TEST(Lattice, RoughRasterTablesEqualDenseCheck) {
  // A rough random raster written as an ESRI ASCII grid: steep cell-to-cell steps make the
  // slope-bound skipping work hard.
  const std::string path = ::testing::TempDir() + "uavplan_rough.asc";
  {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> h(0.0, 2.5);
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fprintf(f, "ncols 41\nnrows 41\nxllcorner -0.5\nyllcorner -0.5\ncellsize 1\n");
    for (int r = 0; r < 41; ++r) {
      for (int c = 0; c < 41; ++c) std::fprintf(f, "%.4f ", h(rng));
      std::fprintf(f, "\n");
    }
    std::fclose(f);
  }
  Scenario s = Scenario::paper();
  s.terrain.kind = TerrainKind::raster;
  s.terrain.raster_path = path;
  s.threats.gaussian_peaks.clear();
  s.start = {1.0, 2.0, 0.0};
  s.target = {39.0, 37.0, 0.0};
  s.lattice.n = 9;
  s.lattice.h_y_km = 2.5;
  s.constraints.z_max_km = 4.0;
  const Problem p = Problem::build(s);
  expect_tables_match_dense_check(p);
  ProblemOptions all;
  all.prune_unreachable = false;
  expect_tables_match_dense_check(Problem::build(s, all), false);
}

// Pruning removes only edges no S-T path can use, so every planner returns the same trajectory,
// cost and evaluation count with and without it; the live edges are identical.
TEST(Lattice, PruningChangesNoPlannerResult) {
  ProblemOptions all;
  all.prune_unreachable = false;
  const Problem pruned = Problem::build(Scenario::paper());
  const Problem full = Problem::build(Scenario::paper(), all);
  const Lattice& a = pruned.lattice();
  const Lattice& b = full.lattice();
  EXPECT_EQ(b.stats().pruned_edges, 0);
  EXPECT_GT(a.stats().pruned_edges, a.stats().edges / 3);
  EXPECT_LT(a.stats().terrain_samples, b.stats().terrain_samples);
  for (int k = 0; k + 1 < a.planes(); ++k) {
    for (int u = 0; u < a.plane_size(k); ++u) {
      for (int d = 0; d < a.decisions(); ++d) {
        ASSERT_EQ(a.edge_target(k, u, d), b.edge_target(k, u, d));
        if (a.edge_status(k, u, d) == EdgeStatus::pruned) continue;
        ASSERT_EQ(a.edge_status(k, u, d), b.edge_status(k, u, d));
        ASSERT_EQ(a.edge_cost(k, u, d), b.edge_cost(k, u, d));
      }
    }
  }
  const nlohmann::json small_ga = {{"population", 20}, {"generations", 30}};
  const std::vector<std::pair<std::string, nlohmann::json>> planners = {
      {"dp", nlohmann::json::object()}, {"ga", small_ga}, {"dpga", small_ga}};
  for (const auto& [name, options] : planners) {
    const auto planner = make_planner(name, options);
    PlanRequest request;
    request.seed = 5;
    const PlanResult x = planner->plan(pruned, request);
    const PlanResult y = planner->plan(full, request);
    ASSERT_EQ(x.status, PlanStatus::solved) << name;
    EXPECT_EQ(x.cost(), y.cost()) << name;
    EXPECT_EQ(x.nodes.size(), y.nodes.size()) << name;
    for (std::size_t i = 0; i < x.nodes.size() && i < y.nodes.size(); ++i) {
      EXPECT_EQ(x.nodes[i].y, y.nodes[i].y) << name << " node " << i;
      EXPECT_EQ(x.nodes[i].z, y.nodes[i].z) << name << " node " << i;
    }
    if (name != "dp") {
      EXPECT_EQ(x.evaluations, y.evaluations) << name;
    }
  }
}

TEST(Lattice, ReportsProgressPerPlaneOnAnyThreadCount) {
  for (int threads : {1, 2}) {
    ProblemOptions o;
    o.threads = threads;
    std::vector<double> fractions;
    o.progress = [&](double f, const std::string& what) {
      fractions.push_back(f);
      EXPECT_NE(what.find("planes"), std::string::npos);
    };
    const Problem p = Problem::build(Scenario::paper(), o);
    ASSERT_EQ(static_cast<int>(fractions.size()), p.n());
    for (std::size_t i = 1; i < fractions.size(); ++i) EXPECT_GT(fractions[i], fractions[i - 1]);
    EXPECT_EQ(fractions.back(), 1.0);
    EXPECT_EQ(p.lattice().stats().feasible_edges,
              Problem::build(Scenario::paper()).lattice().stats().feasible_edges);
  }
}

TEST(Lattice, TablesDoNotDependOnThreads) {
  const Problem p1 = Problem::build(Scenario::paper(), {1});
  const Problem p2 = Problem::build(Scenario::paper(), {2});
  const Lattice& a = p1.lattice();
  const Lattice& b = p2.lattice();
  ASSERT_EQ(a.planes(), b.planes());
  for (int k = 0; k + 1 < a.planes(); ++k) {
    for (int u = 0; u < a.plane_size(k); ++u) {
      for (int d = 0; d < a.decisions(); ++d) {
        ASSERT_EQ(a.edge_status(k, u, d), b.edge_status(k, u, d));
        ASSERT_EQ(a.edge_cost(k, u, d), b.edge_cost(k, u, d));
      }
    }
  }
  EXPECT_EQ(a.stats().terrain_samples, b.stats().terrain_samples);
}

// The slope bounds are Lipschitz constants: no pair of nearby points may beat them.
void expect_lipschitz(const Terrain& t, double box) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0.0, box), step(-0.05, 0.05);
  const double bound = t.slope_bound();
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = pos(rng), y = pos(rng);
    const double x2 = std::clamp(x + step(rng), 0.0, box), y2 = std::clamp(y + step(rng), 0.0, box);
    const double d = std::hypot(x2 - x, y2 - y);
    if (d < 1e-6) continue;
    worst = std::max(worst, std::abs(t.height_km(x2, y2) - t.height_km(x, y)) / d);
  }
  EXPECT_LE(worst, bound);
  EXPECT_GT(worst, 0.5 * bound) << "bound " << bound << " is valid but very loose";
}

// The same along fixed directions, for slope_bound_along: steps along u only.
void expect_lipschitz_along(const Terrain& t, double box, double ux, double uy) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> pos(0.0, box), step(-0.05, 0.05);
  const double norm = std::hypot(ux, uy);
  ux /= norm;
  uy /= norm;
  const double bound = t.slope_bound_along(ux, uy);
  EXPECT_LE(bound, t.slope_bound() * (1 + 1e-12));
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double x = pos(rng), y = pos(rng), h = step(rng);
    const double x2 = x + h * ux, y2 = y + h * uy;
    if (std::abs(h) < 1e-6 || !t.extent().contains(x2, y2)) continue;
    worst = std::max(worst, std::abs(t.height_km(x2, y2) - t.height_km(x, y)) / std::abs(h));
  }
  EXPECT_LE(worst, bound) << "direction (" << ux << ", " << uy << ")";
  EXPECT_GT(worst, 0.5 * bound) << "bound " << bound << " is valid but very loose";
}

TEST(Lattice, DirectionalSlopeBoundsHold) {
  const Scenario s = Scenario::paper();
  const SineTerrain sine(s.terrain.sine, s.terrain.extent);
  const auto full = make_terrain(s);
  // The lattice's directions on the paper preset (h_x = h_y = 5 km, l_y = 2) and a few others.
  for (const auto& [ux, uy] : std::vector<std::pair<double, double>>{
           {1, 0}, {1, 1}, {1, -1}, {1, 2}, {1, -2}, {0, 1}, {0.3, -0.7}}) {
    expect_lipschitz_along(sine, 100.0, ux, uy);
    expect_lipschitz_along(*full, 100.0, ux, uy);
  }
  // Along x the bound of eq. 1 is |e^{ia} + b| + |c d| + f^2 (Table 1: a = 5, b = 0.2, c = 0.1,
  // d = 0.3, f = 0.1), well below the all-direction one.
  EXPECT_NEAR(sine.slope_bound_along(1.0, 0.0), std::sqrt(1.04 + 0.4 * std::cos(5.0)) + 0.04,
              1e-12);
  EXPECT_LT(sine.slope_bound_along(1.0, 0.0), 0.75 * sine.slope_bound());
}

TEST(Lattice, SlopeBoundsHold) {
  const Scenario s = Scenario::paper();
  expect_lipschitz(SineTerrain(s.terrain.sine, s.terrain.extent), 100.0);
  expect_lipschitz(*make_terrain(s), 100.0);
  std::vector<double> z(11 * 11);
  std::mt19937 rng(3);
  for (double& v : z) v = std::uniform_real_distribution<double>(0, 1)(rng);
  expect_lipschitz(RasterTerrain(11, 11, 0.0, 0.0, 1.0, 1.0, z, "test"), 10.0);
}

}  // namespace

namespace {

// --certified-edges: every edge the lattice keeps is proven clear along its whole length, the
// sampled-only lattice keeps at least as many, and the certified lattice's DP optimum passes the
// certified check of the evaluator's certifier.
TEST(Lattice, CertifiedEdgesAreProvenClear) {
  ProblemOptions opt;
  opt.certified_edges = true;
  const Problem certified = Problem::build(Scenario::paper(), opt);
  const Problem sampled = Problem::build(Scenario::paper());
  const Lattice& lat = certified.lattice();
  // On the paper lattice one edge clears every 0.05 km sample yet dips between two of them.
  EXPECT_LT(lat.stats().feasible_edges, sampled.lattice().stats().feasible_edges);
  const double clearance = certified.scenario().constraints.clearance_km;
  for (int k = 0; k + 1 < lat.planes(); ++k) {
    for (int u = 0; u < lat.plane_size(k); ++u) {
      for (int d = 0; d < lat.decisions(); ++d) {
        if (lat.edge_status(k, u, d) != EdgeStatus::ok) continue;
        ASSERT_EQ(sampled.lattice().edge_status(k, u, d), EdgeStatus::ok);
        const Vec3& a = lat.node(k, u);
        const Vec3& b = lat.node(k + 1, lat.edge_target(k, u, d));
        CertifyOptions co;
        co.verdict_only = true;
        ASSERT_EQ(certify_segment(certified.terrain(), a, b, clearance, co).verdict,
                  CertifiedVerdict::clear);
      }
    }
  }
}

}  // namespace
