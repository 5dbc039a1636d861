// Threats that the paper folds into the height field. A Gaussian peak is one term of eq. 2;
// ThreatTerrain is eq. 3: z = max(z1, z2) with z2 the sum of every peak, over any base terrain
// (analytic or raster). New threat kinds join the Threats list.
#pragma once

#include <memory>
#include <vector>

#include "uavplan/terrain/no_fly.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

struct GaussianPeak {
  double h_km = 0.0;   // height of the apex
  double x0_km = 0.0;  // apex position
  double y0_km = 0.0;
  double x1_km = 1.0;  // contour (slope) parameters along x and y, paper eq. 2
  double y1_km = 1.0;
  double height_km(double x_km, double y_km) const;
  // |h| sqrt(2/e) / min(x1, y1): the largest gradient norm of eq. 2's term.
  double slope_bound() const;
  // |h| sqrt(2/e) |(ux / x1, uy / y1)|: the largest slope of eq. 2's term along direction u.
  double slope_bound_along(double ux, double uy) const;
  // Adds this term's gradient to (gx, gy); returns its height.
  double add_gradient(double x_km, double y_km, double& gx, double& gy) const;
};

struct Threats {
  std::vector<GaussianPeak> gaussian_peaks;
  // Not part of the height field: checked per segment by the evaluator and the lattice.
  std::vector<NoFlyCylinder> no_fly_cylinders;
  // No Gaussian peaks, i.e. nothing to fold into the height field (eq. 3); says nothing about
  // the no-fly cylinders.
  bool empty() const { return gaussian_peaks.empty(); }
};

class ThreatTerrain final : public Terrain {
 public:
  ThreatTerrain(std::shared_ptr<const Terrain> base, Threats threats);
  double height_km(double x_km, double y_km) const override;
  Extent extent() const override { return base_->extent(); }
  // max(base bound, sum of the peaks' bounds): a max of two functions is Lipschitz with the
  // larger constant.
  double slope_bound() const override;
  // The same along direction (ux, uy), from the base's and the peaks' directional bounds.
  double slope_bound_along(double ux, double uy) const override;
  // Gradient of the active branch of max(z1, z2) (z1 on a tie); false when the base has none.
  bool gradient(double x_km, double y_km, double& gx, double& gy) const override;
  // z2 alone (sum of the peaks, eq. 2) and its gradient.
  double peaks_height_km(double x_km, double y_km) const;
  std::string describe() const override;
  const Terrain& base() const { return *base_; }
  const Threats& threats() const { return threats_; }

 private:
  std::shared_ptr<const Terrain> base_;
  Threats threats_;
  bool all_peaks_non_negative_ = true;
};

}  // namespace uavplan
