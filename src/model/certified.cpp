// Certified clearance along a segment, branch by branch. The margin is
// g(t) = za + (zb - za) t - clearance - z(a + (b - a) t), t in [0, 1]; with eq. 3,
// z = max(z1, z2), so g = min(g1, g2) and g >= 0 iff each branch's g_j >= 0: every branch is
// certified on its own and the results are combined. A raster branch is exact (piecewise
// quadratic per cell); a smooth branch goes through a best-first branch and bound whose piece
// bound is the better of a curvature bound (|g''| <= H D^2) and a Lipschitz bound
// (|g'| <= L D + |dz|); docs/refinement.md derives both.
#include "uavplan/model/certified.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

#include "uavplan/core/error.hpp"
#include "uavplan/terrain/raster_terrain.hpp"
#include "uavplan/terrain/sine_terrain.hpp"
#include "uavplan/terrain/threats.hpp"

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

double sine_curvature(const SineTerrainParams& p, double r_min) {
  // docs/refinement.md §2: |A'' ux^2 + C'' uy^2| <= max(1 + |b|, |e| + |g|) and the Hessian of
  // B(r) has eigenvalues B'' and B'/r with |B''| <= |c| d^2 + |f|^3, |B'/r| <= |c| d^2 + f^2/r.
  const double ac = std::max(1.0 + std::abs(p.b), std::abs(p.e) + std::abs(p.g));
  const double f2 = p.f * p.f;
  const double radial =
      f2 == 0.0 ? 0.0 : (r_min > 0.0 ? std::max(std::abs(p.f) * f2, f2 / r_min) : kInf);
  return ac + std::abs(p.c) * p.d * p.d + radial;
}

double peaks_curvature(const Threats& threats) {
  // One term h exp(-q): D^2 = h e^{-rho^2} (q'^2 - 2 kappa^2), 0 <= q'^2 <= 4 rho^2 kappa^2, so
  // |D^2| <= |h| kappa^2 max_rho e^{-rho^2} max(2, 4 rho^2 - 2) = 2 |h| / min(x1, y1)^2.
  double h = 0.0;
  for (const GaussianPeak& p : threats.gaussian_peaks) {
    const double m = std::min(p.x1_km, p.y1_km);
    h += 2.0 * std::abs(p.h_km) / (m * m);
  }
  return h;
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

SegmentCertificate certify_raster(const RasterTerrain& r, const Line& line) {
  // In cell (c, r) with local coordinates tx = fx - c, ty = fy - r, both linear in t along the
  // line, z = z00 + A tx + B ty + E tx ty (A = z10 - z00, B = z01 - z00, E = z00 - z10 - z01 +
  // z11): a quadratic in t between consecutive cell-edge crossings. Its minimum on a piece is at
  // an end or at the vertex, where g'(t) = 0.
  SegmentCertificate out;
  const double cx = r.cell_x_km(), cy = r.cell_y_km();
  const double fx0 = (line.ax - r.x0_km()) / cx, fy0 = (line.ay - r.y0_km()) / cy;
  const double kx = (line.bx - line.ax) / cx, ky = (line.by - line.ay) / cy;
  const double dz = line.bz - line.az;
  const int cols = r.cols(), rows = r.rows();
  std::vector<double> ts = {0.0, 1.0};
  auto crossings = [&](double f0, double k, int n) {
    if (k == 0.0) return;
    const double f1 = f0 + k;
    const int lo = std::max(0, static_cast<int>(std::ceil(std::min(f0, f1))));
    const int hi = std::min(n - 1, static_cast<int>(std::floor(std::max(f0, f1))));
    for (int i = lo; i <= hi; ++i) {
      const double t = (i - f0) / k;
      if (t > 0.0 && t < 1.0) ts.push_back(t);
    }
  };
  crossings(fx0, kx, cols);
  crossings(fy0, ky, rows);
  std::sort(ts.begin(), ts.end());
  ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
  auto g = [&](double t) {
    ++out.evaluations;
    return line.z(t) - line.clearance - r.height_km(line.x(t), line.y(t));
  };
  auto consider = [&](double t, double v) { keep_lowest(out, t, v); };
  consider(ts[0], g(ts[0]));
  for (std::size_t i = 0; i + 1 < ts.size(); ++i) {
    const double t0 = ts[i], t1 = ts[i + 1];
    const double g1 = g(t1);
    consider(t1, g1);
    const double tm = 0.5 * (t0 + t1);
    // The cell height_km uses on this piece's interior (clamped at the grid's border, where the
    // surface is constant across the border).
    const double fxm = fx0 + kx * tm, fym = fy0 + ky * tm;
    const int c = std::clamp(static_cast<int>(std::floor(fxm)), 0, cols - 2);
    const int rr = std::clamp(static_cast<int>(std::floor(fym)), 0, rows - 2);
    const bool x_in = fxm >= 0.0 && fxm <= cols - 1;
    const bool y_in = fym >= 0.0 && fym <= rows - 1;
    const double px = x_in ? fx0 - c : std::clamp(fxm, 0.0, cols - 1.0) - c;
    const double py = y_in ? fy0 - rr : std::clamp(fym, 0.0, rows - 1.0) - rr;
    const double ex = x_in ? kx : 0.0, ey = y_in ? ky : 0.0;
    const double z00 = r.value(c, rr), z10 = r.value(c + 1, rr);
    const double z01 = r.value(c, rr + 1), z11 = r.value(c + 1, rr + 1);
    const double a = z10 - z00, b = z01 - z00, e = z00 - z10 - z01 + z11;
    // tx = px + ex t, ty = py + ey t; g'' = -2 E ex ey; vertex where g' = 0.
    const double curv = -2.0 * e * ex * ey;
    if (curv > 0.0) {
      const double slope0 = dz - (a * ex + b * ey + e * (ex * py + ey * px));
      const double tv = slope0 / (2.0 * e * ex * ey);
      if (tv > t0 && tv < t1) consider(tv, g(tv));
    }
  }
  out.lower_km = out.upper_km - kRounding;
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
  if (const auto* threat = dynamic_cast<const ThreatTerrain*>(&terrain)) {
    const SegmentCertificate base = certify_terrain(threat->base(), line, opt);
    if (threat->threats().empty()) return base;
    SmoothBranch peaks;
    peaks.height = [threat](double x, double y) { return threat->peaks_height_km(x, y); };
    const double h = peaks_curvature(threat->threats());
    peaks.curvature = [h](double, double, double, double) { return h; };
    double lip = 0.0;
    for (const GaussianPeak& p : threat->threats().gaussian_peaks) lip += p.slope_bound();
    peaks.lipschitz = lip;
    return combine(base, certify_smooth(peaks, line, opt));
  }
  if (const auto* raster = dynamic_cast<const RasterTerrain*>(&terrain)) {
    return certify_raster(*raster, line);
  }
  SmoothBranch br;
  br.height = [&terrain](double x, double y) { return terrain.height_km(x, y); };
  br.lipschitz = terrain.slope_bound();
  if (const auto* sine = dynamic_cast<const SineTerrain*>(&terrain)) {
    const SineTerrainParams p = sine->params();
    br.curvature = [p](double x0, double y0, double x1, double y1) {
      return sine_curvature(p, origin_distance(x0, y0, x1, y1));
    };
  } else {
    br.curvature = [](double, double, double, double) { return kInf; };
  }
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
                                         double clearance_km, const CertifyOptions& options) {
  TrajectoryCertificate out;
  bool undecided = false, violated = false;
  for (std::size_t i = 0; i + 1 < nodes.size(); ++i) {
    const SegmentCertificate s =
        certify_segment(terrain, nodes[i], nodes[i + 1], clearance_km, options);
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

double peaks_curvature_bound(const Threats& threats) { return peaks_curvature(threats); }

double line_curvature_bound(const Terrain& terrain, double r_min_km) {
  if (const auto* threat = dynamic_cast<const ThreatTerrain*>(&terrain)) {
    return std::max(line_curvature_bound(threat->base(), r_min_km),
                    peaks_curvature(threat->threats()));
  }
  if (const auto* sine = dynamic_cast<const SineTerrain*>(&terrain)) {
    return sine_curvature(sine->params(), r_min_km);
  }
  return kInf;
}

}  // namespace uavplan
