// A regular-grid elevation model read through GDAL, interpolated bilinearly between cell centres.
// In this version the raster's own coordinates are taken as the scenario's frame, scaled by
// xy_to_km and z_to_km (e.g. 0.001 for metres); geo-referencing comes with the real-terrain work.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

struct RasterOptions {
  double xy_to_km = 1.0;  // multiply raster x/y coordinates by this to get km
  // Multiply the band's heights by this to get km. The heights are GDAL's (stored value times the
  // band's scale plus its offset); a band whose unit type is feet is converted to metres first,
  // so z_to_km = 0.001 reads it right; an unknown unit type is refused.
  double z_to_km = 1.0;
  bool allow_remote = false;  // terrain.allow_remote: let GDAL open URLs etc. (raster_source.hpp)
};

class RasterTerrain final : public Terrain {
 public:
  // Throws InputError (field "terrain.path") when the file is missing, not a raster, declares a
  // height unit other than metres or feet, or holds no-data cells (the no-data value or GDAL's
  // mask band: per-dataset, per-band or alpha).
  // The grid (read buffer and heights, 16 bytes per cell) is checked against max_memory_bytes
  // (0 = default, core/budget.hpp) before it is allocated.
  static RasterTerrain load(const std::string& path, const RasterOptions& options,
                            std::uint64_t max_memory_bytes = 0);
  // Grid given directly: heights_km row-major, row 0 at y = y0_km (south), column 0 at x0_km.
  RasterTerrain(int cols, int rows, double x0_km, double y0_km, double cell_x_km, double cell_y_km,
                std::vector<double> heights_km, std::string source);

  double height_km(double x_km, double y_km) const override;
  Extent extent() const override;
  // Largest gradient norm of the bilinear surface: per cell, the steepest edge in x and in y.
  double slope_bound() const override { return slope_bound_; }
  std::string describe() const override { return "raster " + source_; }
  // Bilinear partial derivatives of the cell height_km interpolates in (the west/south cell at
  // an edge, as height_km picks it).
  std::optional<Gradient> gradient(double x_km, double y_km) const override;
  // Exact, cell by cell (src/terrain/raster_segment.cpp): along a line the bilinear surface is a
  // quadratic between consecutive cell-edge crossings.
  std::optional<SegmentMinimum> exact_min_margin(const Vec3& a, const Vec3& b,
                                                 double clearance_km) const override;
  // The largest |z00 - z10 - z01 + z11| / (cell_x cell_y) of a cell: the curvature inside cells
  // (not across their edges, where the surface has kinks; curvature_bound stays +inf).
  double piece_curvature_bound(double r_min_km) const override;
  // The same over the cells that meet `box` (clamped to the grid).
  double piece_curvature_bound_in(const Extent& box, double r_min_km) const override;
  // The largest grid value of the cells that meet `box` (clamped to the grid).
  double max_height_in(const Extent& box) const override;
  int cols() const { return cols_; }
  int rows() const { return rows_; }
  // The grid, for exact cell-by-cell work (model/certified.hpp): cell centre (c, r) is at
  // (x0 + c * cell_x, y0 + r * cell_y) and holds value(c, r).
  double x0_km() const { return x0_km_; }
  double y0_km() const { return y0_km_; }
  double cell_x_km() const { return cell_x_km_; }
  double cell_y_km() const { return cell_y_km_; }
  double value(int c, int r) const { return z_km_[static_cast<std::size_t>(r) * cols_ + c]; }

 private:
  // The cell holding (x, y): its south-west height and the fractions across it.
  struct Cell {
    const double* row0;
    double tx;
    double ty;
  };
  Cell locate(double x, double y) const;
  // The cells (c0..c1, r0..r1, by south-west corner) that meet a box, clamped to the grid.
  struct CellRange {
    int c0, c1, r0, r1;
  };
  CellRange cells_meeting(const Extent& box) const;

  int cols_;
  int rows_;
  double x0_km_;  // centre of cell (0, 0)
  double y0_km_;
  double cell_x_km_;
  double cell_y_km_;
  std::vector<double> z_km_;
  std::string source_;
  double slope_bound_ = 0.0;
};

}  // namespace uavplan
