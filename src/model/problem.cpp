// From a validated Scenario to the concrete Problem: terrain, endpoint placement (spec section
// 2), lattice geometry (spec section 4) and the shared lattice tables.
#include <cmath>
#include <stdexcept>

#include "uavplan/core/error.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/geo_resolve.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

std::shared_ptr<const Terrain> make_terrain(const Scenario& scenario) {
  if (scenario.geo) return resolve_geo_scenario(scenario).terrain;
  if (scenario.terrain.kind == TerrainKind::sine) {
    // Eq. 3 always: with no peaks z2 is the empty sum 0, so the paper's map is max(z1, 0).
    return std::make_shared<ThreatTerrain>(
        std::make_shared<SineTerrain>(scenario.terrain.sine, scenario.terrain.extent),
        scenario.threats);
  }
  auto raster = std::make_shared<RasterTerrain>(
      RasterTerrain::load(scenario.terrain.raster_path, scenario.terrain.raster));
  // A measured elevation model is used as it is (ground below sea level stays below 0) unless
  // threat peaks are added to it.
  if (scenario.threats.empty()) return raster;
  return std::make_shared<ThreatTerrain>(std::move(raster), scenario.threats);
}

double place_endpoint_z(const Terrain& terrain, const Endpoint& e, const Constraints& c,
                        double h_z_km) {
  const double z = terrain.height_km(e.x_km, e.y_km) + std::max(e.agl_km, c.clearance_km);
  // The tolerance keeps an altitude that is already a multiple of h_z (up to rounding) in place.
  return std::ceil(z / h_z_km - 1e-9) * h_z_km;
}

const Lattice& Problem::lattice_geometry() const {
  if (!lattice_) throw std::logic_error("Problem built without its lattice (ProblemOptions)");
  return *lattice_;
}

const Lattice& Problem::lattice() const {
  const Lattice& lat = lattice_geometry();
  if (!lat.has_tables()) {
    throw std::logic_error("Problem built without the lattice's edge tables (ProblemOptions)");
  }
  return lat;
}

double Problem::plane_x(int k) const {
  if (k == n_ - 1) return target_.x;
  return start_.x + k * (target_.x - start_.x) / (n_ - 1);
}

namespace {

void check_on_map(const Extent& e, const Endpoint& p, const std::string& which) {
  if (p.x_km < e.x_min_km || p.x_km > e.x_max_km) {
    throw InputError(which + ".x_km", format_number(p.x_km),
                     "off the map: x must lie in [" + format_number(e.x_min_km) + ", " +
                         format_number(e.x_max_km) + "] km");
  }
  if (p.y_km < e.y_min_km || p.y_km > e.y_max_km) {
    throw InputError(which + ".y_km", format_number(p.y_km),
                     "off the map: y must lie in [" + format_number(e.y_min_km) + ", " +
                         format_number(e.y_max_km) + "] km");
  }
}

Vec3 place(const Terrain& t, const Endpoint& e, const Scenario& s, const std::string& which) {
  const double z = place_endpoint_z(t, e, s.constraints, s.lattice.h_z_km);
  if (z > s.constraints.z_max_km + 1e-12) {
    throw InputError(which, "placed at z = " + format_number(z) + " km",
                     "above constraints.z_max_km = " + format_number(s.constraints.z_max_km) +
                         " (terrain " + format_number(t.height_km(e.x_km, e.y_km)) +
                         " km + max(agl_km, clearance_km), raised to a multiple of h_z_km)");
  }
  return {e.x_km, e.y_km, z};
}

}  // namespace

Problem Problem::build(const Scenario& input, const ProblemOptions& options) {
  input.validate();
  Problem p;
  if (input.geo) {
    // The one conversion from degrees and metres into the km model (docs/real-terrain.md).
    GeoResolution geo = resolve_geo_scenario(input);
    p.scenario_ = std::move(geo.scenario);
    p.terrain_ = std::move(geo.terrain);
    p.geo_frame_ = std::move(geo.frame);
    p.geo_raster_info_ = std::move(geo.raster);
  } else {
    p.scenario_ = input;
    p.terrain_ = make_terrain(input);
  }
  const Scenario& scenario = p.scenario_;
  const Extent extent = p.terrain_->extent();
  check_on_map(extent, scenario.start, "start");
  check_on_map(extent, scenario.target, "target");
  p.start_ = place(*p.terrain_, scenario.start, scenario, "start");
  p.target_ = place(*p.terrain_, scenario.target, scenario, "target");

  const LatticeSpec& ls = scenario.lattice;
  const double span = scenario.target.x_km - scenario.start.x_km;
  if (ls.n) {
    p.n_ = *ls.n;
  } else {
    p.n_ = static_cast<int>(std::lround(span / ls.h_x_km)) + 1;
    if (p.n_ < 3) {
      throw InputError("lattice.h_x_km", format_number(ls.h_x_km),
                       "gives n = " + std::to_string(p.n_) +
                           " planes from S to T; need at least 3 (set a smaller step or lattice.n)");
    }
  }
  const double dx = span / (p.n_ - 1);
  // Spec section 4: lambda is per h_x of forward travel, so manoeuvres survive a change of n.
  p.l_y_ = std::max(1, static_cast<int>(std::lround(ls.lambda_y * dx / ls.h_x_km)));
  p.l_z_ = std::max(1, static_cast<int>(std::lround(ls.lambda_z * dx / ls.h_x_km)));
  if (std::ceil(extent.y_min_km / ls.h_y_km - 1e-9) > std::floor(extent.y_max_km / ls.h_y_km + 1e-9)) {
    throw InputError("lattice.h_y_km", format_number(ls.h_y_km),
                     "no multiple of h_y lies inside the map's y range");
  }

  if (options.build_lattice) {
    Stopwatch watch;
    LatticeOptions lo;
    lo.threads = options.threads;
    lo.certified_edges = options.certified_edges;
    lo.prune_unreachable = options.prune_unreachable;
    lo.tables = options.lattice_tables;
    lo.progress = options.progress;
    p.lattice_ = Lattice::build(p, lo);
    p.lattice_build_seconds_ = watch.seconds();
  }
  return p;
}

}  // namespace uavplan
