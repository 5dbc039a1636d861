// From a validated Scenario to the concrete Problem: terrain, endpoint placement (spec section
// 2), lattice geometry (spec section 4) and the shared lattice tables.
#include "uavplan/model/problem.hpp"

#include <cmath>
#include <stdexcept>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/geo_resolve.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

std::shared_ptr<const Terrain> make_terrain(const Scenario& scenario,
                                            std::uint64_t max_memory_bytes) {
  if (scenario.geo) return resolve_geo_scenario(scenario).terrain;
  if (scenario.terrain.kind == TerrainKind::sine) {
    // Eq. 3 always: with no peaks z2 is the empty sum 0, so the paper's map is max(z1, 0).
    return std::make_shared<ThreatTerrain>(
        std::make_shared<SineTerrain>(scenario.terrain.sine, scenario.terrain.extent),
        scenario.threats);
  }
  auto raster = std::make_shared<RasterTerrain>(
      RasterTerrain::load(scenario.terrain.raster_path, scenario.terrain.raster, max_memory_bytes));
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

const Lattice& Problem::lattice() const {
  if (!lattice_) throw std::logic_error("Problem built without its lattice (ProblemOptions)");
  return *lattice_;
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

// The JSON key of a length field in the scenario's own layout: "lattice.h_y_km" or, for a geo
// scenario, "lattice.h_y_m" (whose km value is derived from it).
std::string key(bool geo, const std::string& stem) { return stem + (geo ? "_m" : "_km"); }

// A count derived from input lengths must fit the int index arithmetic of the lattice.
void check_count(double count, const std::string& field, double value, const std::string& what) {
  if (count <= kMaxIndexCount) return;
  throw InputError(field, format_number(value),
                   "gives " + format_number(count) + " " + what + "; at most " +
                       format_number(kMaxIndexCount) + " are supported");
}

// The longest segment any node pair on the map can form is its diagonal; its sample count
// bounds every segment's (sample_intervals), so no planner or evaluator call can overflow it.
void check_sampling(const Extent& e, double step_km, bool geo) {
  const double diagonal_km = std::hypot(e.x_max_km - e.x_min_km, e.y_max_km - e.y_min_km);
  const double m = std::ceil(diagonal_km / step_km);
  if (m <= kMaxSampleIntervals) return;
  throw InputError(key(geo, "constraints.sampling_step"),
                   format_number(geo ? step_km * 1000.0 : step_km),
                   "a segment across the map's diagonal (" + format_number(diagonal_km) +
                       " km) would need " + format_number(m) + " sampling intervals; at most " +
                       std::to_string(static_cast<long>(kMaxSampleIntervals)) +
                       " per segment: use a larger step");
}

}  // namespace

Problem Problem::build(const Scenario& input, const ProblemOptions& options) {
  input.validate();
  if (options.threads > kMaxThreads) {
    throw InputError("threads", std::to_string(options.threads),
                     "must be at most " + std::to_string(kMaxThreads));
  }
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
    p.terrain_ = make_terrain(input, options.max_memory_bytes);
  }
  const Scenario& scenario = p.scenario_;
  const Extent extent = p.terrain_->extent();
  check_on_map(extent, scenario.start, "start");
  check_on_map(extent, scenario.target, "target");
  p.start_ = place(*p.terrain_, scenario.start, scenario, "start");
  p.target_ = place(*p.terrain_, scenario.target, scenario, "target");

  const LatticeSpec& ls = scenario.lattice;
  const bool geo = input.geo.has_value();
  const double span = scenario.target.x_km - scenario.start.x_km;
  // Sizes in double first: a tiny step must give a message, not an overflowing cast.
  const double n = ls.n ? *ls.n : std::round(span / ls.h_x_km) + 1.0;
  if (n < 3) {
    throw InputError(key(geo, "lattice.h_x"), format_number(geo ? input.geo->h_x_m : ls.h_x_km),
                     "gives n = " + format_number(n) +
                         " planes from S to T; need at least 3 (set a smaller step or lattice.n)");
  }
  const double dx = span / (n - 1);
  // Spec section 4: lambda is per h_x of forward travel, so manoeuvres survive a change of n.
  const double l_y = std::max(1.0, std::round(ls.lambda_y * dx / ls.h_x_km));
  const double l_z = std::max(1.0, std::round(ls.lambda_z * dx / ls.h_x_km));
  const double row_lo = std::ceil(extent.y_min_km / ls.h_y_km - 1e-9);
  const double row_hi = std::floor(extent.y_max_km / ls.h_y_km + 1e-9);
  if (row_lo > row_hi) {
    throw InputError(key(geo, "lattice.h_y"), format_number(geo ? input.geo->h_y_m : ls.h_y_km),
                     "no multiple of h_y lies inside the map's y range");
  }
  LatticeOptions lo;
  lo.threads = options.threads;
  lo.certified_edges = options.certified_edges;
  lo.prune_unreachable = options.prune_unreachable;
  lo.max_memory_bytes = options.max_memory_bytes;
  lo.progress = options.progress;
  // The memory a lattice needs is said before any count limit, so that an over-large lattice is
  // refused with its estimate.
  if (options.build_lattice) {
    check_memory(estimate_lattice_memory(
                     make_lattice_shape(scenario, extent, p.start_, p.target_, n, l_y, l_z), lo),
                 options.max_memory_bytes, "lattice tables", lattice_size_keys(geo));
  }
  check_sampling(extent, scenario.constraints.sampling_step_km, geo);
  check_count(n, key(geo, "lattice.h_x"), geo ? input.geo->h_x_m : ls.h_x_km, "planes from S to T");
  p.n_ = static_cast<int>(n);
  // The decisions per node, (2 l_y + 1)(2 l_z + 1), index the edge tables in int.
  check_count((2.0 * l_y + 1.0) * (2.0 * l_z + 1.0), "lattice.lambda_y", ls.lambda_y,
              "decisions per node ((2 l_y + 1)(2 l_z + 1), with lattice.lambda_z)");
  p.l_y_ = static_cast<int>(l_y);
  p.l_z_ = static_cast<int>(l_z);
  // Rows and levels are ints in the lattice (absolute row i: y = i h_y); the nodes of a plane
  // are indexed in int too. Evaluation alone needs neither (a z_max of 1e308 is a valid ceiling).
  if (options.build_lattice) {
    // A row plus a move (edge_target: row + di) stays an int too.
    check_count(std::max(std::abs(row_lo), std::abs(row_hi)) + l_y, key(geo, "lattice.h_y"),
                geo ? input.geo->h_y_m : ls.h_y_km,
                "as the row index of the map's edge (plus l_y)");
    const double levels = std::floor(scenario.constraints.z_max_km / ls.h_z_km + 1e-9) + 1.0;
    check_count(levels, key(geo, "lattice.h_z"), geo ? input.geo->h_z_m : ls.h_z_km,
                "altitude levels up to " + key(geo, "constraints.z_max"));
    // The turn table of a plane is indexed in int: rows x (2 l_y + 1)^2 entries.
    check_count((row_hi - row_lo + 1.0) * (2.0 * l_y + 1.0) * (2.0 * l_y + 1.0),
                key(geo, "lattice.h_y"), geo ? input.geo->h_y_m : ls.h_y_km,
                "turn table entries per plane (rows x (2 l_y + 1)^2, with lattice.lambda_y)");
    check_count((row_hi - row_lo + 1.0) * levels, key(geo, "lattice.h_y"),
                geo ? input.geo->h_y_m : ls.h_y_km,
                "nodes per plane (rows x levels, with " + key(geo, "lattice.h_z") + " and " +
                    key(geo, "constraints.z_max") + ")");
  }

  if (options.build_lattice) {
    Stopwatch watch;
    // A bad_alloc the estimate did not foresee (memory taken by others) names what failed.
    p.lattice_ =
        allocating("lattice tables", lattice_size_keys(geo), [&] { return Lattice::build(p, lo); });
    p.lattice_build_seconds_ = watch.seconds();
  }
  return p;
}

}  // namespace uavplan
