// The geo-referenced form of a scenario as the user writes it: longitudes, latitudes, metres,
// a raster in any CRS. Problem::build converts it once into the km scenario of the model (in a
// GeoFrame, geo/geo_frame.hpp); nothing downstream of that sees degrees or metres.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uavplan/geo/geo_raster.hpp"
#include "uavplan/geo/vertical_datum.hpp"
#include "uavplan/model/flight.hpp"

namespace uavplan {

enum class AltitudeRef { agl, amsl };
// s_to_t: planes perpendicular to the S-T line (local x from S to T); east: the local x axis is
// projected east, as the paper's x-aligned planes (T must then lie east of S).
enum class StageAxis { s_to_t, east };
// certified: clearance holds along the whole of every leg over the planning grid (the upper
// envelope of the source DEM), for lattice edges and the evaluator's verdict; sampled: the
// the problem statement's rule, at the sample points only (faster; the source check may then find
// dips).
enum class ClearanceCheck { certified, sampled };

struct GeoEndpoint {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double alt_m = 0.0;
  AltitudeRef ref = AltitudeRef::agl;
};

struct GeoCylinder {
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double radius_m = 0.0;
  std::optional<double> floor_m;    // AMSL
  std::optional<double> ceiling_m;  // AMSL
};

struct GeoPeak {  // paper eq. 2, positioned by lon/lat; x1/y1 along the local axes
  double h_m = 0.0;
  double lon_deg = 0.0;
  double lat_deg = 0.0;
  double x1_m = 1.0;
  double y1_m = 1.0;
};

// The aircraft a mission is written for (scenario section "vehicle"): it fills the QGC .plan
// fields an autopilot or QGroundControl reads (vehicle and firmware type, speeds, a take-off
// item). Its flight model, when given, is part of the planning model (the path as flown is
// certified); the rest changes nothing in it: the limits stay in "constraints".
enum class VehicleType { multirotor, fixed_wing };
enum class Firmware { px4, ardupilot };

// How the aircraft flies its waypoints (vehicle.flight; model/flight.hpp): a fixed wing turns on
// arcs of turn_radius_m, or of the radius its cruise speed gives at bank_deg (one of the two); a
// multirotor switches to the next waypoint inside acceptance_radius_m. Absent from the scenario:
// the polyline itself is judged, as the problem statement says.
struct FlightSpec {
  std::optional<double> turn_radius_m;
  std::optional<double> bank_deg;
  std::optional<double> acceptance_radius_m;
  FlightAltitude altitude = FlightAltitude::linear;
};

// Standard gravity, for the turn radius v^2 / (g tan(bank)).
constexpr double kGravityMps2 = 9.80665;

struct VehicleSpec {
  VehicleType type = VehicleType::fixed_wing;
  Firmware firmware = Firmware::px4;
  double cruise_speed_mps = 15.0;
  // Multirotor only; absent: QGroundControl's own default (5 m/s).
  std::optional<double> hover_speed_mps;
  bool takeoff = false;  // a MAV_CMD_NAV_TAKEOFF item to S's altitude before the first waypoint
  std::optional<FlightSpec> flight;
  // The corner distance rule's radius in metres (turn radius or acceptance radius), from flight.
  double flight_radius_m() const;
};

struct GeoSpec {
  // terrain.path: one raster, or (raster_tiles, two or more) the tiles GDAL mosaics, in order;
  // then raster_path is how messages name them (raster_list_name, "[a, b]").
  std::string raster_path;
  std::vector<std::string> raster_tiles;
  // The rasters to open: raster_tiles, or raster_path alone.
  std::vector<std::string> rasters() const {
    return raster_tiles.empty() ? std::vector<std::string>{raster_path} : raster_tiles;
  }
  GeoRasterOptions raster;
  StageAxis stage_axis = StageAxis::s_to_t;
  double corridor_half_width_m = 1000.0;  // map extends this far either side of S and T (local y)
  double margin_m = 200.0;                // and this far beyond them along local x
  GeoEndpoint start;
  GeoEndpoint target;
  double h_x_m = 500.0;
  double h_y_m = 200.0;
  double h_z_m = 50.0;
  double min_segment_m = 200.0;
  double clearance_m = 100.0;
  double z_max_m = 3000.0;  // AMSL
  double sampling_step_m = 30.0;
  ClearanceCheck clearance_check = ClearanceCheck::certified;
  // Ceiling above the source DEM's ground (metres; constraints.max_agl_m), and the DEM's own
  // vertical error (constraints.dem_error_m): the clearance is raised and the ceiling lowered by
  // it, so both hold over any ground within that error of the DEM.
  std::optional<double> max_agl_m;
  double dem_error_m = 0.0;
  // Horizontal step of the evaluator's check against the source raster (metres).
  double source_step_m = 1.0;
  std::vector<GeoPeak> gaussian_peaks;
  std::vector<GeoCylinder> no_fly_cylinders;
  std::optional<VehicleSpec> vehicle;  // absent: the .plan keeps the defaults of VehicleSpec
  // What the DEM's heights are above (terrain.vertical_datum), and what a mission's altitudes are
  // written above (mission.altitude_datum; unset: the DEM's, so nothing is converted). The model
  // plans in the DEM's datum; export and eval convert (geo/vertical_datum.hpp).
  VerticalDatum vertical_datum = VerticalDatum::unstated;
  std::optional<VerticalDatum> altitude_datum;
  VerticalDatum mission_datum() const { return altitude_datum.value_or(vertical_datum); }
};

const char* to_string(StageAxis axis);
const char* to_string(AltitudeRef ref);
const char* to_string(VehicleType type);
const char* to_string(Firmware firmware);
const char* to_string(ClearanceCheck check);

}  // namespace uavplan
