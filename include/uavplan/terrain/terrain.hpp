// The one height interface: z(x, y) in km over a rectangular extent in km. Every planner and the
// evaluator see terrain only through it, so an analytic surface and a raster DEM are
// interchangeable (docs/problem.md section 1). What the certified clearance check and the
// refinement need beyond heights are capabilities declared here too, so no code needs the concrete
// class.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "uavplan/core/vec3.hpp"

namespace uavplan {

// The smallest clearance margin z(t) - clearance - height over a straight segment, where a
// terrain can compute it exactly (Terrain::exact_min_margin): attained at parameter t (point
// a + (b - a) t), found with `evaluations` height evaluations. km.
// Horizontal gradient of a height surface (km of height per km), Terrain::gradient's value.
struct Gradient {
  double dz_dx = 0.0;
  double dz_dy = 0.0;
};

struct SegmentMinimum {
  double margin_km = std::numeric_limits<double>::infinity();
  double t = 0.0;
  long evaluations = 0;
};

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
  // gradient of one adjacent smooth piece. Empty when the terrain offers none; the refinement
  // (refine/refine.hpp) then cannot run on it.
  virtual std::optional<Gradient> gradient(double x_km, double y_km) const {
    (void)x_km;
    (void)y_km;
    return std::nullopt;
  }

  // Capabilities the certified clearance check (model/certified.hpp) and the refinement use in
  // place of knowing the concrete class. Each default is the generic, still-correct behaviour; a
  // terrain that declares nothing is certified from slope_bound() alone (docs/library.md says
  // what a user terrain must provide for a certified clearance).

  // H with |d^2 z / ds^2| <= H along every horizontal line, at points at least r_min_km from
  // the frame's origin (x, y) = (0, 0), for each smooth branch of the surface (see max_of). The
  // origin is eq. 1's cone point, where the paper's terrain has no curvature bound; a terrain
  // without such a point ignores r_min_km. +inf (default) when unknown or when the surface has
  // kinks (a raster's cell edges). Between samples h apart on such a line, a margin >= H h^2 / 8
  // at the samples proves the stretch clear.
  virtual double curvature_bound(double r_min_km) const {
    (void)r_min_km;
    return std::numeric_limits<double>::infinity();
  }
  // The same inside the surface's smooth pieces only, the kinks between them ignored (a raster:
  // the largest |d^2 z / ds^2| inside a bilinear cell). Not a certificate: the refinement spaces
  // its clearance margin with it and verifies every point it accepts. Default: curvature_bound
  // where finite, else 0 (nothing known: no margin between samples).
  virtual double piece_curvature_bound(double r_min_km) const {
    const double h = curvature_bound(r_min_km);
    return h < std::numeric_limits<double>::infinity() ? h : 0.0;
  }
  // piece_curvature_bound over the part of the surface inside `box` only (a raster: the cells
  // that meet it). The refinement keeps each segment inside a known box during a round, so a
  // steep cell elsewhere need not widen its margin. Default: the bound over the whole surface.
  virtual double piece_curvature_bound_in(const Extent& box, double r_min_km) const {
    (void)box;
    return piece_curvature_bound(r_min_km);
  }
  // An upper bound of height_km over the box (points outside the extent read as height_km reads
  // them), for the corners of the path as flown (model/flight.hpp). A raster: the largest grid
  // value of the cells that meet the box (a bilinear cell never exceeds its corners). Default:
  // the height at the box's centre plus slope_bound() times its half-diagonal (+inf when no slope
  // bound is known), true of any surface with that Lipschitz constant.
  virtual double max_height_in(const Extent& box) const {
    const double cx = 0.5 * (box.x_min_km + box.x_max_km), cy = 0.5 * (box.y_min_km + box.y_max_km);
    const double half = 0.5 * std::hypot(box.x_max_km - box.x_min_km, box.y_max_km - box.y_min_km);
    const double slope = slope_bound();
    if (!(slope < std::numeric_limits<double>::infinity())) {
      return std::numeric_limits<double>::infinity();
    }
    return height_km(cx, cy) + slope * half;
  }
  // The exact minimum over the closed segment a -> b of a.z + (b.z - a.z) t - clearance_km -
  // height_km(a + (b - a) t), for a surface whose structure allows it (a bilinear raster: a
  // quadratic between consecutive cell-edge crossings). Empty (default) when the terrain cannot;
  // the certified check then bounds the minimum by branch and bound from slope_bound() and
  // curvature_bound().
  virtual std::optional<SegmentMinimum> exact_min_margin(const Vec3& a, const Vec3& b,
                                                         double clearance_km) const {
    (void)a;
    (void)b;
    (void)clearance_km;
    return std::nullopt;
  }
  // Paper eq. 3's structure: height_km is max(base, overlay) of two terrains over the same
  // extent (ThreatTerrain: the base and the sum of the Gaussian peaks; overlay null when it has
  // none). The certified check bounds each smooth branch on its own, and the source check of a
  // geo scenario lays the overlay over the source DEM as it lies over the base. Default: one
  // surface, both null.
  // Shares ownership of the two surfaces, so a MaxOf stays valid after the terrain that made it.
  struct MaxOf {
    std::shared_ptr<const Terrain> base;
    std::shared_ptr<const Terrain> overlay;
  };
  virtual MaxOf max_of() const { return {}; }

  // One line for result files and tables, e.g. "sine (paper eq. 1)".
  virtual std::string describe() const = 0;
};

}  // namespace uavplan
