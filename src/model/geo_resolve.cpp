// Geo scenarios: the one conversion from degrees and metres into the model's km frame
// (docs/real-terrain.md). The frame is chosen from S and T alone, so the same scenario always
// lands in the same frame whatever raster it is planned over.
#include "uavplan/model/geo_resolve.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "uavplan/core/error.hpp"
#include "uavplan/geo/vertical_datum.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/terrain/threats.hpp"

namespace uavplan {

namespace {

// An endpoint over or next to a void of unknown ground (its bilinear support touches one, or a
// walled planning node raises the grid above the airspace there) can start or end no leg.
void check_endpoint_off_voids(const SourceRaster& source, const Terrain& grid, const GeoEndpoint& e,
                              double x, double y, const std::string& name, double z_max_m) {
  std::int32_t id = -1;
  double z = 0.0;
  source.sample(1, &x, &y, &z, &id);
  const bool unknown = id >= 0 && source.void_unknown(id);
  if (!unknown && !(grid.height_km(x, y) > z_max_m * 1e-3)) return;
  throw InputError(
      name, "lon_deg = " + format_number(e.lon_deg) + ", lat_deg = " + format_number(e.lat_deg),
      "lies over or next to " +
          (unknown ? source.void_info(id).describe(id) : std::string("a no-data void")) +
          " of unknown ground, which no leg may touch; move it, or state an upper "
          "bound of the ground in voids with terrain.void_ground_max_m or "
          "terrain.void_rim_allowance_m");
}

// The vehicle's flight model in km: its type's corner rule and radius, its altitude rule.
FlightModel flight_model(const VehicleSpec& v) {
  FlightModel f;
  f.corner =
      v.type == VehicleType::fixed_wing ? CornerRule::turn_radius : CornerRule::acceptance_radius;
  f.radius_km = v.flight_radius_m() * 1e-3;
  f.altitude = v.flight->altitude;
  return f;
}

}  // namespace

GeoResolution resolve_geo_scenario(const Scenario& in, std::uint64_t max_memory_bytes) {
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
  // A mission datum other than the DEM's needs the geoid grid: a missing one is said before any
  // raster is read or anything planned.
  vertical_shift_m(g.vertical_datum, g.mission_datum(), {g.start.lon_deg}, {g.start.lat_deg});
  // S and T first: off the raster, the user hears which endpoint and how far, not a pixel range.
  check_points_on_raster(g.rasters(), g.raster,
                         {{"start", g.start.lon_deg, g.start.lat_deg},
                          {"target", g.target.lon_deg, g.target.lat_deg}});
  GeoRasterOptions raster_options = g.raster;
  raster_options.max_memory_bytes = max_memory_bytes;
  // Unknown ground is a wall above the airspace: no edge over it passes any clearance check.
  raster_options.void_wall_m = g.z_max_m + 1000.0;
  raster_options.lower_envelope = g.max_agl_m.has_value();
  GeoRaster loaded = load_geo_raster(g.rasters(), *frame, region, raster_options);
  auto raster = std::make_shared<RasterTerrain>(std::move(loaded.planning));
  out.source = std::move(loaded.source);
  out.raster = std::move(loaded.info);
  out.negated_floor = std::move(loaded.negated_floor);
  if (out.raster.unknown_voids > 0) {
    check_endpoint_off_voids(*out.source, *raster, g.start, sx, sy, "start", g.z_max_m);
    check_endpoint_off_voids(*out.source, *raster, g.target, tx, ty, "target", g.z_max_m);
  }

  s.terrain.kind = TerrainKind::geo_raster;
  s.terrain.raster_path = g.raster_path;
  s.lattice.h_x_km = g.h_x_m * 1e-3;
  s.lattice.h_y_km = g.h_y_m * 1e-3;
  s.lattice.h_z_km = g.h_z_m * 1e-3;
  s.constraints.min_segment_km = g.min_segment_m * 1e-3;
  // The DEM's own error widens the band both ways: clearance over any ground up to dem_error_m
  // above the DEM, the ceiling over any ground down to dem_error_m below it.
  s.constraints.clearance_km = (g.clearance_m + g.dem_error_m) * 1e-3;
  if (g.max_agl_m) s.constraints.max_agl_km = (*g.max_agl_m - g.dem_error_m) * 1e-3;
  s.constraints.z_max_km = g.z_max_m * 1e-3;
  s.constraints.sampling_step_km = g.sampling_step_m * 1e-3;
  s.constraints.certified_clearance = g.clearance_check == ClearanceCheck::certified;
  if (g.vehicle && g.vehicle->flight) s.constraints.flight = flight_model(*g.vehicle);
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
