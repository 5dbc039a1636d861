// Paper eq. 1, term by term in the printed order (the order matters for bit-identical results
// between every caller).
#include "uavplan/terrain/sine_terrain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uavplan {

double SineTerrain::height_km(double x, double y) const {
  const double r = std::sqrt(x * x + y * y);
  const double cos_y = std::cos(y);
  return std::sin(x + p_.a) + p_.b * std::sin(x) + p_.c * std::cos(p_.d * r) + p_.e * cos_y +
         p_.f * std::sin(p_.f * r) + p_.g * cos_y;
}

std::optional<Gradient> SineTerrain::gradient(double x, double y) const {
  // z1 = A(x) + B(r) + C(y): A' = cos(x + a) + b cos x, C' = -(e + g) sin y,
  // B' = -c d sin(d r) + f^2 cos(f r), grad r = (x, y) / r.
  const double r = std::sqrt(x * x + y * y);
  Gradient g{std::cos(x + p_.a) + p_.b * std::cos(x), -(p_.e + p_.g) * std::sin(y)};
  if (r > 0.0) {
    const double db = -p_.c * p_.d * std::sin(p_.d * r) + p_.f * p_.f * std::cos(p_.f * r);
    g.dz_dx += db * x / r;
    g.dz_dy += db * y / r;
  }
  return g;
}

namespace {

// z1 = A(x) + B(r) + C(y) with A = sin(x + a) + b sin x, B = c cos(d r) + f sin(f r),
// C = (e + g) cos y. A' = cos(x + a) + b cos x = Re(e^{ix} (e^{ia} + b)) has amplitude
// |e^{ia} + b|; |C'| <= |e + g|; |B'| <= |c d| + f^2.
double a_slope(const SineTerrainParams& p) {
  return std::sqrt(std::max(0.0, 1.0 + p.b * p.b + 2.0 * p.b * std::cos(p.a)));
}
double b_slope(const SineTerrainParams& p) { return std::abs(p.c * p.d) + p.f * p.f; }

}  // namespace

double SineTerrain::slope_bound() const {
  // |grad z1| <= |(A', C')| + |B'| since grad r is a unit vector.
  return std::hypot(a_slope(p_), p_.e + p_.g) + b_slope(p_);
}

double SineTerrain::slope_bound_along(double ux, double uy) const {
  // d/dt z1(p + t u) = A'(x) ux + C'(y) uy + B'(r) (grad r . u), and |grad r . u| <= 1.
  return a_slope(p_) * std::abs(ux) + std::abs(p_.e + p_.g) * std::abs(uy) + b_slope(p_);
}

double SineTerrain::curvature_bound(double r_min) const {
  // docs/refinement.md §2: |A'' ux^2 + C'' uy^2| <= max(1 + |b|, |e| + |g|) and the Hessian of
  // B(r) has eigenvalues B'' and B'/r with |B''| <= |c| d^2 + |f|^3, |B'/r| <= |c| d^2 + f^2/r.
  const double ac = std::max(1.0 + std::abs(p_.b), std::abs(p_.e) + std::abs(p_.g));
  const double f2 = p_.f * p_.f;
  const double radial = f2 == 0.0 ? 0.0
                                  : (r_min > 0.0 ? std::max(std::abs(p_.f) * f2, f2 / r_min)
                                                 : std::numeric_limits<double>::infinity());
  return ac + std::abs(p_.c) * p_.d * p_.d + radial;
}

}  // namespace uavplan
