// From a validated Scenario to the concrete Problem: terrain, endpoint placement (docs/problem.md
// section 2), lattice geometry (docs/problem.md section 4) and the shared lattice tables.
#include "uavplan/model/problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/geo_resolve.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

std::shared_ptr<const Terrain> make_terrain(const Scenario& scenario,
                                            std::uint64_t max_memory_bytes) {
  if (scenario.geo) return resolve_geo_scenario(scenario, max_memory_bytes).terrain;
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
  // The boundary rule keeps an altitude that is already a multiple of h_z (up to rounding) in
  // place.
  return first_multiple(z, h_z_km) * h_z_km;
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

double Problem::plane_x(int k) const { return lattice_plane_x(start_, target_, n_, k); }

LatticeSite Problem::lattice_site() const {
  return {scenario_, terrain_, start_, target_, n_, l_y_, l_z_, negated_floor_};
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
  const double z_max = s.constraints.z_max_km;
  if (!within_bounds(z, -Lattice::kInfinity, z_max)) {
    // Named in the user's own keys and units (a geo scenario's are metres AMSL).
    const std::string agl = s.geo ? which + ".alt_m" : which + ".agl_km";
    throw InputError(which, "placed at z = " + user_length(s, z),
                     "above " + length_key(s, LengthField::z_max) + " = " + user_length(s, z_max) +
                         " (terrain " + user_length(s, t.height_km(e.x_km, e.y_km)) + " + max(" +
                         agl + ", " + length_key(s, LengthField::clearance) +
                         "), raised to a multiple of " + length_key(s, LengthField::h_z) + ")");
  }
  // A geo problem's endpoints keep the mission inset below z_max, as its lattice's levels.
  return {e.x_km, e.y_km, snap_inside(z, 0.0, z_max, s.geo ? kMissionInsetKm : 0.0)};
}

// v rounded up to a multiple of quantum: a suggested setting must suffice, not fall just short.
// The last rounding to 1e-9 removes the binary noise of k * quantum (12.732000000000001), so
// the value prints as the user would type it.
double round_up(double v, double quantum) {
  return std::round(std::ceil(v / quantum - 1e-9) * quantum * 1e9) / 1e9;
}

// The lattice's reach against the aircraft's limits (LatticeCap; docs/model.md, "Lattice
// settings that cap the aircraft"). A move changes the level by at most l_z over at least the
// plane spacing dx, and the heading by at most atan(l_y h_y / dx) either side of the plane
// normal, so between two moves the turn is at most twice that.
std::vector<LatticeCap> find_lattice_caps(const Scenario& s, double dx, int l_y, int l_z) {
  const LatticeSpec& ls = s.lattice;
  const Constraints& c = s.constraints;
  const double step_quantum_km = s.geo ? 1e-5 : 1e-3;  // suggested steps: to 1 cm or 1 m
  std::vector<LatticeCap> caps;
  // One angle limit against the lattice's reach through perturbation `l` of step `h`; `half`:
  // the limit is reached by two moves (the turn), so each must reach half of it.
  auto check = [&](LatticeCap::Kind kind, const std::string& key, double limit_deg, int l, double h,
                   const std::string& lambda_key, const std::string& step_key, const char* what,
                   bool half) {
    const double per_move = std::atan(l * h / dx);
    const double expressible = rad_to_deg(half ? 2.0 * per_move : per_move);
    if (!(expressible < limit_deg - 1e-9)) return;
    const double need_tan = std::tan(deg_to_rad(half ? 0.5 * limit_deg : limit_deg));
    // Perturbation that reaches the limit, and the lambda giving it (l = round(lambda dx / h_x)).
    // In double: a tiny step needs a perturbation past any int (the count rules refuse it later).
    const double l_needed = std::ceil(need_tan * dx / h - 1e-9);
    LatticeCap cap;
    cap.kind = kind;
    cap.limit_key = key;
    cap.limit_deg = limit_deg;
    cap.expressible_deg = expressible;
    cap.lambda_key = lambda_key;
    cap.lambda_needed = round_up(l_needed * ls.h_x_km / dx, 1e-3);
    cap.step_key = step_key;
    cap.step_needed = round_up(need_tan * dx / l, step_quantum_km);
    std::ostringstream os;
    os.precision(4);
    os << "the lattice caps the " << what << " at " << expressible << " deg, below " << key << " = "
       << format_number(limit_deg) << ": " << (half ? "two moves" : "a move") << " of at most " << l
       << (half ? " rows of " : " levels of ") << step_key << " = " << user_length(s, h)
       << " per plane spacing of " << user_length(s, round_up(dx, step_quantum_km))
       << " cannot express more; " << lambda_key << " >= " << format_number(cap.lambda_needed)
       << " (now " << format_number(half ? ls.lambda_y : ls.lambda_z) << ") or " << step_key
       << " >= " << user_length(s, cap.step_needed) << " would express it";
    cap.message = os.str();
    caps.push_back(std::move(cap));
  };
  const std::string h_y_key = length_key(s, LengthField::h_y);
  const std::string h_z_key = length_key(s, LengthField::h_z);
  if (c.max_dive_deg) {
    check(LatticeCap::Kind::climb, "constraints.max_climb_deg", c.max_climb_deg, l_z, ls.h_z_km,
          "lattice.lambda_z", h_z_key, "climb", false);
    check(LatticeCap::Kind::dive, "constraints.max_dive_deg", *c.max_dive_deg, l_z, ls.h_z_km,
          "lattice.lambda_z", h_z_key, "dive", false);
  } else {
    check(LatticeCap::Kind::climb, "constraints.max_climb_deg", c.max_climb_deg, l_z, ls.h_z_km,
          "lattice.lambda_z", h_z_key, "climb and dive", false);
  }
  check(LatticeCap::Kind::turn, "constraints.max_turn_deg", c.max_turn_deg, l_y, ls.h_y_km,
        "lattice.lambda_y", h_y_key, "turn", true);
  return caps;
}

// A terrain of the caller's own gets the checks a scenario's terrain gets from validate() and
// the loaders: a finite, non-empty extent and a slope bound that is a number (+inf allowed).
void check_user_terrain(const Terrain& t) {
  const Extent e = t.extent();
  const std::string extent_text = "x [" + format_number(e.x_min_km) + ", " +
                                  format_number(e.x_max_km) + "], y [" + format_number(e.y_min_km) +
                                  ", " + format_number(e.y_max_km) + "] km";
  if (!std::isfinite(e.x_min_km) || !std::isfinite(e.x_max_km) || !std::isfinite(e.y_min_km) ||
      !std::isfinite(e.y_max_km)) {
    throw InputError("terrain.extent", extent_text, "every bound must be finite");
  }
  if (!(e.x_max_km > e.x_min_km) || !(e.y_max_km > e.y_min_km)) {
    throw InputError("terrain.extent", extent_text, "must have x_max > x_min and y_max > y_min");
  }
  const double slope = t.slope_bound();
  if (!(slope >= 0.0)) {
    throw InputError("terrain.slope_bound", format_number(slope),
                     "must be >= 0 (+inf when no bound is known)");
  }
}

// A count derived from input lengths must fit the int index arithmetic of the lattice.
void check_count(double count, const std::string& field, double value, const std::string& what) {
  if (count <= kMaxIndexCount) return;
  throw InputError(field, format_number(value),
                   "gives " + format_number(count) + " " + what + "; at most " +
                       format_number(kMaxIndexCount) + " are supported");
}

// The longest segment any node pair on the map can form is its diagonal; its sample count
// bounds every segment's (sample_intervals), so no planner or evaluator call can overflow it.
void check_sampling(const Extent& e, const Scenario& scenario) {
  const double step_km = scenario.constraints.sampling_step_km;
  const double diagonal_km = std::hypot(e.x_max_km - e.x_min_km, e.y_max_km - e.y_min_km);
  const double m = std::ceil(diagonal_km / step_km);
  if (m <= kMaxSampleIntervals) return;
  throw InputError(length_key(scenario, LengthField::sampling_step),
                   user_length_number(scenario, step_km),
                   "a segment across the map's diagonal (" + format_number(diagonal_km) +
                       " km) would need " + format_number(m) + " sampling intervals; at most " +
                       std::to_string(static_cast<long>(kMaxSampleIntervals)) +
                       " per segment: use a larger step");
}

}  // namespace

std::vector<std::string> Problem::warnings() const {
  std::vector<std::string> out;
  for (const LatticeCap& cap : lattice_caps_) out.push_back(cap.message);
  return out;
}

Problem Problem::build(const Scenario& input, const ProblemOptions& options) {
  return build_over(input, nullptr, options);
}

Problem Problem::build(const Scenario& input, std::shared_ptr<const Terrain> terrain,
                       const ProblemOptions& options) {
  if (!terrain) throw InputError("terrain", "null", "must point to a terrain");
  check_user_terrain(*terrain);
  return build_over(input, std::move(terrain), options);
}

namespace {

// The lattice's counts from the scenario (docs/problem.md section 4), each checked in double before
// it becomes an int.
struct LatticeSizes {
  double n, dx, l_y, l_z, row_lo, row_hi;
};

LatticeSizes lattice_sizes(const Scenario& scenario, const Extent& extent) {
  const LatticeSpec& ls = scenario.lattice;
  const double span = scenario.target.x_km - scenario.start.x_km;
  LatticeSizes z;
  // Sizes in double first: a tiny step must give a message, not an overflowing cast.
  z.n = ls.n ? *ls.n : std::round(span / ls.h_x_km) + 1.0;
  if (z.n < 3) {
    throw InputError(
        length_key(scenario, LengthField::h_x), user_length_number(scenario, ls.h_x_km),
        "gives n = " + format_number(z.n) + " planes over the " + user_length(scenario, span) +
            " from S to T; need at least 3 (set a smaller step or lattice.n)");
  }
  z.dx = span / (z.n - 1);
  // Docs/problem.md section 4: lambda is per h_x of forward travel, so manoeuvres survive a change
  // of n.
  z.l_y = std::max(1.0, std::round(ls.lambda_y * z.dx / ls.h_x_km));
  z.l_z = std::max(1.0, std::round(ls.lambda_z * z.dx / ls.h_x_km));
  z.row_lo = first_multiple(extent.y_min_km, ls.h_y_km);
  z.row_hi = last_multiple(extent.y_max_km, ls.h_y_km);
  if (z.row_lo > z.row_hi) {
    throw InputError(length_key(scenario, LengthField::h_y),
                     user_length_number(scenario, ls.h_y_km),
                     "no multiple of it lies inside the map's y range [" +
                         user_length(scenario, extent.y_min_km) + ", " +
                         user_length(scenario, extent.y_max_km) + "]");
  }
  return z;
}

// Rows and levels are ints in the lattice (absolute row i: y = i h_y); the nodes of a plane are
// indexed in int too. Evaluation alone needs neither (a z_max of 1e308 is a valid ceiling).
void check_lattice_counts(const Scenario& scenario, const Scenario& input, const LatticeSizes& z) {
  const LatticeSpec& ls = scenario.lattice;
  const bool geo = input.geo.has_value();
  const double h_y_user = geo ? input.geo->h_y_m : ls.h_y_km;
  // A row plus a move (edge_target: row + di) stays an int too.
  check_count(std::max(std::abs(z.row_lo), std::abs(z.row_hi)) + z.l_y,
              length_key(scenario, LengthField::h_y), h_y_user,
              "as the row index of the map's edge (plus l_y)");
  const double levels = last_multiple(scenario.constraints.z_max_km, ls.h_z_km) + 1.0;
  check_count(levels, length_key(scenario, LengthField::h_z), geo ? input.geo->h_z_m : ls.h_z_km,
              "altitude levels up to " + length_key(scenario, LengthField::z_max));
  // The turn table of a plane is indexed in int: rows x (2 l_y + 1)^2 entries.
  check_count((z.row_hi - z.row_lo + 1.0) * (2.0 * z.l_y + 1.0) * (2.0 * z.l_y + 1.0),
              length_key(scenario, LengthField::h_y), h_y_user,
              "turn table entries per plane (rows x (2 l_y + 1)^2, with lattice.lambda_y)");
  check_count((z.row_hi - z.row_lo + 1.0) * levels, length_key(scenario, LengthField::h_y),
              h_y_user,
              "nodes per plane (rows x levels, with " + length_key(scenario, LengthField::h_z) +
                  " and " + length_key(scenario, LengthField::z_max) + ")");
}

}  // namespace

Problem Problem::build_over(const Scenario& input, std::shared_ptr<const Terrain> user_terrain,
                            const ProblemOptions& options) {
  if (user_terrain && input.geo) {
    throw InputError("terrain.kind", "geo_raster",
                     "a terrain of your own replaces a km scenario's terrain; a geo scenario "
                     "takes its terrain from its DEM (terrain.path)");
  }
  input.validate();
  if (options.threads > kMaxThreads) {
    throw InputError("threads", std::to_string(options.threads),
                     "must be at most " + std::to_string(kMaxThreads));
  }
  check_thread_stacks(options.threads, "threads");
  Problem p;
  if (input.geo) {
    // The one conversion from degrees and metres into the km model (docs/real-terrain.md).
    GeoResolution geo = resolve_geo_scenario(input, options.max_memory_bytes);
    p.scenario_ = std::make_shared<const Scenario>(std::move(geo.scenario));
    p.terrain_ = std::move(geo.terrain);
    p.geo_frame_ = std::move(geo.frame);
    p.geo_raster_info_ = std::move(geo.raster);
    p.source_raster_ = std::move(geo.source);
    p.negated_floor_ = std::move(geo.negated_floor);
  } else {
    p.scenario_ = std::make_shared<const Scenario>(input);
    // Eq. 3 over a caller's surface too, as make_terrain does over a raster: the scenario's peaks
    // mean the same whatever the ground under them.
    if (!user_terrain) {
      p.terrain_ = make_terrain(input, options.max_memory_bytes);
    } else if (input.threats.empty()) {
      p.terrain_ = std::move(user_terrain);
    } else {
      p.terrain_ = std::make_shared<ThreatTerrain>(std::move(user_terrain), input.threats);
    }
  }
  const Scenario& scenario = *p.scenario_;
  const Extent extent = p.terrain_->extent();
  check_on_map(extent, scenario.start, "start");
  check_on_map(extent, scenario.target, "target");
  p.start_ = place(*p.terrain_, scenario.start, scenario, "start");
  p.target_ = place(*p.terrain_, scenario.target, scenario, "target");

  const LatticeSpec& ls = scenario.lattice;
  const bool geo = input.geo.has_value();
  const LatticeSizes z = lattice_sizes(scenario, extent);
  const double n = z.n, dx = z.dx, l_y = z.l_y, l_z = z.l_z;
  LatticeOptions lo;
  lo.threads = options.threads;
  lo.certified_edges = options.certified_edges || scenario.constraints.certified_clearance;
  lo.prune_unreachable = options.prune_unreachable;
  lo.tables = options.lattice_tables;
  lo.max_memory_bytes = options.max_memory_bytes;
  lo.progress = options.progress;
  lo.cancel = options.cancel;
  // The memory a lattice needs is said before any count limit, so that an over-large lattice is
  // refused with its estimate.
  if (options.build_lattice) {
    check_memory(estimate_lattice_memory(
                     make_lattice_shape(scenario, extent, p.start_, p.target_, n, l_y, l_z), lo),
                 options.max_memory_bytes, "lattice tables", lattice_size_keys(geo));
  }
  check_sampling(extent, scenario);
  check_count(n, length_key(scenario, LengthField::h_x), geo ? input.geo->h_x_m : ls.h_x_km,
              "planes from S to T");
  p.n_ = static_cast<int>(n);
  // The decisions per node, (2 l_y + 1)(2 l_z + 1), index the edge tables in int.
  check_count((2.0 * l_y + 1.0) * (2.0 * l_z + 1.0), "lattice.lambda_y", ls.lambda_y,
              "decisions per node ((2 l_y + 1)(2 l_z + 1), with lattice.lambda_z)");
  p.l_y_ = static_cast<int>(l_y);
  p.l_z_ = static_cast<int>(l_z);
  p.lattice_caps_ = find_lattice_caps(scenario, dx, p.l_y_, p.l_z_);
  if (options.build_lattice) check_lattice_counts(scenario, input, z);

  if (options.build_lattice) {
    Stopwatch watch;
    // A bad_alloc the estimate did not foresee (memory taken by others) names what failed.
    p.lattice_ = allocating("lattice tables", lattice_size_keys(geo),
                            [&] { return Lattice::build(p.lattice_site(), lo); });
    p.lattice_build_seconds_ = watch.seconds();
  }
  return p;
}

}  // namespace uavplan
