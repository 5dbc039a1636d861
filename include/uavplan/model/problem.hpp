// A Problem is a validated scenario made concrete: the terrain loaded, S and T placed by the
// the problem statement's rule, the lattice geometry derived (planes, rows, levels, perturbation
// limits) and the lattice's shared edge tables built once for every planner.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "uavplan/core/cancel.hpp"
#include "uavplan/core/vec3.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

class Lattice;
struct LatticeSite;
class GeoFrame;
class SourceRaster;

struct ProblemOptions {
  int threads = 1;  // threads used to build the lattice tables (results do not depend on it)
  bool build_lattice = true;  // false: evaluation only (lattice() must not be called)
  // Also require every lattice edge to pass the certified clearance check (model/certified.hpp)
  // over the whole segment, not only the problem statement's samples: the lattice optimum is then
  // certified. Always on when the scenario's constraints.certified_clearance is (geo scenarios'
  // default).
  bool certified_edges = false;
  // Leave out the edges of nodes no S-T path can visit (LatticeOptions::prune_unreachable).
  bool prune_unreachable = true;
  // Memory limit in bytes for the terrain grid and the lattice tables (core/budget.hpp); 0 = the
  // default, half of the physical memory. Past it Problem::build throws MemoryLimitError.
  std::uint64_t max_memory_bytes = 0;
  // Progress of the lattice build (LatticeOptions::progress); may be empty.
  std::function<void(double fraction, const std::string& what)> progress = {};
  // Build the lattice's edge tables (LatticeOptions::tables). Without them only a planner that
  // decides edges on demand (Planner::needs_lattice_tables() false) can run on the problem.
  bool lattice_tables = true;
  // Tripped from another thread, build() throws CancelledError (LatticeOptions::cancel).
  CancelToken cancel = {};
};

// An aircraft limit the lattice cannot express: the steepest climb or dive a lattice move makes,
// atan(l_z h_z / dx), or the largest turn between two moves, 2 atan(l_y h_y / dx) (dx the plane
// spacing), lies below the scenario's limit, so no lattice planner can use the aircraft's full
// manoeuvre. Keys are the user's own (lattice.h_z_km, or lattice.h_z_m for a geo scenario).
struct LatticeCap {
  enum class Kind { climb, dive, turn } kind = Kind::climb;
  std::string limit_key;  // "constraints.max_climb_deg", ... (climb/dive: one key if shared)
  double limit_deg = 0.0;
  double expressible_deg = 0.0;  // what the lattice's moves reach
  std::string lambda_key;        // "lattice.lambda_z" or "lattice.lambda_y"
  double lambda_needed = 0.0;    // smallest lambda that expresses the limit (steps unchanged)
  std::string step_key;          // "lattice.h_z_km" / "lattice.h_y_m" ...
  double step_needed = 0.0;      // smallest step (km) that expresses it (lambda unchanged)
  std::string message;           // the warning sentence, in the user's keys and units
};

class Problem {
 public:
  // Validates the scenario, loads the terrain, places S and T, builds the lattice.
  // Throws InputError on bad input.
  static Problem build(const Scenario& scenario, const ProblemOptions& options = {});
  // The same over a terrain of the caller's own (any Terrain subclass): it replaces the terrain
  // the scenario names (scenario.terrain is still validated, then unused, and is what a result
  // file echoes). The scenario's Gaussian peaks are folded in over it (eq. 3, as over a raster)
  // and its no-fly cylinders are checked as always; clear scenario.threats for the bare terrain.
  // S and T must lie in terrain->extent(). A km scenario only: a geo scenario (Scenario::geo)
  // takes its terrain from its DEM and is InputError here, as is a null terrain or one whose
  // extent or slope bound is not a number. height_km must be finite on the whole extent; an
  // infinite slope_bound() is allowed (every clearance sample is then evaluated).
  static Problem build(const Scenario& scenario, std::shared_ptr<const Terrain> terrain,
                       const ProblemOptions& options = {});

  const Scenario& scenario() const { return *scenario_; }
  const Terrain& terrain() const { return *terrain_; }
  std::shared_ptr<const Terrain> terrain_ptr() const { return terrain_; }
  // The lattice with its edge tables; throws std::logic_error if built without a lattice or
  // without tables (ProblemOptions::lattice_tables).
  const Lattice& lattice() const;
  // The lattice, with or without tables: its geometry, turn tables and stats are always there.
  const Lattice& lattice_geometry() const;
  // What the lattice is built over (model/lattice.hpp): scenario, terrain, S, T, n, l_y, l_z.
  // EdgeChecker takes it to decide edges on demand; it shares what it names, so it outlives
  // nothing it needs.
  LatticeSite lattice_site() const;
  const Vec3& start() const { return start_; }
  const Vec3& target() const { return target_; }
  int n() const { return n_; }      // planes, S and T included
  double plane_x(int k) const;      // docs/problem.md section 4
  int l_y() const { return l_y_; }  // perturbation limits in rows / levels per plane
  int l_z() const { return l_z_; }
  double lattice_build_seconds() const { return lattice_build_seconds_; }
  // Geo-referenced scenarios only (nullptr otherwise): the local frame the km model lives in,
  // and what the raster loader did (driver, CRS, grid step, no-data cells filled).
  const GeoFrame* geo_frame() const { return geo_frame_.get(); }
  std::shared_ptr<const GeoFrame> geo_frame_ptr() const { return geo_frame_; }
  const GeoRasterInfo& geo_raster_info() const { return geo_raster_info_; }
  // The aircraft limits the lattice's steps cannot express (empty when it expresses them all).
  const std::vector<LatticeCap>& lattice_caps() const { return lattice_caps_; }
  // Everything about the problem the user should hear before trusting a result: one sentence
  // each (the lattice caps' messages). `plan` prints them to stderr and the result file keeps
  // them under "warnings".
  std::vector<std::string> warnings() const;
  // Geo scenarios only (nullptr otherwise): the source raster itself, which the evaluator's
  // source check samples (the terrain() above is the planning grid, an upper envelope of it).
  const SourceRaster* source_raster() const { return source_raster_.get(); }
  // With constraints.max_agl_m (geo scenarios): the negated lower envelope of the source, which
  // the ceiling is certified against (geo/geo_raster.hpp GeoRaster::negated_floor); else null.
  const Terrain* negated_floor() const { return negated_floor_.get(); }

 private:
  Problem() = default;
  // Both build() overloads: user_terrain null means the scenario's own terrain.
  static Problem build_over(const Scenario& scenario, std::shared_ptr<const Terrain> user_terrain,
                            const ProblemOptions& options);
  std::shared_ptr<const Scenario> scenario_;  // shared with lattice_site(), never changed
  std::shared_ptr<const Terrain> terrain_;
  std::shared_ptr<const Lattice> lattice_;
  Vec3 start_;
  Vec3 target_;
  int n_ = 0;
  int l_y_ = 1;
  int l_z_ = 1;
  double lattice_build_seconds_ = 0.0;
  std::shared_ptr<const GeoFrame> geo_frame_;
  GeoRasterInfo geo_raster_info_;
  std::vector<LatticeCap> lattice_caps_;
  std::shared_ptr<const SourceRaster> source_raster_;
  std::shared_ptr<const Terrain> negated_floor_;
};

// Altitude of an endpoint: terrain + max(agl, clearance), raised to the next multiple of h_z.
double place_endpoint_z(const Terrain& terrain, const Endpoint& e, const Constraints& c,
                        double h_z_km);

// Loads the terrain of a scenario (sine, raster, or a geo raster's planning grid) with its
// threats folded in (eq. 3). A raster grid is checked against max_memory_bytes (0 = default,
// core/budget.hpp) before it is read.
std::shared_ptr<const Terrain> make_terrain(const Scenario& scenario,
                                            std::uint64_t max_memory_bytes = 0);

}  // namespace uavplan
