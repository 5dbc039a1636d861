// Geo scenarios: the per-field rules, and the one conversion from degrees and metres into the
// model's km frame (docs/real-terrain.md). The frame is chosen from S and T alone, so the same
// scenario always lands in the same frame whatever raster it is planned over.
#include <algorithm>
#include <cmath>
#include <tuple>

#include "uavplan/core/error.hpp"
#include "uavplan/model/geo_resolve.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/terrain/threats.hpp"

namespace uavplan {

const char* to_string(StageAxis axis) {
  switch (axis) {
    case StageAxis::s_to_t:
      return "s_to_t";
    case StageAxis::east:
      return "east";
  }
  return "?";
}

const char* to_string(ClearanceCheck check) {
  switch (check) {
    case ClearanceCheck::certified:
      return "certified";
    case ClearanceCheck::sampled:
      return "sampled";
  }
  return "?";
}

const char* to_string(AltitudeRef ref) {
  switch (ref) {
    case AltitudeRef::agl:
      return "agl";
    case AltitudeRef::amsl:
      return "amsl";
  }
  return "?";
}

const char* to_string(VehicleType type) {
  switch (type) {
    case VehicleType::multirotor:
      return "multirotor";
    case VehicleType::fixed_wing:
      return "fixed_wing";
  }
  return "?";
}

const char* to_string(Firmware firmware) {
  switch (firmware) {
    case Firmware::px4:
      return "px4";
    case Firmware::ardupilot:
      return "ardupilot";
  }
  return "?";
}

namespace {

void require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (!ok) throw InputError(field, format_number(value), rule);
}
void finite(const std::string& f, double v) {
  require(std::isfinite(v), f, v, "must be a finite number");
}
void positive(const std::string& f, double v) {
  finite(f, v);
  require(v > 0.0, f, v, "must be > 0");
}
void non_negative(const std::string& f, double v) {
  finite(f, v);
  require(v >= 0.0, f, v, "must be >= 0");
}
void angle(const std::string& f, double v) {
  finite(f, v);
  require(v > 0.0 && v < 180.0, f, v, "must lie in the open interval (0, 180) degrees");
}
void lon_lat(const std::string& prefix, double lon, double lat) {
  finite(prefix + "lon_deg", lon);
  require(lon >= -180.0 && lon <= 180.0, prefix + "lon_deg", lon, "must lie in [-180, 180]");
  finite(prefix + "lat_deg", lat);
  // The transverse Mercator frame is undefined at the poles.
  require(lat > -89.0 && lat < 89.0, prefix + "lat_deg", lat, "must lie in (-89, 89)");
}

}  // namespace

void validate_geo_scenario(const Scenario& s) {
  const GeoSpec& g = *s.geo;
  if (g.raster_path.empty()) throw InputError("terrain.path", "", "must name a raster file");
  if (g.raster.cell_m) positive("terrain.cell_m", *g.raster.cell_m);
  if (g.raster.nodata == NodataPolicy::fill_value) finite("terrain.nodata", g.raster.fill_value_m);
  positive("frame.corridor_half_width_m", g.corridor_half_width_m);
  non_negative("frame.track_tolerance_m", g.raster.track_tolerance_m);
  positive("constraints.source_step_m", g.source_step_m);
  non_negative("frame.margin_m", g.margin_m);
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
  }
}

GeoResolution resolve_geo_scenario(const Scenario& in) {
  in.validate();
  const GeoSpec& g = *in.geo;
  GeoResolution out;
  out.scenario = in;
  Scenario& s = out.scenario;
  std::shared_ptr<GeoFrame> frame =
      GeoFrame::through(g.start.lon_deg, g.start.lat_deg, g.target.lon_deg, g.target.lat_deg,
                        g.stage_axis == StageAxis::s_to_t);
  double sx, sy, tx, ty;
  frame->to_local_km(g.start.lon_deg, g.start.lat_deg, sx, sy);
  frame->to_local_km(g.target.lon_deg, g.target.lat_deg, tx, ty);
  if (std::hypot(tx - sx, ty - sy) < 1e-3) {
    throw InputError("target", "", "lies within 1 m of the start; the planes need S != T");
  }
  if (g.stage_axis == StageAxis::east && !(tx > sx)) {
    throw InputError("frame.stage_axis", "\"east\"",
                     "T must lie east of S (the planes run along local x = east); use "
                     "\"s_to_t\" for planes perpendicular to the S-T line");
  }
  const double margin = g.margin_m * 1e-3, half = g.corridor_half_width_m * 1e-3;
  const Extent region{std::min(sx, tx) - margin, std::max(sx, tx) + margin, std::min(sy, ty) - half,
                      std::max(sy, ty) + half};
  // S and T first: off the raster, the user hears which endpoint and how far, not a pixel range.
  check_points_on_raster(g.raster_path, g.raster,
                         {{"start", g.start.lon_deg, g.start.lat_deg},
                          {"target", g.target.lon_deg, g.target.lat_deg}});
  GeoRasterOptions raster_options = g.raster;
  // Unknown ground is a wall above the airspace: no edge over it passes any clearance check.
  if (g.avoid_filled) raster_options.filled_wall_m = g.z_max_m + 1000.0;
  GeoRaster loaded = load_geo_raster(g.raster_path, *frame, region, raster_options);
  auto raster = std::make_shared<RasterTerrain>(std::move(loaded.planning));
  out.source = std::move(loaded.source);
  out.raster = std::move(loaded.info);
  if (g.avoid_filled) {
    for (const auto& [which, x, y] : {std::tuple{"start", sx, sy}, std::tuple{"target", tx, ty}}) {
      std::int32_t id = -1;
      double z = 0.0;
      out.source->sample(1, &x, &y, &z, &id);
      if (id >= 0 || raster->height_km(x, y) > g.z_max_m * 1e-3) {
        throw InputError("terrain.avoid_filled", "true",
                         std::string(which) +
                             " lies over or next to filled no-data cells, which "
                             "no edge may touch while terrain.avoid_filled is true");
      }
    }
  }

  s.terrain.kind = TerrainKind::geo_raster;
  s.terrain.raster_path = g.raster_path;
  s.lattice.h_x_km = g.h_x_m * 1e-3;
  s.lattice.h_y_km = g.h_y_m * 1e-3;
  s.lattice.h_z_km = g.h_z_m * 1e-3;
  s.constraints.min_segment_km = g.min_segment_m * 1e-3;
  s.constraints.clearance_km = g.clearance_m * 1e-3;
  s.constraints.z_max_km = g.z_max_m * 1e-3;
  s.constraints.sampling_step_km = g.sampling_step_m * 1e-3;
  s.constraints.certified_clearance = g.clearance_check == ClearanceCheck::certified;
  s.threats = Threats{};
  for (const GeoPeak& p : g.gaussian_peaks) {
    GaussianPeak q;
    q.h_km = p.h_m * 1e-3;
    frame->to_local_km(p.lon_deg, p.lat_deg, q.x0_km, q.y0_km);
    q.x1_km = p.x1_m * 1e-3;
    q.y1_km = p.y1_m * 1e-3;
    s.threats.gaussian_peaks.push_back(q);
  }
  for (const GeoCylinder& c : g.no_fly_cylinders) {
    NoFlyCylinder z;
    frame->to_local_km(c.lon_deg, c.lat_deg, z.x_km, z.y_km);
    z.radius_km = c.radius_m * 1e-3;
    if (c.floor_m) z.floor_km = *c.floor_m * 1e-3;
    if (c.ceiling_m) z.ceiling_km = *c.ceiling_m * 1e-3;
    s.threats.no_fly_cylinders.push_back(z);
  }
  // A raster without peaks is used as measured; with peaks, eq. 3 (as for the km layout).
  out.terrain = s.threats.empty() ? std::shared_ptr<const Terrain>(raster)
                                  : std::make_shared<ThreatTerrain>(raster, s.threats);

  auto endpoint = [&](const GeoEndpoint& e, double x, double y, const std::string& which) {
    Endpoint p{x, y, e.alt_m * 1e-3};
    if (e.ref == AltitudeRef::amsl) {
      const double ground = out.terrain->height_km(x, y);
      const double agl = e.alt_m * 1e-3 - ground;
      if (agl < s.constraints.clearance_km - 1e-9) {
        throw InputError(which + ".alt_m", format_number(e.alt_m),
                         "AMSL altitude is below terrain (" + format_number(ground * 1e3) +
                             " m) + clearance (" + format_number(g.clearance_m) + " m) there");
      }
      p.agl_km = std::max(0.0, agl);
    }
    return p;
  };
  s.start = endpoint(g.start, sx, sy, "start");
  s.target = endpoint(g.target, tx, ty, "target");
  out.frame = std::move(frame);
  return out;
}

}  // namespace uavplan
