// The paper's analytic "original terrain", eq. 1 with the Table 1 parameters, used exactly as
// printed: z1 = sin(x + a) + b sin x + c cos(d r) + e cos y + f sin(f r) + g cos y, r = |(x, y)|.
#pragma once

#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

struct SineTerrainParams {
  double a = 5.0;
  double b = 0.2;
  double c = 0.1;
  double d = 0.3;
  double e = 1.0;
  double f = 0.1;
  double g = 0.1;
  static SineTerrainParams paper() { return {}; }
};

class SineTerrain final : public Terrain {
 public:
  SineTerrain(SineTerrainParams params, Extent extent) : p_(params), extent_(extent) {}
  double height_km(double x_km, double y_km) const override;
  Extent extent() const override { return extent_; }
  // sqrt(A^2 + C^2) + |c d| + f^2 from the gradient of eq. 1, where A = sqrt(1 + b^2 + 2 b cos a)
  // is the amplitude of d/dx (sin(x + a) + b sin x) and C = |e + g| that of d/dy (e + g) cos y.
  double slope_bound() const override;
  // A |ux| + C |uy| + |c d| + f^2.
  double slope_bound_along(double ux, double uy) const override;
  // grad z1 = (A'(x), C'(y)) + B'(r) (x, y) / r; at r = 0 the B term is taken as 0.
  std::optional<Gradient> gradient(double x_km, double y_km) const override;
  // max(1 + |b|, |e| + |g|) + |c| d^2 + max(|f|^3, f^2 / r_min) (docs/refinement.md §2); +inf at
  // r_min = 0, the cone point of c cos(d r) + f sin(f r).
  double curvature_bound(double r_min_km) const override;
  std::string describe() const override { return "sine (paper eq. 1)"; }
  const SineTerrainParams& params() const { return p_; }

 private:
  SineTerrainParams p_;
  Extent extent_;
};

}  // namespace uavplan
