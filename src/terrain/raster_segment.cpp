// The raster's exact capabilities (terrain/terrain.hpp): the minimum clearance margin along a
// segment, cell by cell, and the curvature inside its cells. Kept apart from the GDAL loading in
// raster_terrain.cpp: this is arithmetic on the grid alone.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "uavplan/terrain/raster_terrain.hpp"

namespace uavplan {

namespace {

// Parameters t in (0, 1) where f0 + k t crosses an integer in [0, n - 1]: the cell edges of one
// axis along the segment.
void edge_crossings(double f0, double k, int n, std::vector<double>& ts) {
  if (k == 0.0) return;
  const double f1 = f0 + k;
  const int lo = std::max(0, static_cast<int>(std::ceil(std::min(f0, f1))));
  const int hi = std::min(n - 1, static_cast<int>(std::floor(std::max(f0, f1))));
  for (int i = lo; i <= hi; ++i) {
    const double t = (i - f0) / k;
    if (t > 0.0 && t < 1.0) ts.push_back(t);
  }
}

}  // namespace

std::optional<SegmentMinimum> RasterTerrain::exact_min_margin(const Vec3& a, const Vec3& b,
                                                              double clearance_km) const {
  // In cell (c, r) with local coordinates tx = fx - c, ty = fy - r, both linear in t along the
  // line, z = z00 + A tx + B ty + E tx ty (A = z10 - z00, B = z01 - z00, E = z00 - z10 - z01 +
  // z11): a quadratic in t between consecutive cell-edge crossings. Its minimum on a piece is at
  // an end or at the vertex, where g'(t) = 0.
  SegmentMinimum out;
  const double cx = cell_x_km_, cy = cell_y_km_;
  const double fx0 = (a.x - x0_km_) / cx, fy0 = (a.y - y0_km_) / cy;
  const double kx = (b.x - a.x) / cx, ky = (b.y - a.y) / cy;
  const double dz = b.z - a.z;
  std::vector<double> ts = {0.0, 1.0};
  edge_crossings(fx0, kx, cols_, ts);
  edge_crossings(fy0, ky, rows_, ts);
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
  auto consider = [&](double t) {
    ++out.evaluations;
    const double v = a.z + (b.z - a.z) * t - clearance_km -
                     height_km(a.x + (b.x - a.x) * t, a.y + (b.y - a.y) * t);
    if (v < out.margin_km) {
      out.margin_km = v;
      out.t = t;
    }
  };
  consider(ts[0]);
  for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
    const double t0 = ts[i], t1 = ts[i + 1];
    consider(t1);
    const double tm = 0.5 * (t0 + t1);
    // The cell height_km uses on this piece's interior (clamped at the grid's border, where the
    // surface is constant across the border).
    const double fxm = fx0 + kx * tm, fym = fy0 + ky * tm;
    const int c = std::clamp(static_cast<int>(std::floor(fxm)), 0, cols_ - 2);
    const int rr = std::clamp(static_cast<int>(std::floor(fym)), 0, rows_ - 2);
    const bool x_in = fxm >= 0.0 && fxm <= cols_ - 1;
    const bool y_in = fym >= 0.0 && fym <= rows_ - 1;
    const double px = x_in ? fx0 - c : std::clamp(fxm, 0.0, cols_ - 1.0) - c;
    const double py = y_in ? fy0 - rr : std::clamp(fym, 0.0, rows_ - 1.0) - rr;
    const double ex = x_in ? kx : 0.0, ey = y_in ? ky : 0.0;
    const double z00 = value(c, rr), z10 = value(c + 1, rr);
    const double z01 = value(c, rr + 1), z11 = value(c + 1, rr + 1);
    const double ca = z10 - z00, cb = z01 - z00, e = z00 - z10 - z01 + z11;
    // tx = px + ex t, ty = py + ey t; g'' = -2 E ex ey; vertex where g' = 0.
    const double curv = -2.0 * e * ex * ey;
    if (curv > 0.0) {
      const double slope0 = dz - (ca * ex + cb * ey + e * (ex * py + ey * px));
      const double tv = slope0 / (2.0 * e * ex * ey);
      if (tv > t0 && tv < t1) consider(tv);
    }
  }
  return out;
}

double RasterTerrain::piece_curvature_bound(double r_min_km) const {
  return piece_curvature_bound_in(extent(), r_min_km);
}

RasterTerrain::CellRange RasterTerrain::cells_meeting(const Extent& box) const {
  // Cell (c, row) spans centres c .. c + 1 and row .. row + 1; it meets the box when those
  // ranges overlap the box's (in fractional cell coordinates). Clamped to the grid, as
  // height_km clamps points onto it.
  const auto first = [](double f, int n) {
    return std::clamp(static_cast<int>(std::floor(f)), 0, std::max(0, n - 2));
  };
  return {first((box.x_min_km - x0_km_) / cell_x_km_, cols_),
          first((box.x_max_km - x0_km_) / cell_x_km_, cols_),
          first((box.y_min_km - y0_km_) / cell_y_km_, rows_),
          first((box.y_max_km - y0_km_) / cell_y_km_, rows_)};
}

double RasterTerrain::max_height_in(const Extent& box) const {
  // A bilinear cell is a convex combination of its four corners, so none of its points is higher.
  const CellRange cells = cells_meeting(box);
  double top = -std::numeric_limits<double>::infinity();
  for (int row = cells.r0; row <= std::min(cells.r1 + 1, rows_ - 1); ++row) {
    for (int c = cells.c0; c <= std::min(cells.c1 + 1, cols_ - 1); ++c) {
      top = std::max(top, value(c, row));
    }
  }
  return top;
}

double RasterTerrain::piece_curvature_bound_in(const Extent& box, double) const {
  // d^2 z / ds^2 of z00 + A tx + B ty + E tx ty along direction u is 2 E ux uy / (cx cy), at
  // most |E| / (cx cy).
  const CellRange cells = cells_meeting(box);
  const int c0 = cells.c0, c1 = cells.c1, r0 = cells.r0, r1 = cells.r1;
  double e = 0.0;
  for (int row = r0; row <= r1 && row + 1 < rows_; ++row) {
    for (int c = c0; c <= c1 && c + 1 < cols_; ++c) {
      e = std::max(e, std::abs(value(c, row) - value(c + 1, row) - value(c, row + 1) +
                               value(c + 1, row + 1)));
    }
  }
  return e / (cell_x_km_ * cell_y_km_);
}

}  // namespace uavplan
