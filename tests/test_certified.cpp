// Certified clearance (model/certified.hpp) and the terrain gradients it and the refinement use.
// A narrow Gaussian spike placed between two 0.05 km samples is passed by the sampled check and
// caught by the certified one; on random bilinear rasters the exact cell-by-cell minimum is
// compared with a brute-force dense check of 1e6 points; on the paper terrain the certified lower
// bound brackets the dense minimum; every terrain's gradient matches central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/terrain/raster_terrain.hpp"
#include "uavplan/terrain/sine_terrain.hpp"
#include "uavplan/terrain/threats.hpp"

namespace {

using namespace uavplan;

// Flat ground (z1 = sin x - sin x = 0) over [0, 20]^2, S = (0, 10), T = (20, 10) placed at 0.5,
// plus one spike of height 0.45 km and radius parameter 5 m at (7.525, 10): exactly between the
// 0.05 km samples 7.50 and 7.55 of the segment (5, 10) -> (10, 10). At a sample the spike is
// 0.45 e^{-25} ~ 6e-12 km, so every sample clears by 0.3 km; at its apex the trajectory at 0.5 km
// is 0.05 km above ground, 0.15 km short of the clearance.
Scenario spike_scenario() {
  Scenario s = Scenario::paper();
  s.name = "spike";
  s.terrain.sine = SineTerrainParams{0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  s.terrain.extent = Extent{0.0, 20.0, 0.0, 20.0};
  s.threats.gaussian_peaks = {GaussianPeak{0.45, 7.525, 10.0, 0.005, 0.005}};
  s.start = Endpoint{0.0, 10.0, 0.0};
  s.target = Endpoint{20.0, 10.0, 0.0};
  s.lattice.n.reset();
  s.constraints.z_max_km = 4.0;
  return s;
}

TEST(Certified, FindsTheDipBetweenSamplesThatTheSampledCheckMisses) {
  ProblemOptions po;
  po.build_lattice = false;
  const Problem p = Problem::build(spike_scenario(), po);
  const Trajectory t = {{0, 10, 0.5}, {5, 10, 0.5}, {10, 10, 0.5}, {15, 10, 0.5}, {20, 10, 0.5}};
  EvaluateOptions opt;
  opt.certified = true;
  opt.certify.tolerance_km = 1e-7;  // the spike's curvature is 3.6e4 / km^2: keep it quick
  const Evaluation e = evaluate(p, t, opt);
  EXPECT_TRUE(e.feasible) << "the sampled check (the problem statement's rule) passes";
  EXPECT_NEAR(e.min_clearance_km, 0.5, 1e-9);
  ASSERT_TRUE(e.certified_checked);
  EXPECT_EQ(e.certified_verdict, CertifiedVerdict::violated);
  EXPECT_EQ(e.certified_worst_segment, 1);
  // The apex: margin 0.5 - 0.45 - 0.2 = -0.15 at t = (7.525 - 5) / 5 = 0.505.
  EXPECT_NEAR(e.certified_attained_margin_km, -0.15, 1e-7);
  EXPECT_NEAR(e.certified_worst_t, 0.505, 1e-6);
  EXPECT_LE(e.certified_min_margin_km, e.certified_attained_margin_km);
  EXPECT_FALSE(e.certified_note.empty()) << "the disagreement is reported";

  // Lifted by 0.2 km the same path clears the spike: certified clear, no note.
  Trajectory up = t;
  for (std::size_t i = 1; i + 1 < up.size(); ++i) up[i].z = 0.7;
  up[0].z = up.back().z = 0.5;
  const Evaluation u = evaluate(p, up, opt);
  EXPECT_TRUE(u.feasible);
  EXPECT_EQ(u.certified_verdict, CertifiedVerdict::clear) << u.certified_note;
  EXPECT_TRUE(u.certified_note.empty());
  EXPECT_GE(u.certified_min_margin_km, 0.0);
}

// A random raster: cols x rows cells with heights in [0, 2] km and unequal cell sizes.
RasterTerrain random_raster(std::uint64_t seed) {
  Rng rng(seed);
  const int cols = 9, rows = 7;
  std::vector<double> z(cols * rows);
  for (double& v : z) v = 2.0 * rng.uniform();
  return RasterTerrain(cols, rows, 1.0, -2.0, 0.37, 0.53, z, "random");
}

// Dense margin along the segment at `points` equally spaced parameters t = s / (points - 1).
double dense_min(const Terrain& terrain, const Vec3& a, const Vec3& b, double clearance,
                 long points) {
  double best = std::numeric_limits<double>::infinity();
  for (long s = 0; s < points; ++s) {
    const double t = static_cast<double>(s) / (points - 1);
    const double x = a.x + (b.x - a.x) * t, y = a.y + (b.y - a.y) * t;
    best = std::min(best, a.z + (b.z - a.z) * t - clearance - terrain.height_km(x, y));
  }
  return best;
}

// Why the tolerance: the dense check samples t on a grid of spacing dt = 1/(1e6 - 1), so it can
// only overestimate the true minimum (every dense point is a point of the segment: the exact
// minimum must be <= the dense one, up to rounding ~1e-15). How much it overestimates depends on
// where the minimum is. At a vertex inside a cell g is a smooth quadratic, g = g* + g''(t-t*)^2/2,
// so the dense point nearest t* is off by at most g'' dt^2 / 8 < 1e-9 for |g''| below 8e3 (here
// |g''| <= 2 |E| kx ky with |E| <= 4 km and kx, ky <= 30: < 8e3). At a kink (a cell-edge crossing
// or an end) the margin has a corner and the dense check can miss by up to |g'| dt / 2, with
// |g'| <= L D + |dz| from the slope bound; that is what "within what the dense check resolves"
// means there, and the exact minimum must then lie in [dense - |g'| dt / 2, dense].
TEST(Certified, RasterMinimumMatchesABruteForceDenseCheck) {
  constexpr long kPoints = 1000000;
  const double dt = 1.0 / (kPoints - 1);
  int vertex_cases = 0;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const RasterTerrain r = random_raster(seed);
    const Extent e = r.extent();
    Rng rng(100 + seed);
    auto point = [&] {
      return Vec3{e.x_min_km + (e.x_max_km - e.x_min_km) * rng.uniform(),
                  e.y_min_km + (e.y_max_km - e.y_min_km) * rng.uniform(),
                  1.0 + 2.0 * rng.uniform()};
    };
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = point(), b = point();
      const SegmentCertificate c = certify_segment(r, a, b, 0.2);
      const double dense = dense_min(r, a, b, 0.2, kPoints);
      // The certified minimum is attained (a real point) and is below every dense point.
      const double x = a.x + (b.x - a.x) * c.t_min, y = a.y + (b.y - a.y) * c.t_min;
      EXPECT_NEAR(c.upper_km, a.z + (b.z - a.z) * c.t_min - 0.2 - r.height_km(x, y), 1e-12);
      EXPECT_LE(c.upper_km, dense + 1e-12) << "seed " << seed << " segment " << k;
      EXPECT_LE(c.lower_km, c.upper_km);
      const double lip = r.slope_bound() * std::hypot(b.x - a.x, b.y - a.y) + std::abs(b.z - a.z);
      EXPECT_GE(c.upper_km, dense - 0.5 * lip * dt - 1e-12) << "seed " << seed;
      // At a minimum strictly inside a cell piece (a vertex), the dense check resolves it to 1e-9.
      const double fx = (x - r.x0_km()) / r.cell_x_km(), fy = (y - r.y0_km()) / r.cell_y_km();
      const double edge = std::min(std::abs(fx - std::round(fx)), std::abs(fy - std::round(fy)));
      if (c.t_min > 1e-3 && c.t_min < 1 - 1e-3 && edge > 1e-3) {
        ++vertex_cases;
        EXPECT_NEAR(c.upper_km, dense, 1e-9) << "seed " << seed << " segment " << k;
      }
    }
  }
  RecordProperty("vertex_cases", vertex_cases);
}

TEST(Certified, AnalyticLowerBoundBracketsTheDenseMinimum) {
  ProblemOptions po;
  po.build_lattice = false;
  const Problem p = Problem::build(Scenario::paper(), po);
  const Terrain& t = p.terrain();
  // Segments over the peak at (60, 56) and over the sine hills, at heights that nearly touch.
  const std::vector<std::pair<Vec3, Vec3>> segs = {{{55.0, 50.0, 4.3}, {60.0, 57.0, 4.6}},
                                                   {{10.0, 20.0, 1.9}, {15.1, 24.0, 2.3}},
                                                   {{30.0, 30.0, 1.5}, {35.0, 36.0, 1.2}}};
  for (const auto& [a, b] : segs) {
    CertifyOptions opt;
    opt.tolerance_km = 1e-9;
    const SegmentCertificate c = certify_segment(t, a, b, 0.2, opt);
    const double dense = dense_min(t, a, b, 0.2, 200000);
    EXPECT_LE(c.lower_km, dense + 1e-12);
    // The best point found is within the tolerance of the bound, hence of the true minimum.
    EXPECT_LE(c.upper_km, dense + 1e-9 + 1e-12);
    EXPECT_LE(c.upper_km - c.lower_km, 1e-9 + 1e-12) << "tolerance met";
    // The dense grid (dt = 5e-6) over a smooth margin is within |g''| dt^2 / 8 of the minimum.
    EXPECT_NEAR(c.upper_km, dense, 1e-8);
  }
}

TEST(Certified, VerdictOnlyStopsEarlyWithTheSameVerdict) {
  ProblemOptions po;
  po.build_lattice = false;
  const Problem p = Problem::build(Scenario::paper(), po);
  const Vec3 a{55.0, 50.0, 4.8}, b{60.0, 57.0, 5.0};
  CertifyOptions quick;
  quick.verdict_only = true;
  const SegmentCertificate full = certify_segment(p.terrain(), a, b, 0.2);
  const SegmentCertificate fast = certify_segment(p.terrain(), a, b, 0.2, quick);
  EXPECT_EQ(full.verdict, fast.verdict);
  EXPECT_LE(fast.evaluations, full.evaluations);
  EXPECT_THROW(CertifyOptions{0.0}.validate(), InputError);
}

// ---------------------------------------------------------------------------------------------
// Gradients against central differences (step 1e-6 km: truncation ~ |z'''| h^2 < 1e-11,
// rounding ~ 1e-16 / 1e-6 = 1e-10; tolerance 1e-6 is far above both).

void expect_gradient(const Terrain& t, double x, double y) {
  const std::optional<Gradient> g = t.gradient(x, y);
  ASSERT_TRUE(g.has_value());
  const double gx = g->dz_dx, gy = g->dz_dy;
  const double h = 1e-6;
  EXPECT_NEAR(gx, (t.height_km(x + h, y) - t.height_km(x - h, y)) / (2 * h), 1e-6) << x << "," << y;
  EXPECT_NEAR(gy, (t.height_km(x, y + h) - t.height_km(x, y - h)) / (2 * h), 1e-6) << x << "," << y;
}

TEST(TerrainGradient, SineThreatAndRasterMatchFiniteDifferences) {
  ProblemOptions po;
  po.build_lattice = false;
  const Problem p = Problem::build(Scenario::paper(), po);
  const auto* threat = dynamic_cast<const ThreatTerrain*>(&p.terrain());
  ASSERT_NE(threat, nullptr);
  Rng rng(7);
  int peak_side = 0;
  for (int i = 0; i < 400; ++i) {
    const double x = 100.0 * rng.uniform(), y = 100.0 * rng.uniform();
    expect_gradient(threat->base(), x, y);  // eq. 1
    // Eq. 3 away from its kink, where the gradient is the active branch's.
    if (std::abs(threat->base().height_km(x, y) - threat->peaks_height_km(x, y)) > 1e-3) {
      peak_side += threat->peaks_height_km(x, y) > threat->base().height_km(x, y);
      expect_gradient(*threat, x, y);
    }
  }
  EXPECT_GT(peak_side, 10) << "both branches of eq. 3 were exercised";
  const RasterTerrain r = random_raster(3);
  const Extent e = r.extent();
  for (int i = 0; i < 200; ++i) {
    const double x = e.x_min_km + (e.x_max_km - e.x_min_km) * rng.uniform();
    const double y = e.y_min_km + (e.y_max_km - e.y_min_km) * rng.uniform();
    const double fx = (x - r.x0_km()) / r.cell_x_km(), fy = (y - r.y0_km()) / r.cell_y_km();
    if (std::abs(fx - std::round(fx)) < 1e-4 || std::abs(fy - std::round(fy)) < 1e-4) continue;
    expect_gradient(r, x, y);
  }
}

TEST(CurvatureBound, HoldsOnThePaperTerrain) {
  // Second differences along random directions never exceed the bound used for certification.
  ProblemOptions po;
  po.build_lattice = false;
  const Problem p = Problem::build(Scenario::paper(), po);
  const auto* threat = dynamic_cast<const ThreatTerrain*>(&p.terrain());
  ASSERT_NE(threat, nullptr);
  const double h_sine = threat->base().curvature_bound(1.0);
  const double h_peaks = threat->peaks().curvature_bound(1.0);
  Rng rng(11);
  const double h = 1e-3;
  double seen_sine = 0.0, seen_peaks = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double x = 2.0 + 98.0 * rng.uniform(), y = 2.0 + 98.0 * rng.uniform();
    const double a = 2.0 * kPi * rng.uniform();
    const double ux = std::cos(a) * h, uy = std::sin(a) * h;
    auto d2 = [&](auto f) {
      return std::abs(f(x + ux, y + uy) - 2 * f(x, y) + f(x - ux, y - uy)) / (h * h);
    };
    seen_sine =
        std::max(seen_sine, d2([&](double u, double v) { return threat->base().height_km(u, v); }));
    seen_peaks =
        std::max(seen_peaks, d2([&](double u, double v) { return threat->peaks_height_km(u, v); }));
  }
  EXPECT_LE(seen_sine, h_sine);
  EXPECT_LE(seen_peaks, h_peaks);
  EXPECT_GT(seen_sine, 0.5 * h_sine) << "the bound is not wildly loose";
}

}  // namespace
