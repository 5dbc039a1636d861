// Paper eq. 1, term by term in the printed order (the order matters for bit-identical results
// between every caller).
#include <cmath>

#include "uavplan/terrain/sine_terrain.hpp"

namespace uavplan {

double SineTerrain::height_km(double x, double y) const {
  const double r = std::sqrt(x * x + y * y);
  const double cos_y = std::cos(y);
  return std::sin(x + p_.a) + p_.b * std::sin(x) + p_.c * std::cos(p_.d * r) + p_.e * cos_y +
         p_.f * std::sin(p_.f * r) + p_.g * cos_y;
}

double SineTerrain::slope_bound() const {
  // z1 = A(x) + B(r) + C(y) with A = sin(x + a) + b sin x, B = c cos(d r) + f sin(f r),
  // C = (e + g) cos y; |grad z1| <= |(A', C')| + |B'| since grad r is a unit vector.
  const double ax = 1.0 + std::abs(p_.b);
  const double cy = std::abs(p_.e) + std::abs(p_.g);
  return std::sqrt(ax * ax + cy * cy) + std::abs(p_.c * p_.d) + p_.f * p_.f;
}

}  // namespace uavplan
