// The nonlinear programme the refinement solves (refine/refine.hpp), exposed so that its
// gradients can be tested against finite differences. Variables: (y_k, z_k[, x_k]) of the
// interior nodes k = 1..n-2. Objective: eq. 4. Inequalities c <= 0, in this order: per segment
// L_min - L_i, dz_i - tan(theta_2) h_i, -dz_i - tan(theta_dive) h_i; per interior node
// cos(theta_1) - cos(turn_k); per clearance point terrain(p) + clearance + delta_i - z(p), with
// m_i points per segment at t = j / m_i (fixed for one round) and delta_i = H (h_i / m_i)^2 / 8
// the curvature margin (docs/refinement.md §3); per (segment, no-fly cylinder) pair, the way the
// round's base passes it (docs/refinement.md §3): around it, r^2 - dist^2 <= 0 with dist the
// horizontal distance from the axis to the segment; over it, ceiling - z <= 0 at both ends;
// under it, z - floor <= 0 at both ends.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "uavplan/model/boundary.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

class RefineModel {
 public:
  // Slack kept from every constraint boundary so that the evaluator's own comparisons (atan2
  // for the climb angle, the turn angle, lengths) agree with the model's at an active
  // constraint.
  // SLSQP approaches the boundary from outside by about 1e-9; these slacks (far below any cost
  // difference that matters) put its last iterates inside.
  static constexpr double kRelSlack = 1e-7;
  static constexpr double kClearSlack = 1e-7;  // km, on top of the curvature margin
  // A point whose modelled constraints are all <= this is a candidate for verification.
  static constexpr double kAccept = 1e-7;
  static constexpr double kInf = std::numeric_limits<double>::infinity();

  // Clearance points whose margin at base exceeds screen_km are left out (inf: all kept); the
  // caller re-screens at the next iterate and verifies every accepted point in full.
  // angle_margin_deg (RefineOptions) is taken off every angle limit before the slacks.
  // curvature: H of the sample margin, Terrain::piece_curvature_bound. Sound for the analytic
  // terrain away from eq. 1's cone point; inside the cells only for a raster, whose kinks at
  // cell edges the final certified check decides (a failed round retries at a finer step).
  RefineModel(const Problem& problem, const Trajectory& base, bool move_x, double sample_step_km,
              double curvature, double screen_km = kInf, double angle_margin_deg = 0.0)
      : RefineModel(problem, base, move_x, sample_step_km,
                    std::vector<double>(base.size() > 1 ? base.size() - 1 : 0, curvature), kInf,
                    screen_km, angle_margin_deg) {}
  // The same with one H per segment, each valid while the segment's nodes stay within trust_km
  // (horizontally) of the base: bounds() then keeps every interior node there. kInf: no trust
  // region (every H must then hold over the whole map).
  RefineModel(const Problem& problem, const Trajectory& base, bool move_x, double sample_step_km,
              std::vector<double> segment_curvature, double trust_km, double screen_km,
              double angle_margin_deg)
      : problem_(problem),
        terrain_(problem.terrain()),
        base_(base),
        n_(static_cast<int>(base.size())),
        per_node_(move_x ? 3 : 2),
        move_x_(move_x),
        curvature_(std::move(segment_curvature)),
        trust_km_(trust_km) {
    const Constraints& c = problem.scenario().constraints;
    // A geo problem's legs keep the mission inset from L_min and from the no-fly cylinders too:
    // the rounding of an exported mission moves each end by far less (model/boundary.hpp).
    inset_ = problem.scenario().geo ? kMissionInsetKm : 0.0;
    min_len_ = c.min_segment_km * (1.0 + kRelSlack) + inset_;
    const double climb_deg = c.max_climb_deg - angle_margin_deg;
    const double dive_deg = c.dive_deg() - angle_margin_deg;
    tan_climb_ = climb_deg < 90.0 ? std::tan(deg_to_rad(climb_deg)) * (1.0 - kRelSlack) : kInf;
    tan_dive_ = dive_deg < 90.0 ? std::tan(deg_to_rad(dive_deg)) * (1.0 - kRelSlack) : kInf;
    cos_turn_ = std::cos(deg_to_rad(c.max_turn_deg - angle_margin_deg)) + kRelSlack;
    clearance_ = c.clearance_km + kClearSlack;
    w_ = problem.scenario().cost;
    for (int i = 0; i + 1 < n_; ++i) {
      const int m = sample_intervals(horizontal_distance(base[i], base[i + 1]), sample_step_km);
      m_.push_back(m);
      // The sampled rule's points (S and T not sampled), j = m left out: node i + 1 is j = 0 of
      // the next segment.
      const Vec3& a = base[i];
      const Vec3& b = base[i + 1];
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double delta = curvature_[i] * (dx * dx + dy * dy) / (8.0 * m * m);
      const SampleRange samples = clearance_samples(i == 0, i + 2 == n_, m);
      for (int j = samples.first; j <= std::min(samples.last, m - 1); ++j) {
        const double s = static_cast<double>(j) / m;
        const double need = terrain_.height_km(a.x + dx * s, a.y + dy * s) + clearance_ + delta;
        if (a.z + (b.z - a.z) * s - need < screen_km) points_.push_back({i, j});
      }
    }
    // How the base passes each cylinder decides the (smooth) constraint that keeps it there. A
    // base segment inside the disc yet neither wholly above nor below the band is left to the
    // verification, which every accepted point passes (the evaluator's exact cylinder test).
    const std::vector<NoFlyCylinder>& zones = problem.scenario().threats.no_fly_cylinders;
    for (int i = 0; i + 1 < n_; ++i) {
      for (const NoFlyCylinder& z : zones) {
        const Vec3& a = base[i];
        const Vec3& b = base[i + 1];
        Pass pass{i, z, Pass::Way::around};
        if (axis_distance2(a, b, z, nullptr, nullptr) >= z.radius_km * z.radius_km) {
          pass.way = Pass::Way::around;
        } else if (std::min(a.z, b.z) >= z.ceiling_km) {
          pass.way = Pass::Way::over;
        } else if (std::max(a.z, b.z) <= z.floor_km) {
          pass.way = Pass::Way::under;
        } else {
          continue;
        }
        passes_.push_back(pass);
        pass_rows_ += pass.way == Pass::Way::around ? 1 : 2;
      }
    }
    constraints_ = 3 * (n_ - 1) + (n_ - 2) + static_cast<int>(points_.size()) + pass_rows_;
  }

  int variables() const { return (n_ - 2) * per_node_; }
  int constraints() const { return constraints_; }

  void pack(const Trajectory& t, std::vector<double>& v) const {
    v.resize(variables());
    for (int k = 1; k + 1 < n_; ++k) {
      double* p = &v[(k - 1) * per_node_];
      p[0] = t[k].y;
      p[1] = t[k].z;
      if (move_x_) p[2] = t[k].x;
    }
  }
  Trajectory unpack(const double* v) const {
    Trajectory t = base_;
    for (int k = 1; k + 1 < n_; ++k) {
      const double* p = &v[(k - 1) * per_node_];
      t[k].y = p[0];
      t[k].z = p[1];
      if (move_x_) t[k].x = p[2];
    }
    return t;
  }
  void bounds(std::vector<double>& lo, std::vector<double>& hi) const {
    // The mission inset (model/boundary.hpp) inside the map's edges and below z_max, as the
    // lattice's nodes: a mission's rounding keeps every refined node inside too.
    Extent e = terrain_.extent();
    e.x_min_km += inset_, e.x_max_km -= inset_, e.y_min_km += inset_, e.y_max_km -= inset_;
    const double zmax = problem_.scenario().constraints.z_max_km - inset_;
    lo.assign(variables(), 0.0);
    hi.assign(variables(), 0.0);
    for (int k = 1; k + 1 < n_; ++k) {
      const int b = (k - 1) * per_node_;
      // With a trust region the bounds also keep each node within trust_km of the base, where
      // the segments' curvature bounds were taken.
      lo[b] = std::max(e.y_min_km, base_[k].y - trust_km_);
      hi[b] = std::min(e.y_max_km, base_[k].y + trust_km_);
      lo[b + 1] = 0.0, hi[b + 1] = zmax;
      if (move_x_) {
        lo[b + 2] = std::max(e.x_min_km, base_[k].x - trust_km_);
        hi[b + 2] = std::min(e.x_max_km, base_[k].x + trust_km_);
      }
    }
  }

  // Eq. 4 and its gradient.
  double objective(const Trajectory& t, double* grad) const {
    if (grad) std::fill(grad, grad + variables(), 0.0);
    double f = 0.0;
    for (int i = 0; i + 1 < n_; ++i) {
      f += segment_cost(t[i], t[i + 1], w_);
      if (!grad) continue;
      const Vec3 d = t[i + 1] - t[i];
      // d/dB (w1 |B - A|^2 + w2 (zA + zB) / 2) = 2 w1 (B - A) + (0, 0, w2 / 2); A: opposite sign.
      add(grad, i + 1, 2.0 * w_.w1 * d.x, 2.0 * w_.w1 * d.y, 2.0 * w_.w1 * d.z + 0.5 * w_.w2);
      add(grad, i, -2.0 * w_.w1 * d.x, -2.0 * w_.w1 * d.y, -2.0 * w_.w1 * d.z + 0.5 * w_.w2);
    }
    return f;
  }

  // Every constraint value (c <= 0 feasible) and, when grad is given, the dense Jacobian
  // grad[row * variables() + col]. Returns the largest value.
  double constraints(const Trajectory& t, double* c, double* grad) const {
    const int nv = variables();
    if (grad) std::fill(grad, grad + static_cast<std::size_t>(nv) * constraints_, 0.0);
    int row = 0;
    double worst = -kInf;
    auto put = [&](double v) {
      c[row] = v;
      worst = std::max(worst, v);
    };
    auto g = [&](int r) { return grad ? grad + static_cast<std::size_t>(r) * nv : nullptr; };
    for (int i = 0; i + 1 < n_; ++i) {
      const Vec3& a = t[i];
      const Vec3& b = t[i + 1];
      const Vec3 d = b - a;
      const double len = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
      const double h = std::hypot(d.x, d.y);
      // L_min - L <= 0; dL/dB = d / L.
      put(min_len_ - len);
      if (grad && len > 0.0) {
        add(g(row), i + 1, -d.x / len, -d.y / len, -d.z / len);
        add(g(row), i, d.x / len, d.y / len, d.z / len);
      }
      ++row;
      // dz - tan(theta_2) h <= 0 and -dz - tan(theta_dive) h <= 0; dh/dB_xy = d_xy / h.
      for (int sign = 1; sign >= -1; sign -= 2) {
        const double tan_max = sign > 0 ? tan_climb_ : tan_dive_;
        put(sign * d.z - (std::isfinite(tan_max) ? tan_max * h : 0.0));
        if (grad && h > 0.0 && std::isfinite(tan_max)) {
          const double kx = tan_max * d.x / h, ky = tan_max * d.y / h;
          add(g(row), i + 1, -kx, -ky, sign);
          add(g(row), i, kx, ky, -sign);
        }
        ++row;
      }
    }
    for (int k = 1; k + 1 < n_; ++k) {
      // cos(theta_1) - u.v / (|u| |v|) <= 0 with u, v the horizontal legs into and out of k;
      // equivalent to turn <= theta_1 since the turn angle lies in [0, pi].
      const double ux = t[k].x - t[k - 1].x, uy = t[k].y - t[k - 1].y;
      const double vx = t[k + 1].x - t[k].x, vy = t[k + 1].y - t[k].y;
      const double nu = std::hypot(ux, uy), nvv = std::hypot(vx, vy);
      if (nu == 0.0 || nvv == 0.0) {
        put(1.0);  // undefined turn: keep infeasible
        ++row;
        continue;
      }
      const double cs = (ux * vx + uy * vy) / (nu * nvv);
      put(cos_turn_ - cs);
      if (grad) {
        // d cos / du = v / (|u||v|) - cos u / |u|^2, d cos / dv = u / (|u||v|) - cos v / |v|^2.
        const double dux = vx / (nu * nvv) - cs * ux / (nu * nu);
        const double duy = vy / (nu * nvv) - cs * uy / (nu * nu);
        const double dvx = ux / (nu * nvv) - cs * vx / (nvv * nvv);
        const double dvy = uy / (nu * nvv) - cs * vy / (nvv * nvv);
        // u = P_k - P_{k-1}, v = P_{k+1} - P_k; the constraint is -cos.
        add(g(row), k - 1, dux, duy, 0.0);
        add(g(row), k, -dux + dvx, -duy + dvy, 0.0);
        add(g(row), k + 1, -dvx, -dvy, 0.0);
      }
      ++row;
    }
    for (const auto& [i, j] : points_) {
      const Vec3& a = t[i];
      const Vec3& b = t[i + 1];
      const int m = m_[i];
      const double s = static_cast<double>(j) / m;
      const double x = a.x + (b.x - a.x) * s, y = a.y + (b.y - a.y) * s;
      const double z = a.z + (b.z - a.z) * s;
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double h2 = dx * dx + dy * dy;
      // delta = H (h / m)^2 / 8: the curvature margin for points h / m apart.
      const double delta = curvature_[i] * h2 / (8.0 * m * m);
      put(terrain_.height_km(x, y) + clearance_ + delta - z);
      if (grad) {
        const Gradient gr = terrain_.gradient(x, y).value_or(Gradient{});
        const double gx = gr.dz_dx, gy = gr.dz_dy;
        const double kd = curvature_[i] / (4.0 * m * m);  // d delta / d(B - A)_xy = kd (B - A)_xy
        add(g(row), i, (1.0 - s) * gx - kd * dx, (1.0 - s) * gy - kd * dy, -(1.0 - s));
        add(g(row), i + 1, s * gx + kd * dx, s * gy + kd * dy, -s);
      }
      ++row;
    }
    for (const Pass& pass : passes_) {
      const Vec3& a = t[pass.segment];
      const Vec3& b = t[pass.segment + 1];
      const NoFlyCylinder& z = pass.zone;
      if (pass.way == Pass::Way::around) {
        // r^2 (1 + slack) - dist^2 <= 0; dist^2 is C^1 in A and B (docs/refinement.md §3).
        double ga[2], gb[2];
        const double d2 = axis_distance2(a, b, z, ga, gb);
        const double r = z.radius_km + inset_;
        put(r * r * (1.0 + kRelSlack) - d2);
        add(g(row), pass.segment, -ga[0], -ga[1], 0.0);
        add(g(row), pass.segment + 1, -gb[0], -gb[1], 0.0);
        ++row;
        continue;
      }
      // Over: ceiling - z <= 0 at both ends (z is linear along the segment); under: z - floor.
      const bool over = pass.way == Pass::Way::over;
      for (int end = 0; end < 2; ++end) {
        const double zk = end == 0 ? a.z : b.z;
        put(over ? z.ceiling_km + kClearSlack + inset_ - zk
                 : zk - (z.floor_km - kClearSlack - inset_));
        add(g(row), pass.segment + end, 0.0, 0.0, over ? -1.0 : 1.0);
        ++row;
      }
    }
    return worst;
  }

 private:
  // How the round's base passes one no-fly cylinder with one segment.
  struct Pass {
    enum class Way { around, over, under };
    int segment;
    NoFlyCylinder zone;
    Way way;
  };

  // Squared horizontal distance from the cylinder's axis to segment A-B, and (when ga, gb are
  // given) its gradient in A's and B's (x, y). With t* the clamped projection parameter and
  // P = A + t* (B - A): d^2 = |C - P|^2, and by the envelope theorem d(d^2)/dA = -2 (C - P)
  // (1 - t*), d(d^2)/dB = -2 (C - P) t* (t* constant where clamped).
  static double axis_distance2(const Vec3& a, const Vec3& b, const NoFlyCylinder& z, double* ga,
                               double* gb) {
    const double ux = b.x - a.x, uy = b.y - a.y;
    const double len2 = ux * ux + uy * uy;
    double s = len2 > 0.0 ? ((z.x_km - a.x) * ux + (z.y_km - a.y) * uy) / len2 : 0.0;
    s = std::clamp(s, 0.0, 1.0);
    const double ex = z.x_km - (a.x + s * ux), ey = z.y_km - (a.y + s * uy);
    if (ga) {
      ga[0] = -2.0 * ex * (1.0 - s);
      ga[1] = -2.0 * ey * (1.0 - s);
      gb[0] = -2.0 * ex * s;
      gb[1] = -2.0 * ey * s;
    }
    return ex * ex + ey * ey;
  }

  // Adds (gx, gy, gz) for node k's variables; fixed nodes (S, T) have none.
  void add(double* grad, int k, double gx, double gy, double gz) const {
    if (!grad || k <= 0 || k >= n_ - 1) return;
    double* p = grad + (k - 1) * per_node_;
    p[0] += gy;
    p[1] += gz;
    if (move_x_) p[2] += gx;
  }

  const Problem& problem_;
  const Terrain& terrain_;
  double inset_ = 0.0;  // kMissionInsetKm for a geo problem, else 0
  Trajectory base_;
  int n_;
  int per_node_;
  bool move_x_;
  std::vector<double> curvature_;  // per segment
  double trust_km_;
  double min_len_ = 0.0, tan_climb_ = 0.0, tan_dive_ = 0.0, cos_turn_ = 0.0, clearance_ = 0.0;
  CostWeights w_;
  std::vector<int> m_;
  std::vector<std::pair<int, int>> points_;
  std::vector<Pass> passes_;
  int pass_rows_ = 0;
  int constraints_ = 0;
};

}  // namespace uavplan
