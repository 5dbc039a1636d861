// The parts of a map that the figures (plot.cpp) and the 3-D view (view.cpp) both draw: the
// ground the aircraft flies over and the corridor's rectangle. One definition, so that a figure
// and the page of the same result show the same ground and the same band.
#pragma once

#include <algorithm>

#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan::detail {

// The source DEM of a geo scenario (the planning grid is an upper envelope of it), the
// problem's terrain otherwise.
inline double ground_km(const Problem& problem, double x_km, double y_km) {
  if (const SourceRaster* src = problem.source_raster()) return src->height_km(x_km, y_km);
  return problem.terrain().height_km(x_km, y_km);
}

struct MapRect {
  double x0_km, x1_km, y0_km, y1_km;
};

// The band the lattice spans: the planes from S to T and, for a geo scenario, the corridor's
// half width either side of the S-T line; the paper's rows cover the whole map.
inline MapRect corridor_rect(const Problem& problem) {
  const Extent e = problem.terrain().extent();
  MapRect r{std::min(problem.start().x, problem.target().x),
            std::max(problem.start().x, problem.target().x), e.y_min_km, e.y_max_km};
  if (problem.scenario().geo) {
    const double half = problem.scenario().geo->corridor_half_width_m * 1e-3;
    r.y0_km = std::max(e.y_min_km, std::min(problem.start().y, problem.target().y) - half);
    r.y1_km = std::min(e.y_max_km, std::max(problem.start().y, problem.target().y) + half);
  }
  return r;
}

}  // namespace uavplan::detail
