// Certified clearance along a segment, branch by branch. The margin is
// g(t) = za + (zb - za) t - clearance - z(a + (b - a) t), t in [0, 1]; with eq. 3,
// z = max(z1, z2), so g = min(g1, g2) and g >= 0 iff each branch's g_j >= 0: every branch is
// certified on its own and the results are combined (Terrain::max_of). A branch that finds its
// minimum exactly (Terrain::exact_min_margin: a bilinear raster, piecewise quadratic per cell) is
// taken as it is; any other goes through a best-first branch and bound whose piece bound is the
// better of a curvature bound (|g''| <= H D^2, Terrain::curvature_bound) and a Lipschitz bound
// (|g'| <= L D + |dz|, Terrain::slope_bound); docs/refinement.md derives both.
#include "uavplan/model/certified.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

#include "uavplan/core/error.hpp"

namespace uavplan {

const char* to_string(CertifiedVerdict verdict) {
  switch (verdict) {
    case CertifiedVerdict::clear:
      return "clear";
    case CertifiedVerdict::violated:
      return "violated";
    case CertifiedVerdict::undecided:
      return "undecided";
  }
  return "?";
}

void CertifyOptions::validate() const {
  if (!(tolerance_km > 0.0) || !std::isfinite(tolerance_km)) {
    throw InputError("certify.tolerance_km", format_number(tolerance_km), "must be > 0 and finite");
  }
  if (max_evaluations < 3) {
    throw InputError("certify.max_evaluations", std::to_string(max_evaluations), "must be >= 3");
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Absolute allowance for the rounding of one terrain evaluation and of the margin (heights of a
// few km carry errors near 1e-15 km); every certified lower bound is lowered by it.
constexpr double kRounding = 1e-12;

// Distance from the origin to the horizontal segment p0 -> p1 (eq. 1's r along the piece).
double origin_distance(double x0, double y0, double x1, double y1) {
  const double dx = x1 - x0, dy = y1 - y0;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0.0 ? -(x0 * dx + y0 * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(x0 + t * dx, y0 + t * dy);
}

struct Line {
  double ax, ay, az, bx, by, bz, clearance;
  double horizontal() const { return std::hypot(bx - ax, by - ay); }
  double x(double t) const { return ax + (bx - ax) * t; }
  double y(double t) const { return ay + (by - ay) * t; }
  double z(double t) const { return az + (bz - az) * t; }
};

// One smooth branch: its height, a curvature bound over a horizontal piece (+inf if none) and a
// Lipschitz constant (+inf if none).
struct SmoothBranch {
  std::function<double(double, double)> height;
  std::function<double(double, double, double, double)> curvature;
  double lipschitz = kInf;
};

struct Piece {
  double t0, t1, g0, g1, lower;
  bool operator<(const Piece& o) const { return lower > o.lower; }  // min-heap on lower
};

// A margin attained at parameter t: the certificate keeps the lowest seen as its upper bound.
void keep_lowest(SegmentCertificate& out, double t, double v) {
  if (v < out.upper_km) {
    out.upper_km = v;
    out.t_min = t;
  }
}

SegmentCertificate certify_smooth(const SmoothBranch& br, const Line& line,
                                  const CertifyOptions& opt) {
  SegmentCertificate out;
  const double d = line.horizontal();
  const double dz = std::abs(line.bz - line.az);
  auto g = [&](double t) {
    ++out.evaluations;
    return line.z(t) - line.clearance - br.height(line.x(t), line.y(t));
  };
  auto consider = [&](double t, double v) { keep_lowest(out, t, v); };
  // Lower bound of g on [t0, t1] from its end values.
  const double lip_t = br.lipschitz * (1.0 + 1e-9) * d + dz;  // |dg/dt|
  auto bound = [&](double t0, double t1, double g0, double g1) {
    const double w = t1 - t0;
    double lower = -kInf;
    if (std::isfinite(lip_t)) lower = 0.5 * (g0 + g1 - lip_t * w);
    const double h = br.curvature(line.x(t0), line.y(t0), line.x(t1), line.y(t1));
    if (std::isfinite(h)) {
      // g >= l(s) - K s (w - s) / 2 with l the chord and K = H D^2 the bound on |g''| in t:
      // a convex quadratic in s whose minimum on [0, w] is taken exactly.
      const double k = h * (1.0 + 1e-9) * d * d;
      double s = k > 0.0 ? 0.5 * w - (g1 - g0) / (k * w) : (g1 < g0 ? w : 0.0);
      s = std::clamp(s, 0.0, w);
      const double q = g0 + (g1 - g0) * (s / w) - 0.5 * k * s * (w - s);
      lower = std::max(lower, q);
    }
    return lower - kRounding;
  };
  const double g0 = g(0.0), g1 = g(1.0);
  consider(0.0, g0);
  consider(1.0, g1);
  std::priority_queue<Piece> heap;
  heap.push({0.0, 1.0, g0, g1, bound(0.0, 1.0, g0, g1)});
  double lower = out.upper_km;
  while (!heap.empty()) {
    const Piece p = heap.top();
    const bool settled_sign = out.upper_km < 0.0 || p.lower >= 0.0;
    const bool tight = p.lower >= out.upper_km - opt.tolerance_km;
    // Done when the minimum is known to the tolerance and its sign is settled (a minimum within
    // the tolerance of 0 keeps splitting until the budget), or earlier when only the sign is
    // wanted.
    if ((opt.verdict_only && settled_sign) || (tight && settled_sign) ||
        out.evaluations >= opt.max_evaluations || p.t1 - p.t0 < 1e-15) {
      lower = std::min(lower, p.lower);
      break;
    }
    heap.pop();
    const double tm = 0.5 * (p.t0 + p.t1);
    const double gm = g(tm);
    consider(tm, gm);
    heap.push({p.t0, tm, p.g0, gm, bound(p.t0, tm, p.g0, gm)});
    heap.push({tm, p.t1, gm, p.g1, bound(tm, p.t1, gm, p.g1)});
  }
  out.lower_km = std::min(lower, out.upper_km);
  return out;
}

SegmentCertificate combine(const SegmentCertificate& p, const SegmentCertificate& q) {
  SegmentCertificate out = p.upper_km <= q.upper_km ? p : q;
  out.lower_km = std::min(p.lower_km, q.lower_km);
  out.evaluations = p.evaluations + q.evaluations;
  return out;
}

SegmentCertificate certify_terrain(const Terrain& terrain, const Line& line,
                                   const CertifyOptions& opt) {
  // Eq. 3: g >= 0 iff each branch's g_j >= 0, so each branch is certified on its own.
  const Terrain::MaxOf branches = terrain.max_of();
  if (branches.base != nullptr) {
    const SegmentCertificate base = certify_terrain(*branches.base, line, opt);
    if (branches.overlay == nullptr) return base;
    return combine(base, certify_terrain(*branches.overlay, line, opt));
  }
  if (const std::optional<SegmentMinimum> exact = terrain.exact_min_margin(
          {line.ax, line.ay, line.az}, {line.bx, line.by, line.bz}, line.clearance)) {
    SegmentCertificate out;
    out.upper_km = exact->margin_km;
    out.t_min = exact->t;
    out.evaluations = exact->evaluations;
    out.lower_km = out.upper_km - kRounding;
    return out;
  }
  SmoothBranch br;
  br.height = [&terrain](double x, double y) { return terrain.height_km(x, y); };
  br.lipschitz = terrain.slope_bound();
  // The curvature over a piece: the terrain's bound at the piece's closest approach to the
  // origin (eq. 1's cone point; a terrain without one returns the same bound everywhere).
  br.curvature = [&terrain](double x0, double y0, double x1, double y1) {
    return terrain.curvature_bound(origin_distance(x0, y0, x1, y1));
  };
  if (!std::isfinite(br.lipschitz)) {
    // No bound at all: only the attained points are known.
    SegmentCertificate out;
    const double g0 = line.az - line.clearance - terrain.height_km(line.ax, line.ay);
    const double g1 = line.bz - line.clearance - terrain.height_km(line.bx, line.by);
    out.upper_km = std::min(g0, g1);
    out.t_min = g0 <= g1 ? 0.0 : 1.0;
    out.lower_km = -kInf;
    out.evaluations = 2;
    return out;
  }
  return certify_smooth(br, line, opt);
}

CertifiedVerdict verdict_of(double lower, double upper) {
  if (upper < 0.0) return CertifiedVerdict::violated;
  if (lower >= 0.0) return CertifiedVerdict::clear;
  return CertifiedVerdict::undecided;
}

}  // namespace

SegmentCertificate certify_segment(const Terrain& terrain, const Vec3& a, const Vec3& b,
                                   double clearance_km, const CertifyOptions& options) {
  const Line line{a.x, a.y, a.z, b.x, b.y, b.z, clearance_km};
  SegmentCertificate out = certify_terrain(terrain, line, options);
  out.verdict = verdict_of(out.lower_km, out.upper_km);
  return out;
}

TrajectoryCertificate certify_trajectory(const Terrain& terrain, const Trajectory& nodes,
                                         double clearance_km, const CertifyOptions& options,
                                         const FlightModel* flight) {
  TrajectoryCertificate out;
  bool undecided = false, violated = false;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    Vec3 a, b;
    leg_for_clearance(flight, nodes[i], nodes[i + 1], a, b);
    const SegmentCertificate s = certify_segment(terrain, a, b, clearance_km, options);
    out.lower_km = std::min(out.lower_km, s.lower_km);
    if (s.upper_km < out.upper_km) {
      out.upper_km = s.upper_km;
      out.worst_segment = static_cast<int>(i);
      out.worst_t = s.t_min;
    }
    out.evaluations += s.evaluations;
    violated = violated || s.verdict == CertifiedVerdict::violated;
    undecided = undecided || s.verdict == CertifiedVerdict::undecided;
    out.segments.push_back(s);
  }
  out.verdict = violated    ? CertifiedVerdict::violated
                : undecided ? CertifiedVerdict::undecided
                            : CertifiedVerdict::clear;
  return out;
}

SegmentCertificate ceiling_certificate(const Terrain& negated_floor, const Vec3& a, const Vec3& b,
                                       double max_agl_km, bool verdict_only) {
  CertifyOptions options;
  options.verdict_only = verdict_only;
  const Vec3 ma{a.x, a.y, -a.z}, mb{b.x, b.y, -b.z};
  return certify_segment(negated_floor, ma, mb, -(max_agl_km + kClearanceRoundingKm), options);
}

bool below_ceiling(const Terrain& negated_floor, const Vec3& a, const Vec3& b, double max_agl_km) {
  return ceiling_certificate(negated_floor, a, b, max_agl_km, true).verdict ==
         CertifiedVerdict::clear;
}

}  // namespace uavplan
