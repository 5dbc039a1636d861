// The nonlinear programme the refinement solves (refine/refine.hpp), exposed so that its
// gradients can be tested against finite differences. Variables: (y_k, z_k[, x_k]) of the
// interior nodes k = 1..n-2. Objective: eq. 4. Inequalities c <= 0, in this order: per segment
// L_min - L_i, dz_i - tan(theta_2) h_i, -dz_i - tan(theta_2) h_i; per interior node
// cos(theta_1) - cos(turn_k); per clearance point terrain(p) + clearance + delta_i - z(p), with
// m_i points per segment at t = j / m_i (fixed for one round) and delta_i = H (h_i / m_i)^2 / 8
// the curvature margin (docs/refinement.md §3).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"

namespace uavplan {

// Curvature H used for the sample margin. Analytic terrain: the bound of certified.hpp (sound
// away from eq. 1's cone point at the origin). Raster: the largest |E| / (cx cy) of a bilinear
// cell, which bounds the curvature inside cells but not at their edges; there the final
// certified check decides and a failed round retries at a finer sample step.
double margin_curvature(const Terrain& terrain, double r_min);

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
  RefineModel(const Problem& problem, const Trajectory& base, bool move_x, double sample_step_km,
              double curvature, double screen_km = kInf)
      : problem_(problem),
        terrain_(problem.terrain()),
        base_(base),
        n_(static_cast<int>(base.size())),
        per_node_(move_x ? 3 : 2),
        move_x_(move_x),
        curvature_(curvature) {
    const Constraints& c = problem.scenario().constraints;
    min_len_ = c.min_segment_km * (1.0 + kRelSlack);
    tan_climb_ =
        c.max_climb_deg < 90.0 ? std::tan(deg_to_rad(c.max_climb_deg)) * (1.0 - kRelSlack) : kInf;
    cos_turn_ = std::cos(deg_to_rad(c.max_turn_deg)) + kRelSlack;
    clearance_ = c.clearance_km + kClearSlack;
    w_ = problem.scenario().cost;
    for (int i = 0; i + 1 < n_; ++i) {
      const int m = sample_intervals(horizontal_distance(base[i], base[i + 1]), sample_step_km);
      m_.push_back(m);
      // j = 0 is node i (skipped for S, which is fixed); node i + 1 is j = 0 of the next
      // segment, and T is fixed.
      const Vec3& a = base[i];
      const Vec3& b = base[i + 1];
      const double dx = b.x - a.x, dy = b.y - a.y;
      const double delta = curvature_ * (dx * dx + dy * dy) / (8.0 * m * m);
      for (int j = i == 0 ? 1 : 0; j < m; ++j) {
        const double s = static_cast<double>(j) / m;
        const double need = terrain_.height_km(a.x + dx * s, a.y + dy * s) + clearance_ + delta;
        if (a.z + (b.z - a.z) * s - need < screen_km) points_.push_back({i, j});
      }
    }
    constraints_ = 3 * (n_ - 1) + (n_ - 2) + static_cast<int>(points_.size());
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
    const Extent e = terrain_.extent();
    const double zmax = problem_.scenario().constraints.z_max_km;
    lo.assign(variables(), 0.0);
    hi.assign(variables(), 0.0);
    for (int k = 1; k + 1 < n_; ++k) {
      const int b = (k - 1) * per_node_;
      lo[b] = e.y_min_km, hi[b] = e.y_max_km;
      lo[b + 1] = 0.0, hi[b + 1] = zmax;
      if (move_x_) lo[b + 2] = e.x_min_km, hi[b + 2] = e.x_max_km;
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
      // +-dz - tan(theta_2) h <= 0; dh/dB_xy = d_xy / h.
      for (int sign = 1; sign >= -1; sign -= 2) {
        put(sign * d.z - (std::isfinite(tan_climb_) ? tan_climb_ * h : 0.0));
        if (grad && h > 0.0 && std::isfinite(tan_climb_)) {
          const double kx = tan_climb_ * d.x / h, ky = tan_climb_ * d.y / h;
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
      const double delta = curvature_ * h2 / (8.0 * m * m);
      put(terrain_.height_km(x, y) + clearance_ + delta - z);
      if (grad) {
        double gx = 0.0, gy = 0.0;
        terrain_.gradient(x, y, gx, gy);
        const double kd = curvature_ / (4.0 * m * m);  // d delta / d(B - A)_xy = kd (B - A)_xy
        add(g(row), i, (1.0 - s) * gx - kd * dx, (1.0 - s) * gy - kd * dy, -(1.0 - s));
        add(g(row), i + 1, s * gx + kd * dx, s * gy + kd * dy, -s);
      }
      ++row;
    }
    return worst;
  }

 private:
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
  Trajectory base_;
  int n_;
  int per_node_;
  bool move_x_;
  double curvature_;
  double min_len_ = 0.0, tan_climb_ = 0.0, cos_turn_ = 0.0, clearance_ = 0.0;
  CostWeights w_;
  std::vector<int> m_;
  std::vector<std::pair<int, int>> points_;
  int constraints_ = 0;
};

}  // namespace uavplan
