// A Problem is a validated scenario made concrete: the terrain loaded, S and T placed by the
// spec's rule, the lattice geometry derived (planes, rows, levels, perturbation limits) and the
// lattice's shared edge tables built once for every planner.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "uavplan/core/vec3.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

class Lattice;
class GeoFrame;

struct ProblemOptions {
  int threads = 1;            // threads used to build the lattice tables (results do not depend on it)
  bool build_lattice = true;  // false: evaluation only (lattice() must not be called)
  // Also require every lattice edge to pass the certified clearance check (model/certified.hpp)
  // over the whole segment, not only the spec's samples: the lattice optimum is then certified.
  bool certified_edges = false;
  // Leave out the edges of nodes no S-T path can visit (LatticeOptions::prune_unreachable).
  bool prune_unreachable = true;
  // Progress of the lattice build (LatticeOptions::progress); may be empty.
  std::function<void(double fraction, const std::string& what)> progress = {};
  // Build the lattice's edge tables (LatticeOptions::tables). Without them only a planner that
  // decides edges on demand (Planner::needs_lattice_tables() false) can run on the problem.
  bool lattice_tables = true;
};

class Problem {
 public:
  // Validates the scenario, loads the terrain, places S and T, builds the lattice.
  // Throws InputError on bad input.
  static Problem build(const Scenario& scenario, const ProblemOptions& options = {});

  const Scenario& scenario() const { return scenario_; }
  const Terrain& terrain() const { return *terrain_; }
  std::shared_ptr<const Terrain> terrain_ptr() const { return terrain_; }
  // The lattice with its edge tables; throws std::logic_error if built without a lattice or
  // without tables (ProblemOptions::lattice_tables).
  const Lattice& lattice() const;
  // The lattice, with or without tables: its geometry, turn tables and stats are always there.
  const Lattice& lattice_geometry() const;
  const Vec3& start() const { return start_; }
  const Vec3& target() const { return target_; }
  int n() const { return n_; }            // planes, S and T included
  double plane_x(int k) const;            // spec section 4
  int l_y() const { return l_y_; }        // perturbation limits in rows / levels per plane
  int l_z() const { return l_z_; }
  double lattice_build_seconds() const { return lattice_build_seconds_; }
  // Geo-referenced scenarios only (nullptr otherwise): the local frame the km model lives in,
  // and what the raster loader did (driver, CRS, grid step, no-data cells filled).
  const GeoFrame* geo_frame() const { return geo_frame_.get(); }
  std::shared_ptr<const GeoFrame> geo_frame_ptr() const { return geo_frame_; }
  const GeoRasterInfo& geo_raster_info() const { return geo_raster_info_; }

 private:
  Problem() = default;
  Scenario scenario_;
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
};

// Altitude of an endpoint: terrain + max(agl, clearance), raised to the next multiple of h_z.
double place_endpoint_z(const Terrain& terrain, const Endpoint& e, const Constraints& c,
                        double h_z_km);

// Loads the terrain of a scenario (sine, raster, or a geo raster warped into its frame) with its
// threats folded in (eq. 3).
std::shared_ptr<const Terrain> make_terrain(const Scenario& scenario);

}  // namespace uavplan
