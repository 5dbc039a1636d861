// A scenario: every quantity of docs/problem.md section 2, as a plain value type. validate() checks
// each field's own rule and names the field as the JSON file spells it; cross-field rules that need
// the terrain (S or T above z_max, off the map) are checked when a Problem is built.
#pragma once

#include <optional>
#include <string>

#include "uavplan/model/geo_scenario.hpp"
#include "uavplan/terrain/raster_terrain.hpp"
#include "uavplan/terrain/sine_terrain.hpp"
#include "uavplan/terrain/threats.hpp"

namespace uavplan {

// geo_raster: a geo-referenced raster, planned on as an upper envelope in the scenario's GeoFrame
// (Scenario::geo).
enum class TerrainKind { sine, raster, geo_raster };

struct TerrainSpec {
  TerrainKind kind = TerrainKind::sine;
  SineTerrainParams sine;                 // kind == sine
  Extent extent{0.0, 100.0, 0.0, 100.0};  // kind == sine; a raster's extent is its own
  std::string raster_path;                // kind == raster
  RasterOptions raster;
};

struct Endpoint {
  double x_km = 0.0;
  double y_km = 0.0;
  double agl_km =
      0.0;  // requested altitude above ground (docs/problem.md section 2 placement rule)
};

struct LatticeSpec {
  std::optional<int> n;  // planes including S and T; unset: round((T.x - S.x) / h_x) + 1
  double h_x_km = 5.0;
  double h_y_km = 5.0;
  double h_z_km = 0.5;
  double lambda_y = 2.0;  // maximum perturbation, grid steps per h_x of forward travel
  double lambda_z = 2.0;
};

struct Constraints {
  double min_segment_km = 5.0;
  double max_turn_deg = 50.0;
  double max_climb_deg = 50.0;
  double clearance_km = 0.2;
  double z_max_km = 6.0;
  double sampling_step_km = 0.05;  // horizontal step between clearance samples
  // Maximum dive angle; absent: max_climb_deg (the paper's single theta_2). Last, so that
  // aggregate initialisers written before it existed keep their meaning.
  std::optional<double> max_dive_deg = std::nullopt;
  double dive_deg() const { return max_dive_deg.value_or(max_climb_deg); }
  // Judge clearance along the whole segment (model/certified.hpp) instead of at the samples:
  // lattice edges and the evaluator's verdict. Geo scenarios set it by default
  // (constraints.clearance_check); the km layout keeps the problem statement's sampled rule.
  bool certified_clearance = false;
  // Ceiling above ground (geo scenarios, constraints.max_agl_m less constraints.dem_error_m):
  // z - ground <= max_agl_km along the whole of every segment, judged against the lower
  // envelope of the source DEM. Absent: no ceiling.
  std::optional<double> max_agl_km = std::nullopt;
  // The path as flown (geo scenarios, vehicle.flight; model/flight.hpp): corners and the
  // altitude between waypoints judged as the autopilot flies them. Absent: the polyline.
  std::optional<FlightModel> flight = std::nullopt;
};

struct CostWeights {
  double w1 = 0.2;  // weight of squared segment length
  double w2 = 0.8;  // weight of mean segment altitude
};

struct Scenario {
  std::string name = "paper";
  TerrainSpec terrain;
  Threats threats;
  Endpoint start{2.4, 5.4, 0.0};
  Endpoint target{99.4, 99.4, 0.0};
  LatticeSpec lattice;
  Constraints constraints;
  CostWeights cost;
  // Set for a geo-referenced scenario (terrain.kind geo_raster): the user's lon/lat/metre
  // inputs. Problem::build derives every km field above from it.
  std::optional<GeoSpec> geo;

  // The paper's Table 1 and Table 3 with the problem statement's values for what the paper omits.
  static Scenario paper();
  // Throws InputError naming the first bad field.
  void validate() const;
};

// The length fields a message may have to name. A geo scenario spells them in metres under
// other keys (lattice.h_z_m, constraints.clearance_m, ...), and its user must read those, never
// the km keys it is converted into.
enum class LengthField { h_x, h_y, h_z, min_segment, clearance, z_max, sampling_step };
// The field's JSON key in the user's own layout: "lattice.h_z_km", or "lattice.h_z_m" for a geo
// scenario.
std::string length_key(const Scenario& s, LengthField field);
// A length in the user's own unit, with the unit: "0.2 km", or "200 m" for a geo scenario.
std::string user_length(const Scenario& s, double km);
// The number alone in that unit (km, or metres for a geo scenario), for InputError values.
std::string user_length_number(const Scenario& s, double km);

}  // namespace uavplan
