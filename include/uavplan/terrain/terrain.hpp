// The one height interface: z(x, y) in km over a rectangular extent in km. Every planner and the
// evaluator see terrain only through it, so an analytic surface and a raster DEM are
// interchangeable (spec section 1).
#pragma once

#include <string>

namespace uavplan {

struct Extent {
  double x_min_km = 0.0;
  double x_max_km = 0.0;
  double y_min_km = 0.0;
  double y_max_km = 0.0;
  bool contains(double x_km, double y_km) const {
    return x_km >= x_min_km && x_km <= x_max_km && y_km >= y_min_km && y_km <= y_max_km;
  }
};

class Terrain {
 public:
  virtual ~Terrain() = default;
  // Height of the obstacle surface at (x, y); defined on the whole extent().
  virtual double height_km(double x_km, double y_km) const = 0;
  virtual Extent extent() const = 0;
  // A Lipschitz constant of height_km over the extent (km of height per km of horizontal
  // distance), or +inf when none is known. The lattice uses it to skip clearance samples that are
  // provably clear; docs/model.md derives the analytic bounds.
  virtual double slope_bound() const = 0;
  // A Lipschitz constant of height_km along lines of horizontal direction (ux, uy), a unit
  // vector: |z(p + t u) - z(p)| <= bound |t|. Never above slope_bound(); for the analytic terrain
  // it is a third smaller along x, the direction most lattice segments take. Default:
  // slope_bound().
  virtual double slope_bound_along(double ux, double uy) const {
    (void)ux;
    (void)uy;
    return slope_bound();
  }
  // Horizontal gradient (dz/dx, dz/dy) of height_km at (x, y), in closed form where the surface
  // has one (eq. 1-3 differentiate analytically; a bilinear raster cell is a polynomial). At a
  // kink (the max of eq. 3, a raster cell edge, the cone point of eq. 1 at the origin) it is the
  // gradient of one adjacent smooth piece. Returns false when the terrain offers none; the
  // refinement (refine/refine.hpp) then cannot run on it.
  virtual bool gradient(double x_km, double y_km, double& gx, double& gy) const {
    (void)x_km;
    (void)y_km;
    gx = gy = 0.0;
    return false;
  }
  // One line for result files and tables, e.g. "sine (paper eq. 1)".
  virtual std::string describe() const = 0;
};

}  // namespace uavplan
