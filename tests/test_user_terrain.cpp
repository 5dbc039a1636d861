// Problem::build over a terrain of the caller's own (a Terrain subclass written here): every
// registered planner solves over it and the evaluator accepts; the terrain is really the one
// planned over (the flat optimum crosses the hill and is rejected); an unknown slope bound (+inf)
// falls back to evaluating every clearance sample and gives the same optimum; the scenario's
// peaks are folded in (the paper's sine terrain passed in by hand gives the preset's result
// exactly); bad terrains and geo scenarios are InputError naming the field.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "test_util.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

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
  const double optimum = DpPlanner().plan(p, {}).cost;
  for (const PlannerEntry& entry : planner_registry()) {
    SCOPED_TRACE(entry.name);
    const PlanResult r = make_planner(entry.name)->plan(p, plan_request(1, 1));
    ASSERT_EQ(r.status, PlanStatus::solved) << r.message;
    const Evaluation e = evaluate(p, r.nodes);
    EXPECT_TRUE(e.feasible) << (e.violations.empty() ? "" : e.violations.front().message);
    EXPECT_NEAR(e.cost, r.cost, 1e-9 * std::abs(r.cost));
    EXPECT_GE(e.min_clearance_km, p.scenario().constraints.clearance_km - 1e-12);
    EXPECT_GE(r.cost, optimum - 1e-9);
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
  EXPECT_GT(over_hill.cost, over_flat.cost);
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
  EXPECT_EQ(a.cost, b.cost);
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
  EXPECT_EQ(a.cost, b.cost);
  // Without peaks the caller's terrain is used as it is, not wrapped.
  const auto t = hill();
  EXPECT_EQ(Problem::build(bare_paper(), t).terrain_ptr(), t);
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
