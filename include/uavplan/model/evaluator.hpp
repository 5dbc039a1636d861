// The evaluator: docs/problem.md section 3 exactly. Cost f (paper eq. 4) and every constraint with
// its margin (positive = satisfied by that much). Every planner's result is re-checked here, and
// `uavplan eval` runs the same code on a user's trajectory.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "uavplan/core/vec3.hpp"
#include "uavplan/model/certified.hpp"

namespace uavplan {

class Problem;

// max_dive is reported only when constraints.max_dive_deg is given (else dives are max_climb,
// the paper's single theta_2); no_fly: a segment enters a no-fly cylinder; off_map: a node lies
// outside the terrain's extent (then no clearance is checked); source_clearance: a sample of the
// source check (geo scenarios) is below the source DEM + clearance; over_void: a leg's ground
// depends on a no-data void whose ground no statement bounds (unknown ground); max_agl: a
// segment rises above constraints.max_agl_m over the ground (certified against the lower
// envelope of the source, or seen by the source check); corner: with a flight model, an interior
// waypoint whose turn the radius cannot fly within its legs, or whose flown corner is not proven
// clear (or below the ceiling) over the planning grid.
enum class ConstraintKind {
  endpoint,
  min_segment,
  max_turn,
  max_climb,
  clearance,
  altitude,
  max_dive,
  no_fly,
  off_map,
  source_clearance,
  over_void,
  max_agl,
  corner  // a corner of the path as flown (vehicle.flight) that cannot be flown or is not clear
};

const char* to_string(ConstraintKind kind);

struct Violation {
  ConstraintKind kind;
  int index = -1;   // node index (turn, altitude, endpoint, off_map) or segment index, -1 if global
  int sample = -1;  // clearance: sample index within the segment
  double value = 0.0;  // measured value (km or degrees)
  double limit = 0.0;  // the bound it breaks
  std::string message;
};

// One clearance sample of the sampled rule as the evaluator judged it (EvaluateOptions::
// keep_samples): segment i from node i to i + 1, sample s of its m intervals, the point and the
// ground under it.
struct ClearanceSample {
  int segment = 0;
  int sample = 0;
  double x_km = 0.0, y_km = 0.0, z_km = 0.0;
  double ground_km = 0.0;
};

struct Evaluation {
  bool feasible = false;
  double cost = std::numeric_limits<double>::quiet_NaN();  // NaN when infeasible
  double raw_cost = 0.0;                                   // eq. 4 sum, even when infeasible
  double length_km = 0.0;
  double min_segment_km = std::numeric_limits<double>::infinity();
  double max_turn_deg = 0.0;
  double max_climb_deg = 0.0;
  double min_clearance_km = std::numeric_limits<double>::infinity();  // min z - terrain
  double min_altitude_km = std::numeric_limits<double>::infinity();
  double max_altitude_km = -std::numeric_limits<double>::infinity();
  long samples_checked = 0;
  std::vector<Violation> violations;
  std::vector<ClearanceSample> samples;  // every clearance sample, when keep_samples was set
  // Certified clearance (EvaluateOptions::certified; model/certified.hpp). Informational: the
  // the problem statement's verdict above stays the sampled one; certified_note says where the two
  // disagree.
  bool certified_checked = false;
  CertifiedVerdict certified_verdict = CertifiedVerdict::undecided;
  // Lower bound of min(z - terrain - clearance) over every point of every segment.
  double certified_min_margin_km = std::numeric_limits<double>::quiet_NaN();
  double certified_attained_margin_km = std::numeric_limits<double>::quiet_NaN();  // at a point
  int certified_worst_segment = -1;
  double certified_worst_t = 0.0;  // that point is a + (b - a) t on the worst segment
  long certified_evaluations = 0;
  std::string certified_note;  // empty when the sampled and the certified check agree
  // Clearance verdict by the certified rule (constraints.certified_clearance): every segment
  // proven clear over the whole of its length, not only at the samples.
  bool certified_rule = false;
  // Source check (geo scenarios): every leg sampled every source_step_km against the source
  // raster itself (geo/geo_raster.hpp SourceRaster), Gaussian peaks added as in eq. 3; with a
  // fixed wing's turn radius, the path as flown (the legs between tangent points, the arcs).
  bool source_checked = false;
  double source_step_km = 0.0;
  long source_samples = 0;
  // min z - ground over real cells only: a sample whose bilinear support touches a void is not
  // counted here (its ground is the user's statement, void_min_clearance_km below).
  double source_min_clearance_km = std::numeric_limits<double>::infinity();
  int source_worst_segment = -1;
  double source_worst_t = 0.0;
  // With a fixed wing's turn radius the check follows the path as flown (each corner's arc); the
  // node whose arc holds the lowest sample, -1 when it lies on a leg (then at source_worst_t).
  int source_worst_corner = -1;
  // The excess clearance over real cells: z - ground - clearance at the source check's samples,
  // their median and largest (NaN without a sample). What the guarantee costs in altitude.
  double source_excess_median_km = std::numeric_limits<double>::quiet_NaN();
  double source_excess_max_km = std::numeric_limits<double>::quiet_NaN();
  // No-data under the trajectory: samples of the source check whose bilinear support holds a
  // void cell, the legs holding such samples (they rely on the user's statement of the ground
  // there, or are over_void violations without one), the clearance at those samples over the
  // stated bound, the largest void met (cells, m^2), and the statement itself ("" without one).
  long void_samples = 0;
  long void_legs = 0;
  double void_min_clearance_km = std::numeric_limits<double>::infinity();
  long largest_void_cells = 0;
  double largest_void_m2 = 0.0;
  std::string void_statement;
  // Ceiling above ground (constraints.max_agl_m): the largest z - ground the source check saw over
  // real cells, and whether every segment was proven below the ceiling over its whole length.
  bool ceiling_checked = false;
  double source_max_agl_km = -std::numeric_limits<double>::infinity();
  bool ceiling_certified = false;
  double max_agl_km = std::numeric_limits<double>::quiet_NaN();  // the ceiling applied
  // constraints.dem_error_m (geo scenarios): already added to the clearance and taken off the
  // ceiling above; reported so that a reader knows what the figures include.
  double dem_error_km = 0.0;
  // The path as flown (constraints.flight): the corners judged, the lowest margin of a corner's
  // lowest altitude over the highest ground of its box (planning grid, less clearance), the
  // largest corner distance d, and one sentence of what was assumed ("" without a flight model).
  bool flight_checked = false;
  long corners_checked = 0;
  double corner_min_margin_km = std::numeric_limits<double>::infinity();
  int corner_worst = -1;
  double corner_max_distance_km = 0.0;
  std::string flight_assumption;
};

struct EvaluateOptions {
  double endpoint_tolerance_km = 1e-6;
  std::size_t max_violations = 1000;  // stop listing (not checking) past this many
  // Horizontal step between clearance samples; 0 = the scenario's (docs/problem.md section 3). A
  // finer step is a stricter check of the same rule (the refinement validates at 0.01 km with it).
  double sampling_step_km = 0.0;
  bool certified = false;  // also run the certified clearance check
  CertifyOptions certify;
  // Geo scenarios: also sample every leg against the source raster; step 0 = the scenario's
  // constraints.source_step_m.
  bool source_check = true;
  double source_step_km = 0.0;
  // Keep every clearance sample in Evaluation::samples (for plots and the Python arrays); the
  // verdict is the same either way.
  bool keep_samples = false;
};

Evaluation evaluate(const Problem& problem, const Trajectory& nodes,
                    const EvaluateOptions& options = {});

}  // namespace uavplan
