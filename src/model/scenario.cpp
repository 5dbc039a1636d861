// The paper preset (Tables 1 and 3, plus docs/problem.md section 2 for what the paper omits) and
// the per-field rules of a scenario, km and geo. Field names in errors are the JSON paths of
// io/scenario_json.
#include "uavplan/model/scenario.hpp"

#include <algorithm>
#include <cmath>

#include "uavplan/core/error.hpp"
#include "uavplan/model/boundary.hpp"

namespace uavplan {

Scenario Scenario::paper() {
  Scenario s;
  s.name = "paper";
  s.terrain.kind = TerrainKind::sine;
  s.terrain.sine = SineTerrainParams::paper();
  s.terrain.extent = {0.0, 100.0, 0.0, 100.0};
  // Table 1: h, x0, y0, x1, y1.
  s.threats.gaussian_peaks = {{2.0, 25.0, 35.0, 10.0, 8.0},
                              {3.0, 40.0, 80.0, 9.0, 9.0},
                              {4.5, 60.0, 56.0, 12.0, 10.0},
                              {1.5, 80.0, 20.0, 10.0, 10.0}};
  s.start = {2.4, 5.4, 0.0};
  s.target = {99.4, 99.4, 0.0};
  s.lattice = LatticeSpec{};
  s.constraints = Constraints{};
  s.cost = CostWeights{};
  return s;
}

std::string length_key(const Scenario& s, LengthField field) {
  const bool geo = s.geo.has_value();
  auto key = [geo](const char* section, const char* name) {
    return std::string(section) + "." + name + (geo ? "_m" : "_km");
  };
  switch (field) {
    case LengthField::h_x:
      return key("lattice", "h_x");
    case LengthField::h_y:
      return key("lattice", "h_y");
    case LengthField::h_z:
      return key("lattice", "h_z");
    case LengthField::min_segment:
      return key("constraints", "min_segment");
    case LengthField::clearance:
      return key("constraints", "clearance");
    case LengthField::z_max:
      return key("constraints", "z_max");
    case LengthField::sampling_step:
      return key("constraints", "sampling_step");
  }
  return "?";
}

std::string user_length_number(const Scenario& s, double km) {
  if (!s.geo) return format_number(km);
  // Metres to the micrometre: km * 1e3 would print 0.1 km as 100.00000000000001 m.
  return format_number(std::round(km * 1e9) / 1e6);
}

std::string user_length(const Scenario& s, double km) {
  return user_length_number(s, km) + (s.geo ? " m" : " km");
}

namespace {

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) throw InputError(field, format_number(value), rule);
}
void finite(const std::string& field, double v) {
  require(std::isfinite(v), field, v, "must be a finite number");
}
void positive(const std::string& field, double v) {
  finite(field, v);
  require(v > 0.0, field, v, "must be > 0");
}
void non_negative(const std::string& field, double v) {
  finite(field, v);
  require(v >= 0.0, field, v, "must be >= 0");
}
void angle(const std::string& field, double v) {
  finite(field, v);
  require(v > 0.0 && v < 180.0, field, v, "must lie in the open interval (0, 180) degrees");
}

void lon_lat(const std::string& prefix, double lon, double lat) {
  finite(prefix + "lon_deg", lon);
  require(lon >= -180.0 && lon <= 180.0, prefix + "lon_deg", lon, "must lie in [-180, 180]");
  finite(prefix + "lat_deg", lat);
  // The transverse Mercator frame is undefined at the poles.
  require(lat > -89.0 && lat < 89.0, prefix + "lat_deg", lat, "must lie in (-89, 89)");
}

// Eq. 1 must be finite everywhere in the map: each term is bounded by its coefficient, and its
// argument (x + a, d r, f r with r = sqrt(x^2 + y^2) up to the farthest corner) must not
// overflow, or sin and cos of it are NaN and S and T would be placed at NaN.
void check_sine_finite(const SineTerrainParams& p, const Extent& e) {
  const double ax = std::max(std::abs(e.x_min_km), std::abs(e.x_max_km));
  const double ay = std::max(std::abs(e.y_min_km), std::abs(e.y_max_km));
  const double r_max = std::sqrt(ax * ax + ay * ay);  // as height_km computes r
  const std::string rule = "the terrain must be finite everywhere in the map";
  require(std::isfinite(r_max), "terrain.extent_km", std::max(ax, ay),
          "x^2 + y^2 overflows a double at the map's corner; " + rule);
  require(std::isfinite(ax + std::abs(p.a)), "terrain.a", p.a, "x + a overflows; " + rule);
  require(
      std::isfinite(p.d * r_max), "terrain.d", p.d,
      "d r overflows at r = " + format_number(r_max) + " km (the map's farthest corner); " + rule);
  require(
      std::isfinite(p.f * r_max), "terrain.f", p.f,
      "f r overflows at r = " + format_number(r_max) + " km (the map's farthest corner); " + rule);
  const double bound =
      1.0 + std::abs(p.b) + std::abs(p.c) + std::abs(p.e) + std::abs(p.f) + std::abs(p.g);
  require(std::isfinite(bound), "terrain.b", p.b,
          "the sum of the coefficients |b| + |c| + |e| + |f| + |g| overflows; " + rule);
}

// The statement about the ground in no-data voids: one bound, finite, and only where voids are
// flown over at all.
void validate_void_statement(const GeoRasterOptions& r) {
  if (r.void_ground_max_m) finite("terrain.void_ground_max_m", *r.void_ground_max_m);
  if (r.void_rim_allowance_m) {
    finite("terrain.void_rim_allowance_m", *r.void_rim_allowance_m);
    non_negative("terrain.void_rim_allowance_m", *r.void_rim_allowance_m);
  }
  if (r.void_ground_max_m && r.void_rim_allowance_m) {
    throw InputError("terrain.void_rim_allowance_m", format_number(*r.void_rim_allowance_m),
                     "give one statement about the ground in voids: terrain.void_ground_max_m "
                     "or terrain.void_rim_allowance_m, not both");
  }
  const std::optional<double>& given =
      r.void_ground_max_m ? r.void_ground_max_m : r.void_rim_allowance_m;
  if (given && r.nodata == NodataPolicy::error) {
    throw InputError(
        r.void_ground_max_m ? "terrain.void_ground_max_m" : "terrain.void_rim_allowance_m",
        format_number(*given),
        "has no effect while terrain.nodata is \"error\" (no void is accepted); "
        "remove one of the two");
  }
}

// The flight model: the corner rule of the vehicle's type (a fixed wing's turn radius, given or
// from its bank angle; a multirotor's acceptance radius), and a finite radius.
void validate_flight(const VehicleSpec& v) {
  const FlightSpec& f = *v.flight;
  const bool fixed = v.type == VehicleType::fixed_wing;
  const char* type = fixed ? "\"fixed_wing\"" : "\"multirotor\"";
  auto refuse = [&](const char* key, double value, const char* what) {
    throw InputError(std::string("vehicle.flight.") + key, format_number(value),
                     std::string("applies to ") + what + " only (vehicle.type is " + type + ")");
  };
  if (fixed) {
    if (f.acceptance_radius_m)
      refuse("acceptance_radius_m", *f.acceptance_radius_m, "a multirotor");
    if (f.turn_radius_m.has_value() == f.bank_deg.has_value()) {
      throw InputError("vehicle.flight", f.turn_radius_m ? "both" : "neither",
                       "a fixed wing needs exactly one of turn_radius_m and bank_deg");
    }
    if (f.turn_radius_m) positive("vehicle.flight.turn_radius_m", *f.turn_radius_m);
    if (f.bank_deg) {
      finite("vehicle.flight.bank_deg", *f.bank_deg);
      require(*f.bank_deg > 0.0 && *f.bank_deg < 90.0, "vehicle.flight.bank_deg", *f.bank_deg,
              "must lie in the open interval (0, 90) degrees");
    }
  } else {
    if (f.turn_radius_m) refuse("turn_radius_m", *f.turn_radius_m, "a fixed wing");
    if (f.bank_deg) refuse("bank_deg", *f.bank_deg, "a fixed wing");
    if (!f.acceptance_radius_m) {
      throw InputError("vehicle.flight.acceptance_radius_m", "", "required for a multirotor");
    }
    positive("vehicle.flight.acceptance_radius_m", *f.acceptance_radius_m);
  }
  const double r = v.flight_radius_m();
  require(std::isfinite(r) && r > 0.0 && r < 1e7,
          fixed && f.bank_deg ? "vehicle.flight.bank_deg" : "vehicle.flight", r,
          "gives a corner radius (m) that is not a positive number below 1e7");
}

// Per-field rules of a geo scenario: the geo fields, in metres and degrees, and the unit-free
// ones (angles, lambda, n, cost), each named by its JSON path.
void validate_geo_scenario(const Scenario& s) {
  const GeoSpec& g = *s.geo;
  if (g.raster_path.empty() && g.raster_tiles.empty()) {
    throw InputError("terrain.path", "", "must name a raster file");
  }
  for (std::size_t i = 0; i < g.raster_tiles.size(); ++i) {
    if (g.raster_tiles[i].empty()) {
      throw InputError("terrain.path[" + std::to_string(i) + "]", "\"\"",
                       "must name a raster file");
    }
  }
  if (g.raster.cell_m) positive("terrain.cell_m", *g.raster.cell_m);
  validate_void_statement(g.raster);
  positive("frame.corridor_half_width_m", g.corridor_half_width_m);
  non_negative("frame.track_tolerance_m", g.raster.track_tolerance_m);
  positive("constraints.source_step_m", g.source_step_m);
  finite("constraints.dem_error_m", g.dem_error_m);
  non_negative("constraints.dem_error_m", g.dem_error_m);
  if (g.max_agl_m) {
    finite("constraints.max_agl_m", *g.max_agl_m);
    // The band between clearance and ceiling, each widened by the DEM's error, must be open.
    const double floor_m = g.clearance_m + g.dem_error_m, ceiling_m = *g.max_agl_m - g.dem_error_m;
    if (!(ceiling_m > floor_m)) {
      throw InputError("constraints.max_agl_m", format_number(*g.max_agl_m),
                       "must exceed constraints.clearance_m + 2 x constraints.dem_error_m = " +
                           format_number(g.clearance_m + 2.0 * g.dem_error_m) +
                           " m: the ceiling less the DEM error must stay above the clearance "
                           "plus the DEM error");
    }
  }
  non_negative("frame.margin_m", g.margin_m);
  // S and T keep the mission inset from the map's edge, as every other node (model/boundary.hpp).
  require(g.corridor_half_width_m >= kMissionInsetKm * 1e3, "frame.corridor_half_width_m",
          g.corridor_half_width_m,
          "must be at least " + format_number(kMissionInsetKm * 1e3) + " m (the mission inset)");
  require(g.margin_m >= kMissionInsetKm * 1e3, "frame.margin_m", g.margin_m,
          "must be at least " + format_number(kMissionInsetKm * 1e3) +
              " m: S and T lie that far inside the map so that an exported mission's rounding "
              "keeps them on it");
  for (const char* which : {"start", "target"}) {
    const GeoEndpoint& e = std::string(which) == "start" ? g.start : g.target;
    const std::string f = std::string(which) + ".";
    lon_lat(f, e.lon_deg, e.lat_deg);
    finite(f + "alt_m", e.alt_m);
    if (e.ref == AltitudeRef::agl) non_negative(f + "alt_m", e.alt_m);
  }
  for (std::size_t i = 0; i < g.gaussian_peaks.size(); ++i) {
    const GeoPeak& p = g.gaussian_peaks[i];
    const std::string f = "threats.gaussian_peaks[" + std::to_string(i) + "].";
    finite(f + "h_m", p.h_m);
    lon_lat(f, p.lon_deg, p.lat_deg);
    positive(f + "x1_m", p.x1_m);
    positive(f + "y1_m", p.y1_m);
  }
  for (std::size_t i = 0; i < g.no_fly_cylinders.size(); ++i) {
    const GeoCylinder& c = g.no_fly_cylinders[i];
    const std::string f = "threats.no_fly_cylinders[" + std::to_string(i) + "].";
    lon_lat(f, c.lon_deg, c.lat_deg);
    positive(f + "radius_m", c.radius_m);
    if (c.floor_m) finite(f + "floor_m", *c.floor_m);
    if (c.ceiling_m) finite(f + "ceiling_m", *c.ceiling_m);
    if (c.floor_m && c.ceiling_m) {
      require(*c.ceiling_m > *c.floor_m, f + "ceiling_m", *c.ceiling_m, "must be > floor_m");
    }
  }
  if (s.lattice.n) {
    require(*s.lattice.n >= 3, "lattice.n", *s.lattice.n,
            "must be >= 3 (S, T and at least one interior plane)");
  }
  positive("lattice.h_x_m", g.h_x_m);
  positive("lattice.h_y_m", g.h_y_m);
  positive("lattice.h_z_m", g.h_z_m);
  positive("lattice.lambda_y", s.lattice.lambda_y);
  positive("lattice.lambda_z", s.lattice.lambda_z);
  non_negative("constraints.min_segment_m", g.min_segment_m);
  angle("constraints.max_turn_deg", s.constraints.max_turn_deg);
  angle("constraints.max_climb_deg", s.constraints.max_climb_deg);
  if (s.constraints.max_dive_deg) angle("constraints.max_dive_deg", *s.constraints.max_dive_deg);
  non_negative("constraints.clearance_m", g.clearance_m);
  positive("constraints.z_max_m", g.z_max_m);
  positive("constraints.sampling_step_m", g.sampling_step_m);
  non_negative("cost.w1", s.cost.w1);
  non_negative("cost.w2", s.cost.w2);
  if (g.vehicle) {
    positive("vehicle.cruise_speed_mps", g.vehicle->cruise_speed_mps);
    if (g.vehicle->hover_speed_mps) {
      positive("vehicle.hover_speed_mps", *g.vehicle->hover_speed_mps);
      if (g.vehicle->type != VehicleType::multirotor) {
        throw InputError("vehicle.hover_speed_mps", format_number(*g.vehicle->hover_speed_mps),
                         "applies to a multirotor only (vehicle.type is \"fixed_wing\")");
      }
    }
    if (g.vehicle->flight) validate_flight(*g.vehicle);
  }
}

}  // namespace

void Scenario::validate() const {
  // A geo scenario's km fields are derived from its geo fields (Problem::build); check those.
  if (geo) {
    validate_geo_scenario(*this);
    return;
  }
  if (terrain.kind == TerrainKind::sine) {
    const SineTerrainParams& p = terrain.sine;
    finite("terrain.a", p.a);
    finite("terrain.b", p.b);
    finite("terrain.c", p.c);
    finite("terrain.d", p.d);
    finite("terrain.e", p.e);
    finite("terrain.f", p.f);
    finite("terrain.g", p.g);
    const Extent& e = terrain.extent;
    finite("terrain.extent_km.x_min", e.x_min_km);
    finite("terrain.extent_km.y_min", e.y_min_km);
    finite("terrain.extent_km.x_max", e.x_max_km);
    finite("terrain.extent_km.y_max", e.y_max_km);
    require(e.x_max_km > e.x_min_km, "terrain.extent_km.x_max", e.x_max_km, "must be > x_min");
    require(e.y_max_km > e.y_min_km, "terrain.extent_km.y_max", e.y_max_km, "must be > y_min");
    check_sine_finite(p, e);
  } else {
    if (terrain.raster_path.empty())
      throw InputError("terrain.path", "", "must name a raster file");
    positive("terrain.xy_to_km", terrain.raster.xy_to_km);
    positive("terrain.z_to_km", terrain.raster.z_to_km);
  }
  for (std::size_t i = 0; i < threats.gaussian_peaks.size(); ++i) {
    const GaussianPeak& p = threats.gaussian_peaks[i];
    const std::string f = "threats.gaussian_peaks[" + std::to_string(i) + "].";
    finite(f + "h", p.h_km);
    finite(f + "x0", p.x0_km);
    finite(f + "y0", p.y0_km);
    positive(f + "x1", p.x1_km);
    positive(f + "y1", p.y1_km);
  }
  finite("start.x_km", start.x_km);
  finite("start.y_km", start.y_km);
  non_negative("start.agl_km", start.agl_km);
  finite("target.x_km", target.x_km);
  finite("target.y_km", target.y_km);
  non_negative("target.agl_km", target.agl_km);
  require(target.x_km > start.x_km, "target.x_km", target.x_km,
          "must be greater than start.x_km: the planes of the lattice run along x from S to T");
  if (lattice.n) {
    require(*lattice.n >= 3, "lattice.n", *lattice.n,
            "must be >= 3 (S, T and at least one interior plane)");
  }
  positive("lattice.h_x_km", lattice.h_x_km);
  positive("lattice.h_y_km", lattice.h_y_km);
  positive("lattice.h_z_km", lattice.h_z_km);
  positive("lattice.lambda_y", lattice.lambda_y);
  positive("lattice.lambda_z", lattice.lambda_z);
  non_negative("constraints.min_segment_km", constraints.min_segment_km);
  angle("constraints.max_turn_deg", constraints.max_turn_deg);
  angle("constraints.max_climb_deg", constraints.max_climb_deg);
  non_negative("constraints.clearance_km", constraints.clearance_km);
  positive("constraints.z_max_km", constraints.z_max_km);
  positive("constraints.sampling_step_km", constraints.sampling_step_km);
  non_negative("cost.w1", cost.w1);
  non_negative("cost.w2", cost.w2);
}

}  // namespace uavplan
