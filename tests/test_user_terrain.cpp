// Problem::build over a terrain of the caller's own (a Terrain subclass written here): every
// registered planner solves over it and the evaluator accepts; the terrain is really the one
// planned over (the flat optimum crosses the hill and is rejected); an unknown slope bound (+inf)
// falls back to evaluating every clearance sample and gives the same optimum; the scenario's
// peaks are folded in (the paper's sine terrain passed in by hand gives the preset's result
// exactly); a user terrain that declares the certification capabilities (curvature bound, exact
// minimum along a segment) gets the same certified results as the built-in class it mimics, and
// one that declares none still gets a correct, looser certificate; bad terrains and geo
// scenarios are InputError naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/terrain/raster_terrain.hpp"
#include "uavplan/terrain/sine_terrain.hpp"

namespace {

using namespace uavplan;
using uavplan_test::plan_request;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A flat plane at base_km with one round Gaussian hill of height hill_km and width sigma_km at
// (50, 50) on the paper's 100 x 100 km map: z = base + H exp(-r^2 / (2 sigma^2)). Its gradient
// norm H r / sigma^2 exp(-r^2 / (2 sigma^2)) peaks at r = sigma, so H e^(-1/2) / sigma is a
// Lipschitz constant; bounded = false reports none (+inf).
class HillTerrain final : public Terrain {
 public:
  HillTerrain(double base_km, double hill_km, double sigma_km, bool bounded)
      : base_km_(base_km), hill_km_(hill_km), sigma_km_(sigma_km), bounded_(bounded) {}
  double height_km(double x, double y) const override {
    const double dx = x - 50.0, dy = y - 50.0;
    return base_km_ + hill_km_ * std::exp(-(dx * dx + dy * dy) / (2.0 * sigma_km_ * sigma_km_));
  }
  Extent extent() const override { return {0.0, 100.0, 0.0, 100.0}; }
  double slope_bound() const override {
    return bounded_ ? hill_km_ * std::exp(-0.5) / sigma_km_ : kInf;
  }
  std::string describe() const override { return "test plane with one Gaussian hill"; }

 private:
  double base_km_, hill_km_, sigma_km_;
  bool bounded_;
};

// The paper's constraints, start and target, no threats, n = 10.
Scenario bare_paper() {
  Scenario s = Scenario::paper();
  s.threats = {};
  s.lattice.n = 10;
  return s;
}

std::shared_ptr<const Terrain> hill(bool bounded = true) {
  return std::make_shared<HillTerrain>(0.25, 3.0, 8.0, bounded);
}

TEST(UserTerrain, EveryPlannerSolvesOverItAndTheEvaluatorAccepts) {
  const Problem p = Problem::build(bare_paper(), hill());
  EXPECT_EQ(p.terrain().describe(), "test plane with one Gaussian hill");
  const double optimum = DpPlanner().plan(p, {}).cost();
  for (const PlannerEntry& entry : planner_registry()) {
    SCOPED_TRACE(entry.name);
    const PlanResult r = make_planner(entry.name)->plan(p, plan_request(1, 1));
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    const Evaluation e = evaluate(p, r.nodes);
    EXPECT_TRUE(e.feasible) << (e.violations.empty() ? "" : e.violations.front().message);
    EXPECT_NEAR(e.cost, r.cost(), 1e-9 * std::abs(r.cost()));
    EXPECT_GE(e.min_clearance_km, p.scenario().constraints.clearance_km - 1e-12);
    EXPECT_GE(r.cost(), optimum - 1e-9);
  }
}

TEST(UserTerrain, TheHillIsWhatIsPlannedOver) {
  const Problem flat =
      Problem::build(bare_paper(), std::make_shared<HillTerrain>(0.25, 0.0, 8.0, true));
  const Problem hilly = Problem::build(bare_paper(), hill());
  const PlanResult over_flat = DpPlanner().plan(flat, {});
  const PlanResult over_hill = DpPlanner().plan(hilly, {});
  ASSERT_EQ(over_flat.status, PlanStatus::solved) << over_flat.message;
  ASSERT_EQ(over_hill.status, PlanStatus::solved) << over_hill.message;
  // The flat optimum runs near the S-T diagonal, through the hill.
  const Evaluation e = evaluate(hilly, over_flat.nodes);
  EXPECT_FALSE(e.feasible);
  EXPECT_GT(over_hill.cost(), over_flat.cost());
}

TEST(UserTerrain, NoSlopeBoundFallsBackToEverySampleWithTheSameOptimum) {
  const Problem bounded = Problem::build(bare_paper(), hill(true));
  const Problem unbounded = Problem::build(bare_paper(), hill(false));
  ASSERT_FALSE(std::isfinite(unbounded.terrain().slope_bound()));
  // The bound only skips samples that are provably clear, so the same edges are feasible.
  EXPECT_EQ(unbounded.lattice().stats().feasible_edges, bounded.lattice().stats().feasible_edges);
  EXPECT_GT(unbounded.lattice().stats().terrain_samples, bounded.lattice().stats().terrain_samples);
  const PlanResult a = DpPlanner().plan(bounded, {});
  const PlanResult b = DpPlanner().plan(unbounded, {});
  ASSERT_EQ(b.status, PlanStatus::solved) << b.message;
  EXPECT_EQ(a.cost(), b.cost());
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.nodes.size(); ++i) {
    EXPECT_EQ(a.nodes[i].y, b.nodes[i].y);
    EXPECT_EQ(a.nodes[i].z, b.nodes[i].z);
  }
  for (const char* name : {"ga", "dpga"}) {
    SCOPED_TRACE(name);
    const PlanResult r = make_planner(name)->plan(unbounded, plan_request(2, 1));
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    EXPECT_TRUE(evaluate(unbounded, r.nodes).feasible);
  }
}

TEST(UserTerrain, ScenarioPeaksAreFoldedInOverIt) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const auto sine = std::make_shared<SineTerrain>(s.terrain.sine, s.terrain.extent);
  const Problem own = Problem::build(s, sine);
  const Problem preset = Problem::build(s);
  const GaussianPeak& peak = s.threats.gaussian_peaks.front();
  EXPECT_EQ(own.terrain().height_km(peak.x0_km, peak.y0_km),
            preset.terrain().height_km(peak.x0_km, peak.y0_km));
  EXPECT_GT(own.terrain().height_km(peak.x0_km, peak.y0_km),
            sine->height_km(peak.x0_km, peak.y0_km));
  const PlanResult a = DpPlanner().plan(own, {});
  const PlanResult b = DpPlanner().plan(preset, {});
  ASSERT_EQ(a.status, PlanStatus::solved) << a.message;
  EXPECT_EQ(a.cost(), b.cost());
  // Without peaks the caller's terrain is used as it is, not wrapped.
  const auto t = hill();
  EXPECT_EQ(Problem::build(bare_paper(), t).terrain_ptr(), t);
}

// The paper's eq. 1 written again as a user would, outside the library's classes: the height,
// gradient, slope bound and curvature bound in closed form (docs/refinement.md §2), with
// `declares` choosing whether the curvature capability is declared at all.
class MySine final : public Terrain {
 public:
  // The coefficients come in at run time, as a user's would from their own configuration: bounds
  // computed from literals may be folded at compile time with another libm rounding (clang
  // folds cos(5.0) and hypot), and the comparisons below are bit for bit.
  explicit MySine(bool declares, const SineTerrainParams& p = Scenario::paper().terrain.sine)
      : declares_(declares), p_(p) {}
  double height_km(double x, double y) const override {
    const double r = std::sqrt(x * x + y * y);
    const double cos_y = std::cos(y);
    return std::sin(x + 5.0) + 0.2 * std::sin(x) + 0.1 * std::cos(0.3 * r) + 1.0 * cos_y +
           0.1 * std::sin(0.1 * r) + 0.1 * cos_y;
  }
  Extent extent() const override { return {0.0, 100.0, 0.0, 100.0}; }
  double slope_bound() const override {
    const double a = std::sqrt(std::max(0.0, 1.0 + p_.b * p_.b + 2.0 * p_.b * std::cos(p_.a)));
    return std::hypot(a, p_.e + p_.g) + (std::abs(p_.c * p_.d) + p_.f * p_.f);
  }
  double curvature_bound(double r_min_km) const override {
    if (!declares_) return kInf;
    const double f2 = p_.f * p_.f;
    const double radial = r_min_km > 0.0 ? std::max(std::abs(p_.f) * f2, f2 / r_min_km) : kInf;
    return std::max(1.0 + std::abs(p_.b), std::abs(p_.e) + std::abs(p_.g)) +
           std::abs(p_.c) * p_.d * p_.d + radial;
  }
  std::string describe() const override { return "eq. 1 written by a user"; }

 private:
  bool declares_;
  SineTerrainParams p_;
};

// A raster of the library's own, wrapped by a user class that forwards height, extent, slope
// bound and (when `declares`) the exact minimum along a segment.
class MyGrid final : public Terrain {
 public:
  MyGrid(std::shared_ptr<const RasterTerrain> grid, bool declares)
      : grid_(std::move(grid)), declares_(declares) {}
  double height_km(double x, double y) const override { return grid_->height_km(x, y); }
  Extent extent() const override { return grid_->extent(); }
  double slope_bound() const override { return grid_->slope_bound(); }
  std::optional<SegmentMinimum> exact_min_margin(const Vec3& a, const Vec3& b,
                                                 double clearance_km) const override {
    if (!declares_) return std::nullopt;
    return grid_->exact_min_margin(a, b, clearance_km);
  }
  std::string describe() const override { return "a user's grid"; }

 private:
  std::shared_ptr<const RasterTerrain> grid_;
  bool declares_;
};

void expect_same_certificate(const TrajectoryCertificate& a, const TrajectoryCertificate& b) {
  EXPECT_EQ(a.verdict, b.verdict);
  EXPECT_EQ(a.lower_km, b.lower_km);
  EXPECT_EQ(a.upper_km, b.upper_km);
  EXPECT_EQ(a.worst_segment, b.worst_segment);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(UserTerrain, DeclaredCurvatureGivesTheBuiltInCertifiedResult) {
  // The paper scenario (peaks folded in over the user's eq. 1) under the certified clearance
  // rule: the lattice keeps only edges proven clear, the DP plans over them.
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  s.constraints.certified_clearance = true;
  const SineTerrain builtin(s.terrain.sine, s.terrain.extent);
  const MySine mine(true);
  ASSERT_EQ(mine.slope_bound(), builtin.slope_bound());
  ASSERT_EQ(mine.curvature_bound(0.7), builtin.curvature_bound(0.7));
  const Problem preset = Problem::build(s);
  const Problem own = Problem::build(s, std::make_shared<MySine>(true));
  EXPECT_EQ(own.lattice().stats().feasible_edges, preset.lattice().stats().feasible_edges);
  const PlanResult a = DpPlanner().plan(preset, {});
  const PlanResult b = DpPlanner().plan(own, {});
  ASSERT_EQ(a.status, PlanStatus::solved) << a.message;
  ASSERT_EQ(b.status, PlanStatus::solved) << b.message;
  EXPECT_EQ(a.cost(), b.cost());
  EXPECT_TRUE(b.evaluation.certified_rule);
  const double need = s.constraints.clearance_km;
  expect_same_certificate(certify_trajectory(own.terrain(), b.nodes, need),
                          certify_trajectory(preset.terrain(), a.nodes, need));
  // Declaring nothing is still correct (never "clear" where the built-in says otherwise) but
  // costs more terrain evaluations: only the Lipschitz bound prunes the branch and bound.
  const Problem bare = Problem::build(s, std::make_shared<MySine>(false), {});
  const TrajectoryCertificate loose = certify_trajectory(bare.terrain(), a.nodes, need);
  const TrajectoryCertificate tight = certify_trajectory(preset.terrain(), a.nodes, need);
  EXPECT_EQ(tight.verdict, CertifiedVerdict::clear);
  EXPECT_NE(loose.verdict, CertifiedVerdict::violated);
  EXPECT_GT(loose.evaluations, tight.evaluations);
  EXPECT_LE(loose.lower_km, tight.upper_km);
}

TEST(UserTerrain, DeclaredExactMinimumGivesTheRasterCertificate) {
  Rng rng(5);
  const int cols = 41, rows = 41;
  std::vector<double> z(cols * rows);
  for (double& v : z) v = 0.3 + 1.5 * rng.uniform();
  const auto grid =
      std::make_shared<RasterTerrain>(cols, rows, 0.0, 0.0, 2.5, 2.5, z, "random grid");
  const Trajectory path = {
      {2.0, 3.0, 2.6}, {31.0, 47.0, 2.9}, {77.0, 20.0, 2.2}, {99.0, 91.0, 3.0}};
  const TrajectoryCertificate builtin = certify_trajectory(*grid, path, 0.1);
  expect_same_certificate(certify_trajectory(MyGrid(grid, true), path, 0.1), builtin);
  // Without the capability the raster is certified as any Lipschitz surface: never a wrong
  // verdict, and the attained minimum no lower than the exact one.
  const TrajectoryCertificate generic = certify_trajectory(MyGrid(grid, false), path, 0.1);
  EXPECT_TRUE(generic.verdict == builtin.verdict || generic.verdict == CertifiedVerdict::undecided);
  EXPECT_GE(generic.upper_km, builtin.upper_km - 1e-12);
  EXPECT_GT(generic.evaluations, builtin.evaluations);
  EXPECT_LE(generic.lower_km, builtin.upper_km);
}

// A terrain whose extent and slope bound are set by the test.
class OddTerrain final : public Terrain {
 public:
  OddTerrain(Extent e, double slope) : e_(e), slope_(slope) {}
  double height_km(double, double) const override { return 0.0; }
  Extent extent() const override { return e_; }
  double slope_bound() const override { return slope_; }
  std::string describe() const override { return "odd"; }

 private:
  Extent e_;
  double slope_;
};

std::string input_error_field(const Scenario& s, std::shared_ptr<const Terrain> t) {
  try {
    Problem::build(s, std::move(t));
  } catch (const InputError& e) {
    return e.field();
  }
  return "(accepted)";
}

TEST(UserTerrain, BadTerrainsAreInputErrorsNamingTheField) {
  const Scenario s = bare_paper();
  EXPECT_EQ(input_error_field(s, nullptr), "terrain");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(input_error_field(s, std::make_shared<OddTerrain>(Extent{0, kInf, 0, 100}, 0.0)),
            "terrain.extent");
  EXPECT_EQ(input_error_field(s, std::make_shared<OddTerrain>(Extent{0, 100, 50, 50}, 0.0)),
            "terrain.extent");
  EXPECT_EQ(input_error_field(s, std::make_shared<OddTerrain>(Extent{0, 100, 0, 100}, nan)),
            "terrain.slope_bound");
  EXPECT_EQ(input_error_field(s, std::make_shared<OddTerrain>(Extent{0, 100, 0, 100}, -1.0)),
            "terrain.slope_bound");
  // S at (2.4, 5.4) lies off a map that starts at x = 10.
  EXPECT_EQ(input_error_field(s, std::make_shared<OddTerrain>(Extent{10, 100, 0, 100}, 0.0)),
            "start.x_km");
  Scenario geo = s;
  geo.geo = GeoSpec{};
  geo.terrain.kind = TerrainKind::geo_raster;
  EXPECT_EQ(input_error_field(geo, hill()), "terrain.kind");
}

}  // namespace
