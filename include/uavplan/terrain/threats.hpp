// Threats that the paper folds into the height field. A Gaussian peak is one term of eq. 2;
// ThreatTerrain is eq. 3: z = max(z1, z2) with z2 the sum of every peak, over any base terrain
// (analytic or raster). New threat kinds join the Threats list.
#pragma once

#include <memory>
#include <string>
#include <utility>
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
  // The largest value of this term over the box.
  double max_in(const Extent& box) const;
  // This term's height (km) at (x, y) and its gradient there.
  struct Value {
    double z_km = 0.0;
    Gradient gradient;
  };
  Value with_gradient(double x_km, double y_km) const;
};

struct Threats {
  std::vector<GaussianPeak> gaussian_peaks;
  // Not part of the height field: checked per segment by the evaluator and the lattice.
  std::vector<NoFlyCylinder> no_fly_cylinders;
  // No Gaussian peaks, i.e. nothing to fold into the height field (eq. 3); says nothing about
  // the no-fly cylinders.
  bool empty() const { return gaussian_peaks.empty(); }
};

// Eq. 2 alone: z2, the sum of the Gaussian peaks, over a given extent. ThreatTerrain's overlay
// branch (Terrain::max_of); a smooth surface with closed-form bounds.
class GaussianPeaksTerrain final : public Terrain {
 public:
  GaussianPeaksTerrain(std::vector<GaussianPeak> peaks, Extent extent)
      : peaks_(std::move(peaks)), extent_(extent) {}
  double height_km(double x_km, double y_km) const override;
  Extent extent() const override { return extent_; }
  // The sum of the peaks' bounds (a sum of functions is Lipschitz with the sum of constants).
  double slope_bound() const override;
  double slope_bound_along(double ux, double uy) const override;
  std::optional<Gradient> gradient(double x_km, double y_km) const override;
  // Sum of 2 |h| / min(x1, y1)^2 (docs/refinement.md §2); no singular point, so r_min_km is
  // not used.
  double curvature_bound(double r_min_km) const override;
  // The sum of each peak's largest value over the box.
  double max_height_in(const Extent& box) const override;
  std::string describe() const override;
  const std::vector<GaussianPeak>& peaks() const { return peaks_; }

 private:
  std::vector<GaussianPeak> peaks_;
  Extent extent_;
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
  std::optional<Gradient> gradient(double x_km, double y_km) const override;
  // Each branch's bound, the larger taken: the base's and the peaks'.
  double curvature_bound(double r_min_km) const override;
  double piece_curvature_bound(double r_min_km) const override;
  // The base's bound inside the box, the peaks' everywhere (they are smooth and few).
  double piece_curvature_bound_in(const Extent& box, double r_min_km) const override;
  // The larger of the base's and the peaks' bounds (eq. 3).
  double max_height_in(const Extent& box) const override;
  // {base, peaks}; the peaks are left out when there are none.
  MaxOf max_of() const override;
  // z2 alone (sum of the peaks, eq. 2).
  double peaks_height_km(double x_km, double y_km) const { return peaks_->height_km(x_km, y_km); }
  std::string describe() const override;
  const Terrain& base() const { return *base_; }
  const GaussianPeaksTerrain& peaks() const { return *peaks_; }
  const Threats& threats() const { return threats_; }

 private:
  std::shared_ptr<const Terrain> base_;
  Threats threats_;
  std::shared_ptr<const GaussianPeaksTerrain> peaks_;  // shared with max_of()'s overlay
  bool all_peaks_non_negative_ = true;
};

}  // namespace uavplan
