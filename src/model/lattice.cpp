// Builds the shared lattice tables. The expensive part is clearance: for every horizontal line
// between a source column of plane k and a row of plane k + 1, the terrain samples (docs/problem.md
// section 3) are shared by every altitude pair over that line and evaluated lazily, skipping
// those the terrain's slope bound proves clear (detail/clearance_walk.hpp). Only edges between
// live nodes (Lattice::live) are evaluated; on the paper preset that is half of them. Planes are
// independent, so they are built in parallel; each plane's tables depend only on the plane, never
// on the thread count.
#include "uavplan/model/lattice.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <mutex>
#include <thread>

#include "model/detail/clearance_walk.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/boundary.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/flight.hpp"
#include "uavplan/model/scenario.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/terrain/terrain.hpp"

namespace uavplan {

int Lattice::node_at(int k, int row, int level) const {
  const Plane& p = planes_[k];
  if (k == 0 || k == planes() - 1) {
    return (p.rows[0] == row && p.levels[0] == level) ? 0 : -1;
  }
  if (row < row_min_ || row > row_max_ || level < 0 || level > level_max_) return -1;
  return (row - row_min_) * (level_max_ + 1) + level;
}

bool Lattice::live(int k, int u) const {
  const Plane& p = planes_[k];
  return p.rows[u] >= p.live_row_lo && p.rows[u] <= p.live_row_hi &&
         p.levels[u] >= p.live_level_lo && p.levels[u] <= p.live_level_hi;
}

double Lattice::corner_distance_km(int k, int row) const {
  const Plane& p = planes_[k];
  if (p.corner_d.empty()) return 0.0;
  return p.corner_d[static_cast<std::size_t>(row - p.turn_row_base)];
}

bool Lattice::turn_ok(int k, int u, int prev_row, int next_row) const {
  const Plane& p = planes_[k];
  const int dy = 2 * l_y_ + 1;
  const int r = p.rows[u];
  const int idx = ((r - p.turn_row_base) * dy + (r - prev_row + l_y_)) * dy + (next_row - r + l_y_);
  return p.turn[idx] != 0;
}

long Lattice::candidate_targets(int k, int u) const {
  const Plane& p = planes_[k];
  const Plane& next = planes_[k + 1];
  const int r = p.rows[u], j = p.levels[u];
  if (k + 1 == planes() - 1) {
    return std::abs(next.rows[0] - r) <= l_y_ && std::abs(next.levels[0] - j) <= l_z_;
  }
  const int rows = std::min(row_max_, r + l_y_) - std::max(row_min_, r - l_y_) + 1;
  const int levels = std::min(level_max_, j + l_z_) - std::max(0, j - l_z_) + 1;
  return static_cast<long>(std::max(0, rows)) * std::max(0, levels);
}

long Lattice::candidate_edges() const {
  long total = 0;
  for (int k = 0; k + 1 < planes(); ++k) {
    for (int u = 0; u < plane_size(k); ++u) total += candidate_targets(k, u);
  }
  return total;
}

EdgeChecker::EdgeChecker(const LatticeSite& site, const Lattice& lattice)
    : site_(site),
      lat_(lattice),
      climb_(site.scenario->constraints),
      separate_dive_(site.scenario->constraints.max_dive_deg.has_value()) {}

long EdgeChecker::lowest_clear_levels(int k, int row, int di, std::vector<int>& lowest) const {
  const Lattice& lat = lat_;
  const Lattice::Plane& pl = lat.planes_[k];
  const Lattice::Plane& next = lat.planes_[k + 1];
  const Constraints& c = site_.scenario->constraints;
  const bool first = k == 0;
  const bool last = k + 1 == lat.planes() - 1;
  const int levels_here = first ? 1 : lat.level_max_ + 1;
  const int none = lat.level_max_ + 1;
  const int lz = lat.l_z_;
  lowest.assign(static_cast<std::size_t>(levels_here), none);
  const int trow = row + di;
  const int u0 = first ? 0 : (row - lat.row_min_) * levels_here;
  // Representative target on the line: the first existing level.
  int v0 = -1;
  for (int j = 0; j <= lat.level_max_ && v0 < 0; ++j) v0 = lat.node_at(k + 1, trow, j);
  if (v0 < 0 || trow < next.live_row_lo || trow > next.live_row_hi) return 0;
  const Vec3& a0 = pl.nodes[u0];
  const Vec3& b0 = next.nodes[v0];
  const int m = sample_intervals(horizontal_distance(a0, b0), c.sampling_step_km);
  const SampleRange samples = clearance_samples(first, last, m);
  detail::LineClearance line(*site_.terrain, c.clearance_km, a0.x, a0.y, b0.x, b0.y, m,
                             samples.first, samples.last);
  // With the early altitude rule the line is judged level at the lower end altitude (still
  // monotone in both altitudes).
  const bool early = c.flight && c.flight->altitude == FlightAltitude::early;
  auto clear = [&](double za, double zb) {
    return early ? line.clear(std::min(za, zb), std::min(za, zb)) : line.clear(za, zb);
  };
  // Clearance is monotone in both altitudes (every sample altitude is non-decreasing in za and
  // zb, also in floating point), so the lowest clear target level never rises with the source
  // level and each source level needs only the tests that step below the previous one.
  int known_clear = none;
  for (int lu = 0; lu < levels_here; ++lu) {
    const int u = u0 + lu;
    if (!lat.live(k, u)) continue;
    const Vec3& a = pl.nodes[u];
    const int lev = pl.levels[u];
    if (last) {
      lowest[lu] = clear(a.z, b0.z) ? next.levels[0] : none;
      continue;
    }
    // Only live target levels are searched; known_clear stays valid whatever the range, since
    // every level at or above it is clear.
    const int lo = std::max({0, lev - lz, next.live_level_lo});
    const int hi = std::min({lat.level_max_, lev + lz, next.live_level_hi});
    int low = std::max(lo, std::min(known_clear, hi + 1));
    // The target's own altitude (the boundary rule may have snapped it onto z_max).
    while (low - 1 >= lo && clear(a.z, next.nodes[lat.node_at(k + 1, trow, low - 1)].z)) {
      --low;
    }
    if (low <= hi) known_clear = low;
    lowest[lu] = low > hi ? none : low;
  }
  return line.samples_evaluated();
}

EdgeStatus EdgeChecker::check(int k, int u, int d, int lowest, double& cost) const {
  const Lattice& lat = lat_;
  const Lattice::Plane& next = lat.planes_[k + 1];
  const Constraints& c = site_.scenario->constraints;
  const int trow = lat.row(k, u) + lat.decision_di(d);
  const int tlev = lat.level(k, u) + lat.decision_dj(d);
  if (!lat.live(k, u) || trow < next.live_row_lo || trow > next.live_row_hi ||
      tlev < next.live_level_lo || tlev > next.live_level_hi) {
    return EdgeStatus::pruned;
  }
  const Vec3& a = lat.node(k, u);
  const Vec3& b = next.nodes[lat.edge_target(k, u, d)];
  if (distance(a, b) < c.min_segment_km) return EdgeStatus::min_segment;
  if (!climb_.allows(a, b)) {
    return separate_dive_ && b.z < a.z ? EdgeStatus::max_dive : EdgeStatus::max_climb;
  }
  const std::vector<NoFlyCylinder>& cylinders = site_.scenario->threats.no_fly_cylinders;
  if (!cylinders.empty() && first_cylinder_hit(a, b, cylinders) >= 0) return EdgeStatus::threat;
  if (tlev < lowest) return EdgeStatus::clearance;
  const FlightModel* flight = c.flight ? &*c.flight : nullptr;
  if (lat.certified_edges_) {
    CertifyOptions certify;
    certify.verdict_only = true;  // only the sign matters for an edge
    Vec3 lo_a, lo_b;              // the altitudes the aircraft may fly it at (model/flight.hpp)
    leg_for_clearance(flight, a, b, lo_a, lo_b);
    // Against clearance less the rounding allowance, as the evaluator's certified check.
    if (certify_segment(*site_.terrain, lo_a, lo_b, c.clearance_km - kClearanceRoundingKm, certify)
            .verdict != CertifiedVerdict::clear) {
      return EdgeStatus::clearance;
    }
  }
  if (c.max_agl_km && site_.negated_floor != nullptr) {
    Vec3 hi_a, hi_b;
    leg_for_ceiling(flight, a, b, hi_a, hi_b);
    if (!below_ceiling(*site_.negated_floor, hi_a, hi_b, *c.max_agl_km)) return EdgeStatus::ceiling;
  }
  if (flight != nullptr &&
      (!corner_end_clear(b, a, k, lat.row(k, u)) || !corner_end_clear(a, b, k + 1, trow))) {
    return EdgeStatus::corner;
  }
  cost = segment_cost(a, b, site_.scenario->cost);
  return EdgeStatus::ok;
}

bool EdgeChecker::corner_end_clear(const Vec3& a, const Vec3& b, int kb, int rb) const {
  if (kb == 0 || kb == lat_.planes() - 1) return true;  // S and T are no corners
  const Lattice::Plane& p = lat_.planes_[kb];
  const std::size_t i = static_cast<std::size_t>(rb - p.turn_row_base);
  const Constraints& c = site_.scenario->constraints;
  double lo, hi;
  leg_band_near_end(*c.flight, a, b, p.corner_d[i], lo, hi);
  // Without the evaluator's rounding allowance: whatever the turn, its corner then passes there.
  if (!(lo >= p.corner_ground[i] + c.clearance_km)) return false;
  return !c.max_agl_km || p.corner_floor.empty() || hi - p.corner_floor[i] <= *c.max_agl_km;
}

struct LatticeBuilder {
  const LatticeSite& site;
  Lattice& lat;
  double h_y, h_z;
  double y_lo, y_hi, z_hi;  // the map's y range and z_max: rows and levels are snapped into them
  bool prune;
  double inset;        // kMissionInsetKm for a geo problem, else 0
  CancelToken cancel;  // polled per row of the turn tables and per column of the edge tables

  // Coordinates of row r and level j; the boundary rule (model/boundary.hpp) puts a multiple the
  // tolerance admitted onto the bound, and a geo problem's nodes the mission inset inside it, so
  // no node lies outside what the evaluator accepts, before or after a mission's rounding.
  double row_y(int r) const { return snap_inside(r * h_y, y_lo, y_hi, inset); }
  double level_z(int j) const { return snap_inside(j * h_z, 0.0, z_hi, inset); }

  void make_nodes() {
    const int n = site.n;
    const Scenario& sc = *site.scenario;
    const Terrain& terrain = *site.terrain;
    lat.planes_.resize(n);
    for (int k = 0; k < n; ++k) {
      Lattice::Plane& pl = lat.planes_[k];
      if (k == 0 || k == n - 1) {
        const Vec3 e = k == 0 ? site.start : site.target;
        // Off-grid endpoints take the nearest row and level (docs/problem.md section 4).
        const int row =
            std::clamp(static_cast<int>(std::lround(e.y / h_y)), lat.row_min_, lat.row_max_);
        pl.nodes = {e};
        pl.rows = {row};
        pl.levels = {static_cast<int>(std::lround(e.z / h_z))};
        pl.clear = {1};
        continue;
      }
      const double x = site.plane_x(k);
      // Reserved so that the arrays hold exactly what estimate_lattice_memory counts.
      const std::size_t count =
          static_cast<std::size_t>(lat.row_max_ - lat.row_min_ + 1) * (lat.level_max_ + 1);
      pl.nodes.reserve(count);
      pl.rows.reserve(count);
      pl.levels.reserve(count);
      pl.clear.reserve(count);
      for (int r = lat.row_min_; r <= lat.row_max_; ++r) {
        const double y = row_y(r);
        const double ground = terrain.height_km(x, y) + sc.constraints.clearance_km;
        for (int j = 0; j <= lat.level_max_; ++j) {
          const double z = level_z(j);
          pl.nodes.push_back({x, y, z});
          pl.rows.push_back(r);
          pl.levels.push_back(j);
          pl.clear.push_back(z >= ground ? 1 : 0);
        }
      }
    }
    set_live_ranges();
  }

  // Each lattice move changes the row by at most l_y and the level by at most l_z, and every row
  // and level between the bounds exists on an interior plane, so node (k, row, level) lies on some
  // S-T path of the lattice (constraints aside) exactly when it is within those steps of both
  // endpoints. Without pruning every node is live.
  void set_live_ranges() {
    const int n = site.n;
    const Lattice::Plane& s = lat.planes_[0];
    const Lattice::Plane& t = lat.planes_[n - 1];
    for (int k = 0; k < n; ++k) {
      Lattice::Plane& pl = lat.planes_[k];
      const bool endpoint = k == 0 || k == n - 1;
      int row_lo = endpoint ? pl.rows[0] : lat.row_min_,
          row_hi = endpoint ? pl.rows[0] : lat.row_max_;
      int lev_lo = endpoint ? pl.levels[0] : 0, lev_hi = endpoint ? pl.levels[0] : lat.level_max_;
      if (prune) {
        // In 64 bits (l_y * k can exceed an int); each bound is then clamped into the int
        // range of the plane's rows and levels, or leaves an empty range.
        const long long to_s = k, to_t = n - 1 - k, ly = lat.l_y_, lz = lat.l_z_;
        auto lo = [](long long a, long long b, long long c) {
          return static_cast<int>(std::min<long long>(std::max({a, b, c}), INT_MAX));
        };
        auto hi = [](long long a, long long b, long long c) {
          return static_cast<int>(std::max<long long>(std::min({a, b, c}), INT_MIN));
        };
        row_lo = lo(row_lo, s.rows[0] - ly * to_s, t.rows[0] - ly * to_t);
        row_hi = hi(row_hi, s.rows[0] + ly * to_s, t.rows[0] + ly * to_t);
        lev_lo = lo(lev_lo, s.levels[0] - lz * to_s, t.levels[0] - lz * to_t);
        lev_hi = hi(lev_hi, s.levels[0] + lz * to_s, t.levels[0] + lz * to_t);
      }
      pl.live_row_lo = row_lo;
      pl.live_row_hi = row_hi;
      pl.live_level_lo = lev_lo;
      pl.live_level_hi = lev_hi;
    }
  }

  struct PlaneCounts {
    long samples = 0, edges = 0, feasible = 0, pruned = 0;
  };

  // The turn rule of a (prev, cur, next) triple: theta_1, and with a flight model a corner
  // distance d (returned) of at most half of each horizontal leg.
  bool turn_allowed(const Vec3& pp, const Vec3& cur, const Vec3& np, double max_turn,
                    double& d) const {
    const double turn = turn_angle_rad(pp, cur, np);
    if (!(turn <= max_turn)) return false;
    const std::optional<FlightModel>& flight = site.scenario->constraints.flight;
    if (!flight) return true;
    d = uavplan::corner_distance_km(*flight, turn);
    return d <= 0.5 * std::min(horizontal_distance(pp, cur), horizontal_distance(cur, np));
  }

  // With a flight model: the highest ground (and lowest, with a ceiling) within each row's
  // largest corner distance of the node.
  void corner_grounds(int k) {
    Lattice::Plane& pl = lat.planes_[k];
    if (pl.corner_d.empty()) return;
    const double x = site.plane_x(k);
    pl.corner_ground.resize(pl.corner_d.size());
    if (site.negated_floor != nullptr) pl.corner_floor.resize(pl.corner_d.size());
    for (std::size_t i = 0; i < pl.corner_d.size(); ++i) {
      const Extent box =
          square_around(x, row_y(lat.row_min_ + static_cast<int>(i)), pl.corner_d[i]);
      pl.corner_ground[i] = site.terrain->max_height_in(box);
      if (site.negated_floor != nullptr)
        pl.corner_floor[i] = -site.negated_floor->max_height_in(box);
    }
  }

  // Turn table of interior plane k (and its corner figures with a flight model). Every plane's
  // is built before any edge, since an edge's corner rule reads both of its planes'.
  void build_turns(int k) {
    const int n = site.n;
    const Constraints& c = site.scenario->constraints;
    const double max_turn = deg_to_rad(c.max_turn_deg);
    const int ly = lat.l_y_;
    Lattice::Plane& pl = lat.planes_[k];
    if (k > 0 && k < n - 1) {
      const Lattice::Plane& prev = lat.planes_[k - 1];
      const Lattice::Plane& next = lat.planes_[k + 1];
      const int dy = 2 * ly + 1;
      pl.turn_row_base = lat.row_min_;
      const int rows = lat.row_max_ - lat.row_min_ + 1;
      pl.turn.assign(static_cast<std::size_t>(rows) * dy * dy, 0);
      if (site.scenario->constraints.flight)
        pl.corner_d.assign(static_cast<std::size_t>(rows), 0.0);
      const double x = site.plane_x(k);
      for (int r = lat.row_min_; r <= lat.row_max_; ++r) {
        cancel.throw_if_cancelled("lattice build");  // (2 l_y + 1)^2 turns per row
        const Vec3 cur{x, row_y(r), 0.0};
        for (int a = -ly; a <= ly; ++a) {
          const int prow = r - a;
          const Vec3 pp = (k == 1) ? prev.nodes[0] : Vec3{site.plane_x(k - 1), row_y(prow), 0.0};
          for (int b = -ly; b <= ly; ++b) {
            const int nrow = r + b;
            const Vec3 np =
                (k + 1 == n - 1) ? next.nodes[0] : Vec3{site.plane_x(k + 1), row_y(nrow), 0.0};
            double d = 0.0;
            const bool ok = turn_allowed(pp, cur, np, max_turn, d);
            pl.turn[((r - lat.row_min_) * dy + (a + ly)) * dy + (b + ly)] = ok ? 1 : 0;
            if (ok && !pl.corner_d.empty()) {
              double& dmax = pl.corner_d[static_cast<std::size_t>(r - lat.row_min_)];
              dmax = std::max(dmax, d);
            }
          }
        }
      }
      corner_grounds(k);
    }
  }

  // Edge tables of plane k (edges to plane k + 1).
  PlaneCounts build_plane(int k) {
    const int n = site.n;
    const int ly = lat.l_y_, lz = lat.l_z_;
    const int dcount = lat.decisions();
    Lattice::Plane& pl = lat.planes_[k];
    PlaneCounts counts;

    if (k == n - 1 || !lat.has_tables_) return counts;
    // Table rows for the live nodes; the others only count their candidate edges (all pruned).
    pl.slot.assign(pl.nodes.size(), -1);
    int live_nodes = 0;
    for (int u = 0; u < static_cast<int>(pl.nodes.size()); ++u) {
      if (lat.live(k, u)) {
        pl.slot[u] = live_nodes++;
        continue;
      }
      const long targets = lat.candidate_targets(k, u);
      counts.edges += targets;
      counts.pruned += targets;
    }
    const std::size_t size = static_cast<std::size_t>(live_nodes) * dcount;
    pl.edge_cost.assign(size, Lattice::kInfinity);
    pl.edge_status.assign(size, EdgeStatus::no_node);

    // Nodes of plane k are grouped by row ("columns" of equal x, y); all share one line per di.
    const int levels_here = k == 0 ? 1 : lat.level_max_ + 1;
    const int columns = static_cast<int>(pl.nodes.size()) / levels_here;
    const EdgeChecker checker(site, lat);
    std::vector<int> lowest;
    for (int col = 0; col < columns; ++col) {
      const int u0 = col * levels_here;
      const int row = pl.rows[u0];
      if (row < pl.live_row_lo || row > pl.live_row_hi) continue;  // no live node in the column
      cancel.throw_if_cancelled("lattice build");
      for (int di = -ly; di <= ly; ++di) {
        counts.samples += checker.lowest_clear_levels(k, row, di, lowest);
        for (int lu = 0; lu < levels_here; ++lu) {
          const int u = u0 + lu;
          if (pl.slot[u] < 0) continue;  // not live: no table row, every edge pruned
          for (int dj = -lz; dj <= lz; ++dj) {
            const int d = lat.decision(di, dj);
            if (lat.edge_target(k, u, d) < 0) continue;
            const std::size_t e = static_cast<std::size_t>(pl.slot[u]) * dcount + d;
            double cost = Lattice::kInfinity;
            pl.edge_status[e] = checker.check(k, u, d, lowest[lu], cost);
            if (pl.edge_status[e] == EdgeStatus::ok) pl.edge_cost[e] = cost;
          }
        }
      }
    }
    for (const EdgeStatus s : pl.edge_status) {
      counts.edges += s != EdgeStatus::no_node;
      counts.feasible += s == EdgeStatus::ok;
      counts.pruned += s == EdgeStatus::pruned;
    }
    return counts;
  }
};

LatticeShape make_lattice_shape(const Scenario& sc, const Extent& ext, const Vec3& start,
                                const Vec3& target, double n, double l_y, double l_z) {
  const double h_y = sc.lattice.h_y_km, h_z = sc.lattice.h_z_km;
  LatticeShape s;
  s.planes = n;
  s.row_min = std::ceil(ext.y_min_km / h_y - 1e-9);
  s.row_max = std::floor(ext.y_max_km / h_y + 1e-9);
  s.levels = std::floor(sc.constraints.z_max_km / h_z + 1e-9) + 1.0;
  s.l_y = l_y;
  s.l_z = l_z;
  // As make_nodes places the endpoints.
  s.start_row = std::clamp(std::round(start.y / h_y), s.row_min, s.row_max);
  s.start_level = std::round(start.z / h_z);
  s.target_row = std::clamp(std::round(target.y / h_y), s.row_min, s.row_max);
  s.target_level = std::round(target.z / h_z);
  // Every node lies on the map, so no line between two of them is longer than its diagonal.
  s.max_line_km = std::hypot(ext.x_max_km - ext.x_min_km, ext.y_max_km - ext.y_min_km);
  s.sampling_step_km = sc.constraints.sampling_step_km;
  return s;
}

std::string lattice_size_keys(bool geo) {
  return geo ? "lattice.h_y_m, lattice.h_z_m, lattice.lambda_y, lattice.lambda_z, lattice.n or "
               "lattice.h_x_m, constraints.z_max_m or frame.corridor_half_width_m"
             : "lattice.h_y_km, lattice.h_z_km, lattice.lambda_y, lattice.lambda_z, lattice.n or "
               "lattice.h_x_km, constraints.z_max_km or the map's y extent";
}

MemoryEstimate estimate_lattice_memory(const LatticeShape& s, const LatticeOptions& options) {
  MemoryEstimate e;
  const double n = s.planes;
  const double rows = std::max(0.0, s.row_max - s.row_min + 1.0);
  const double per_plane = rows * s.levels;  // nodes of an interior plane
  const double dy = 2.0 * s.l_y + 1.0, decisions = dy * (2.0 * s.l_z + 1.0);
  const double interior = std::max(0.0, n - 2.0);
  e.add(n, 512.0);  // a Plane each (vector headers, ranges) and its PlaneCounts
  // Nodes: position, row, level, clear flag, table slot (slot on every plane but the last).
  e.add(interior * per_plane, sizeof(Vec3) + 2 * sizeof(int) + 1 + sizeof(int));
  e.add(2.0, sizeof(Vec3) + 3 * sizeof(int) + 1);
  e.add(interior * rows, dy * dy);             // turn tables
  e.add(interior * rows, 3 * sizeof(double));  // corner figures (with a flight model)
  e.add(decisions, 2 * sizeof(int));
  // Per worker, one clearance line buffer of m + 1 doubles (detail::LineClearance); m never
  // exceeds kMaxSampleIntervals (sample_intervals refuses more).
  const double workers = std::clamp(static_cast<double>(options.threads), 1.0, std::max(1.0, n));
  const double m = std::min(std::ceil(s.max_line_km / s.sampling_step_km), kMaxSampleIntervals);
  e.add(workers, (m + 2.0) * sizeof(double));
  // Edge tables (cost + status per decision) for the live nodes of planes 0..n-2. Without
  // pruning (or past 1e7 planes, where the loop below would cost time and the node arrays alone
  // are gigabytes) every node counts as live: still an upper bound.
  // Without tables (LatticeOptions::tables) only the geometry above is allocated.
  if (!options.tables) return e;
  const double entry = sizeof(double) + sizeof(EdgeStatus);
  if (!options.prune_unreachable || !(n <= 1e7)) {
    e.add(1.0 + interior * per_plane, decisions * entry);
    return e;
  }
  // Exact live nodes per plane (LatticeBuilder::set_live_ranges), plane by plane.
  double live = 1.0;  // S
  for (double k = 1.0; k + 1.0 < n; k += 1.0) {
    const double to_s = k, to_t = n - 1.0 - k;
    const double r_lo =
        std::max({s.row_min, s.start_row - s.l_y * to_s, s.target_row - s.l_y * to_t});
    const double r_hi =
        std::min({s.row_max, s.start_row + s.l_y * to_s, s.target_row + s.l_y * to_t});
    const double v_lo =
        std::max({0.0, s.start_level - s.l_z * to_s, s.target_level - s.l_z * to_t});
    const double v_hi =
        std::min({s.levels - 1.0, s.start_level + s.l_z * to_s, s.target_level + s.l_z * to_t});
    live += std::max(0.0, r_hi - r_lo + 1.0) * std::max(0.0, v_hi - v_lo + 1.0);
  }
  e.add(live, decisions * entry);
  return e;
}

std::shared_ptr<const Lattice> Lattice::build(const LatticeSite& site,
                                              const LatticeOptions& options) {
  Stopwatch watch;
  const Scenario& sc = *site.scenario;
  const Extent ext = site.terrain->extent();
  check_memory(estimate_lattice_memory(
                   make_lattice_shape(sc, ext, site.start, site.target, site.n, site.l_y, site.l_z),
                   options),
               options.max_memory_bytes, "lattice tables", lattice_size_keys(sc.geo.has_value()));
  auto lat = std::make_shared<Lattice>();
  const double h_y = sc.lattice.h_y_km, h_z = sc.lattice.h_z_km;
  lat->l_y_ = site.l_y;
  lat->l_z_ = site.l_z;
  for (int d = 0; d < lat->decisions(); ++d) {
    lat->decision_di_.push_back(d / (2 * lat->l_z_ + 1) - lat->l_y_);
    lat->decision_dj_.push_back(d % (2 * lat->l_z_ + 1) - lat->l_z_);
  }
  lat->row_min_ = first_multiple_index(ext.y_min_km, h_y);
  lat->row_max_ = last_multiple_index(ext.y_max_km, h_y);
  lat->level_max_ = last_multiple_index(sc.constraints.z_max_km, h_z);

  lat->has_tables_ = options.tables;
  lat->certified_edges_ = options.certified_edges;
  LatticeBuilder b{site,
                   *lat,
                   h_y,
                   h_z,
                   ext.y_min_km,
                   ext.y_max_km,
                   sc.constraints.z_max_km,
                   options.prune_unreachable,
                   sc.geo ? kMissionInsetKm : 0.0,
                   options.cancel};
  b.make_nodes();
  const int n = site.n;
  std::vector<LatticeBuilder::PlaneCounts> counts(n);
  const int workers = std::clamp(options.threads, 1, n);
  // Planes finish in any order on several threads; the report is serialised and counts them.
  std::mutex progress_mutex;
  int planes_done = 0;
  ParallelErrors errors;  // an exception in a worker is rethrown here, not std::terminate
  auto turns = [&](int k) { errors.run(k, [&] { b.build_turns(k); }); };
  auto build = [&](int k) {
    errors.run(k, [&] {
      counts[k] = b.build_plane(k);
      if (!options.progress) return;
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++planes_done;
      options.progress(
          static_cast<double>(planes_done) / n,
          "lattice: " + std::to_string(planes_done) + " of " + std::to_string(n) + " planes");
    });
  };
  // Two passes over the planes: every turn table first (an edge reads the corner figures of
  // both its planes), then the edge tables.
  auto each_plane = [&](auto&& work) {
    if (workers == 1) {
      for (int k = 0; k < n; ++k) work(k);
      return;
    }
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w) {
      pool.emplace_back([&, w] {
        for (int k = w; k < n; k += workers) work(k);
      });
    }
    for (auto& t : pool) t.join();
  };
  each_plane(turns);
  errors.rethrow();
  each_plane(build);
  errors.rethrow();

  LatticeStats& st = lat->stats_;
  for (int k = 0; k < n; ++k) {
    const Plane& p = lat->planes_[k];
    st.nodes += static_cast<long>(p.nodes.size());
    st.terrain_samples += counts[k].samples;
    st.edges += counts[k].edges;
    st.feasible_edges += counts[k].feasible;
    st.pruned_edges += counts[k].pruned;
    // Capacities, not sizes: what the arrays hold (estimate_lattice_memory bounds this).
    st.memory_bytes +=
        p.nodes.capacity() * sizeof(Vec3) + p.rows.capacity() * sizeof(int) +
        p.levels.capacity() * sizeof(int) + p.clear.capacity() + p.slot.capacity() * sizeof(int) +
        p.edge_cost.capacity() * sizeof(double) + p.edge_status.capacity() * sizeof(EdgeStatus) +
        p.turn.capacity() +
        (p.corner_d.capacity() + p.corner_ground.capacity() + p.corner_floor.capacity()) *
            sizeof(double);
  }
  st.tables = options.tables;
  // Without tables nothing is evaluated; the candidate edges are still known from the geometry.
  if (!options.tables) st.edges = lat->candidate_edges();
  st.build_seconds = watch.seconds();
  return lat;
}

}  // namespace uavplan
