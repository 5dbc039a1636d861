// Paper eq. 2 (Gaussian peaks) and eq. 3 (z = max(z1, z2)).
#include "uavplan/terrain/threats.hpp"

#include <algorithm>
#include <cmath>

namespace uavplan {

double GaussianPeak::height_km(double x, double y) const {
  const double u = (x - x0_km) / x1_km;
  const double v = (y - y0_km) / y1_km;
  return h_km * std::exp(-u * u - v * v);
}

GaussianPeak::Value GaussianPeak::with_gradient(double x, double y) const {
  // d/dx h exp(-u^2 - v^2) = -2 h exp(-u^2 - v^2) u / x1, likewise in y.
  const double u = (x - x0_km) / x1_km;
  const double v = (y - y0_km) / y1_km;
  const double z = h_km * std::exp(-u * u - v * v);
  return {z, {-2.0 * z * u / x1_km, -2.0 * z * v / y1_km}};
}

ThreatTerrain::ThreatTerrain(std::shared_ptr<const Terrain> base, Threats threats)
    : base_(std::move(base)),
      threats_(std::move(threats)),
      peaks_(
          std::make_shared<const GaussianPeaksTerrain>(threats_.gaussian_peaks, base_->extent())) {
  for (const GaussianPeak& p : threats_.gaussian_peaks) {
    all_peaks_non_negative_ = all_peaks_non_negative_ && p.h_km >= 0.0;
  }
}

double GaussianPeak::slope_bound() const {
  // |grad h exp(-u^2 - v^2)| = 2 |h| exp(-rho^2) |(u / x1, v / y1)| <= 2 |h| rho exp(-rho^2) /
  // min(x1, y1), and 2 rho exp(-rho^2) peaks at sqrt(2 / e).
  return std::abs(h_km) * std::sqrt(2.0 / std::exp(1.0)) / std::min(x1_km, y1_km);
}

double GaussianPeak::slope_bound_along(double ux, double uy) const {
  // d/dt of h exp(-u^2 - v^2) along (ux, uy) is -2 h exp(-rho^2) (u ux / x1 + v uy / y1), and by
  // Cauchy-Schwarz |u ux / x1 + v uy / y1| <= rho |(ux / x1, uy / y1)|.
  return std::abs(h_km) * std::sqrt(2.0 / std::exp(1.0)) * std::hypot(ux / x1_km, uy / y1_km);
}

double GaussianPeaksTerrain::height_km(double x, double y) const {
  double z2 = 0.0;
  for (const GaussianPeak& p : peaks_) z2 += p.height_km(x, y);
  return z2;
}

double GaussianPeak::max_in(const Extent& box) const {
  // exp(-u^2 - v^2) is separable and falls with |u| and |v|: its largest value over the box is at
  // the point nearest the apex, its smallest at the corner farthest from it.
  const auto nearest = [](double c, double lo, double hi) { return std::clamp(c, lo, hi); };
  const auto farthest = [](double c, double lo, double hi) {
    return std::abs(lo - c) > std::abs(hi - c) ? lo : hi;
  };
  if (h_km >= 0.0) {
    return height_km(nearest(x0_km, box.x_min_km, box.x_max_km),
                     nearest(y0_km, box.y_min_km, box.y_max_km));
  }
  return height_km(farthest(x0_km, box.x_min_km, box.x_max_km),
                   farthest(y0_km, box.y_min_km, box.y_max_km));
}

double GaussianPeaksTerrain::max_height_in(const Extent& box) const {
  // A sum is at most the sum of its terms' maxima; the rounding of exp is covered by a relative
  // allowance.
  double top = 0.0;
  for (const GaussianPeak& p : peaks_) top += p.max_in(box);
  return top + 1e-12 * (1.0 + std::abs(top));
}

double ThreatTerrain::max_height_in(const Extent& box) const {
  return std::max(base_->max_height_in(box), peaks_->max_height_in(box));
}

double GaussianPeaksTerrain::slope_bound() const {
  double bound = 0.0;
  for (const GaussianPeak& p : peaks_) bound += p.slope_bound();
  return bound;
}

double GaussianPeaksTerrain::slope_bound_along(double ux, double uy) const {
  double bound = 0.0;
  for (const GaussianPeak& p : peaks_) bound += p.slope_bound_along(ux, uy);
  return bound;
}

std::optional<Gradient> GaussianPeaksTerrain::gradient(double x, double y) const {
  Gradient g;
  for (const GaussianPeak& p : peaks_) {
    const Gradient t = p.with_gradient(x, y).gradient;
    g.dz_dx += t.dz_dx;
    g.dz_dy += t.dz_dy;
  }
  return g;
}

double GaussianPeaksTerrain::curvature_bound(double) const {
  // One term h exp(-q): D^2 = h e^{-rho^2} (q'^2 - 2 kappa^2), 0 <= q'^2 <= 4 rho^2 kappa^2, so
  // |D^2| <= |h| kappa^2 max_rho e^{-rho^2} max(2, 4 rho^2 - 2) = 2 |h| / min(x1, y1)^2.
  double h = 0.0;
  for (const GaussianPeak& p : peaks_) {
    const double m = std::min(p.x1_km, p.y1_km);
    h += 2.0 * std::abs(p.h_km) / (m * m);
  }
  return h;
}

std::string GaussianPeaksTerrain::describe() const {
  return std::to_string(peaks_.size()) + " Gaussian peaks (paper eq. 2)";
}

double ThreatTerrain::slope_bound_along(double ux, double uy) const {
  return std::max(base_->slope_bound_along(ux, uy), peaks_->slope_bound_along(ux, uy));
}

double ThreatTerrain::slope_bound() const {
  return std::max(base_->slope_bound(), peaks_->slope_bound());
}

double ThreatTerrain::curvature_bound(double r_min_km) const {
  return std::max(base_->curvature_bound(r_min_km), peaks_->curvature_bound(r_min_km));
}

double ThreatTerrain::piece_curvature_bound(double r_min_km) const {
  return std::max(base_->piece_curvature_bound(r_min_km), peaks_->piece_curvature_bound(r_min_km));
}

double ThreatTerrain::piece_curvature_bound_in(const Extent& box, double r_min_km) const {
  return std::max(base_->piece_curvature_bound_in(box, r_min_km),
                  peaks_->piece_curvature_bound(r_min_km));
}

Terrain::MaxOf ThreatTerrain::max_of() const {
  if (threats_.empty()) return {base_, nullptr};
  return {base_, peaks_};
}

double ThreatTerrain::height_km(double x, double y) const {
  const double z1 = base_->height_km(x, y);
  const std::vector<GaussianPeak>& peaks = threats_.gaussian_peaks;
  // Shortcut that cannot change the result: with every h >= 0, exp(-q) <= 1 / (1 + q + q^2 / 2)
  // bounds z2 from above; when that bound is below z1 by more than any rounding, max(z1, z2) is
  // z1 whatever the exact z2, so the exponentials are skipped. About half the map qualifies.
  if (all_peaks_non_negative_ && z1 > 0.0) {
    double bound = 0.0;
    for (const GaussianPeak& p : peaks) {
      const double u = (x - p.x0_km) / p.x1_km;
      const double v = (y - p.y0_km) / p.y1_km;
      const double q = u * u + v * v;
      bound += p.h_km / (1.0 + q + 0.5 * q * q);
    }
    if (bound < z1 * (1.0 - 1e-12)) return z1;
  }
  return std::max(z1, peaks_->height_km(x, y));
}

std::optional<Gradient> ThreatTerrain::gradient(double x, double y) const {
  const std::optional<Gradient> base = base_->gradient(x, y);
  if (!base || threats_.gaussian_peaks.empty()) return base;
  // Same branch choice as height_km: max(z1, z2) with z1 kept on a tie.
  const double z1 = base_->height_km(x, y);
  double z2 = 0.0;
  Gradient peaks;
  for (const GaussianPeak& p : threats_.gaussian_peaks) {
    const GaussianPeak::Value v = p.with_gradient(x, y);
    z2 += v.z_km;
    peaks.dz_dx += v.gradient.dz_dx;
    peaks.dz_dy += v.gradient.dz_dy;
  }
  return z2 > z1 ? peaks : *base;
}

std::string ThreatTerrain::describe() const {
  return base_->describe() + " + " + std::to_string(threats_.gaussian_peaks.size()) +
         " Gaussian peaks (paper eq. 2-3)";
}

}  // namespace uavplan
