// The segment GA (paper section IV.A.2 and Algorithm 1 lines 27-43) on the lattice tables.
// Generational loop: the `elites` best individuals are copied unchanged (Theorem 1: the best is
// never lost), every other slot is a child of two tournament winners, recombined with
// probability p_c at a plane where the parents' nodes join by a feasible edge and both turns at
// the junction hold, then mutated with probability p_m by moving one interior node to another
// node that its two neighbours can still reach feasibly. Each child is produced and scored from
// its own random stream, so the children of a generation are made in parallel.
#include "planners/detail/segment_ga.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/random.hpp"

namespace uavplan::detail {

namespace {

constexpr double kInf = Lattice::kInfinity;
constexpr long kParallelWork = 16384;  // individuals x nodes per generation

// Scratch list of candidate decisions, one per thread (the operators run inside OpenMP regions),
// sized to the lattice's (2 l_y + 1)(2 l_z + 1) decisions, so no lattice is too fine for them.
int* candidate_buffer(int decisions) {
  thread_local std::vector<int> buffer;
  if (buffer.size() < static_cast<std::size_t>(decisions)) buffer.resize(decisions);
  return buffer.data();
}

// Turn at node u of plane k between rows prev_row and next_row; planes 0 and n-1 have none.
bool turn_fine(const Lattice& lat, int k, int u, int prev_row, int next_row) {
  if (k == 0 || k == lat.planes() - 1) return true;
  return lat.turn_ok(k, u, prev_row, next_row);
}

struct Fitness {
  int violations = 0;
  double cost = kInf;
};

bool better(const Fitness& a, const Fitness& b) {
  return a.violations != b.violations ? a.violations < b.violations : a.cost < b.cost;
}

class SegmentGa {
 public:
  SegmentGa(const Lattice& lat, const Segment& seg, const ReachMask& mask,
            const std::uint8_t* end_ok, const GaParams& params)
      : lat_(lat),
        seg_(seg),
        mask_(mask),
        end_ok_(end_ok),
        p_(params),
        len_(seg.k1 - seg.k0 + 1),
        ly_(lat.l_y()),
        dy_(2 * lat.l_y() + 1) {
    src_prev_row_ = lat.row(seg.k0, seg.u0) - (seg.a0 - ly_);
  }

  // Arrival offset index at the target of a path.
  int arrival(const int* path) const {
    const int k = seg_.k1;
    return lat_.row(k, path[len_ - 1]) - lat_.row(k - 1, path[len_ - 2]) + ly_;
  }

  // Table lookups only: edges, turns (including the one at the source, given a0) and the
  // arrival offset's continuation; each failure counts one violation.
  Fitness evaluate(const int* path) const {
    Fitness f;
    double cost = 0.0;
    bool broken = false;
    for (int i = 0; i + 1 < len_; ++i) {
      const int k = seg_.k0 + i;
      const int d = decision_between(lat_, k, path[i], path[i + 1]);
      const double c = d < 0 ? kInf : lat_.edge_cost(k, path[i], d);
      if (c == kInf) {
        ++f.violations;
        broken = true;
      } else {
        cost += c;
      }
      const int prev_row = i == 0 ? src_prev_row_ : lat_.row(k - 1, path[i - 1]);
      if (!turn_fine(lat_, k, path[i], prev_row, lat_.row(k + 1, path[i + 1]))) ++f.violations;
    }
    if (end_ok_ != nullptr && !end_ok_[path[len_ - 1] * dy_ + arrival(path)]) ++f.violations;
    f.cost = broken || f.violations > 0 ? kInf : cost;
    return f;
  }

  // Random forward walk restricted to states that still reach the target (the mask).
  bool random_walk(Rng& rng, int* path) const {
    path[0] = seg_.u0;
    int a = seg_.a0;
    int* cand = candidate_buffer(lat_.decisions());
    for (int i = 0; i + 1 < len_; ++i) {
      const int k = seg_.k0 + i;
      const int u = path[i];
      const int row = lat_.row(k, u);
      const int prev_row = i == 0 ? src_prev_row_ : row - (a - ly_);
      int count = 0;
      for (int d = 0; d < lat_.decisions(); ++d) {
        if (lat_.edge_cost(k, u, d) == kInf) continue;
        const int di = lat_.decision_di(d);
        if (!turn_fine(lat_, k, u, prev_row, row + di)) continue;
        if (!mask_.test(k + 1, lat_.edge_target(k, u, d), di + ly_, seg_.target)) continue;
        cand[count++] = d;
      }
      if (count == 0) return false;
      const int d = cand[rng.below(static_cast<std::uint32_t>(count))];
      path[i + 1] = lat_.edge_target(k, u, d);
      a = lat_.decision_di(d) + ly_;
    }
    return true;
  }

  int tournament(Rng& rng, const std::vector<Fitness>& fit) const {
    int best = static_cast<int>(rng.below(static_cast<std::uint32_t>(fit.size())));
    for (int t = 1; t < p_.operators.tournament_size; ++t) {
      const int c = static_cast<int>(rng.below(static_cast<std::uint32_t>(fit.size())));
      if (better(fit[c], fit[best]) || (!better(fit[best], fit[c]) && c < best)) best = c;
    }
    return best;
  }

  // One-point crossover: child = a[0..i] + b[i+1..], at a uniformly chosen plane i where the
  // junction edge a[i] -> b[i+1] is feasible and the turns at both junction nodes hold.
  void crossover(Rng& rng, const int* a, const int* b, int* child) const {
    int cuts[256];
    int count = 0;
    for (int i = 1; i + 2 < len_; ++i) {
      const int k = seg_.k0 + i;
      const int d = decision_between(lat_, k, a[i], b[i + 1]);
      if (d < 0 || lat_.edge_cost(k, a[i], d) == kInf) continue;
      if (!turn_fine(lat_, k, a[i], lat_.row(k - 1, a[i - 1]), lat_.row(k + 1, b[i + 1]))) continue;
      if (!turn_fine(lat_, k + 1, b[i + 1], lat_.row(k, a[i]), lat_.row(k + 2, b[i + 2]))) continue;
      if (count < 256) cuts[count++] = i;
    }
    std::copy(a, a + len_, child);
    if (count == 0) return;
    const int i = cuts[rng.below(static_cast<std::uint32_t>(count))];
    std::copy(b + i + 1, b + len_, child + i + 1);
  }

  // Moves the node of one interior plane to another node reachable from its predecessor such
  // that both edges and the turns at the three affected nodes stay feasible.
  void mutate(Rng& rng, int* path) const {
    if (len_ < 3) return;
    const int i = 1 + static_cast<int>(rng.below(static_cast<std::uint32_t>(len_ - 2)));
    const int k = seg_.k0 + i;
    const int prev = path[i - 1], next = path[i + 1];
    const int prev_prev_row = i == 1 ? src_prev_row_ : lat_.row(k - 2, path[i - 2]);
    int* cand = candidate_buffer(lat_.decisions());
    int count = 0;
    for (int d = 0; d < lat_.decisions(); ++d) {
      if (lat_.edge_cost(k - 1, prev, d) == kInf) continue;
      const int v = lat_.edge_target(k - 1, prev, d);
      if (v == path[i]) continue;
      const int vrow = lat_.row(k, v);
      if (!turn_fine(lat_, k - 1, prev, prev_prev_row, vrow)) continue;
      const int d2 = decision_between(lat_, k, v, next);
      if (d2 < 0 || lat_.edge_cost(k, v, d2) == kInf) continue;
      if (!turn_fine(lat_, k, v, lat_.row(k - 1, prev), lat_.row(k + 1, next))) continue;
      if (i + 1 < len_ - 1) {
        if (!turn_fine(lat_, k + 1, next, vrow, lat_.row(k + 2, path[i + 2]))) continue;
      } else if (end_ok_ != nullptr &&
                 !end_ok_[next * dy_ + (lat_.row(k + 1, next) - vrow + ly_)]) {
        continue;
      }
      cand[count++] = v;
    }
    if (count > 0) path[i] = cand[rng.below(static_cast<std::uint32_t>(count))];
  }

  SegmentResult run(std::uint64_t stream, int threads, bool track, const GaControl& control) const {
    SegmentResult res;
    const int m = p_.population;
    if (track) {
      res.arrival_cost.assign(dy_, kInf);
      res.arrival_path.assign(dy_, {});
    }
    if (!mask_.test(seg_.k0, seg_.u0, seg_.a0, seg_.target)) return res;  // no feasible path
    // Fork/join per generation costs more than scoring a small population (measured: 100
    // individuals of 20 nodes ran 6x slower on 2 busy cores), so a generation is split across
    // threads only when it holds enough work.
    const bool parallel = threads > 1 && static_cast<long>(m) * len_ >= kParallelWork;
    std::vector<int> pop(static_cast<std::size_t>(m) * len_), next_pop(pop.size());
    std::vector<Fitness> fit(m), next_fit(m);

    if (len_ == 2) {  // a single edge: nothing to evolve
      pop[0] = seg_.u0;
      pop[1] = seg_.u1;
      fit[0] = evaluate(pop.data());
      res.evaluations = 1;
      finish(res, pop, fit, 1, track);
      return res;
    }

    ParallelErrors errors;
#pragma omp parallel for num_threads(threads) schedule(static) if (parallel)
    for (int c = 0; c < m; ++c) {
      errors.run(c, [&] {
        Rng rng(derive_seed(stream, {0, static_cast<std::uint64_t>(c)}));
        int* child = &pop[static_cast<std::size_t>(c) * len_];
        random_walk(rng, child);  // cannot fail: the source reaches the target
        fit[c] = evaluate(child);
      });
    }
    errors.rethrow();
    res.evaluations += m;
    record(res, pop, fit, 0, m, track);
    res.history.push_back(best_of(fit).cost);

    std::vector<int> order(m);
    const int elites = std::min(p_.operators.elites, m);
    for (int g = 1; g <= p_.generations; ++g) {
      if (control.deadline_passed()) {
        res.stopped = true;
        break;
      }
      // Elites first, in fitness order (ties by index, so the order is deterministic).
      std::iota(order.begin(), order.end(), 0);
      std::partial_sort(order.begin(), order.begin() + elites, order.end(), [&](int x, int y) {
        return better(fit[x], fit[y]) || (!better(fit[y], fit[x]) && x < y);
      });
      for (int e = 0; e < elites; ++e) {
        std::copy_n(&pop[static_cast<std::size_t>(order[e]) * len_], len_,
                    &next_pop[static_cast<std::size_t>(e) * len_]);
        next_fit[e] = fit[order[e]];
      }
#pragma omp parallel for num_threads(threads) schedule(static) if (parallel)
      for (int c = elites; c < m; ++c) {
        errors.run(c, [&] {
          Rng rng(
              derive_seed(stream, {static_cast<std::uint64_t>(g), static_cast<std::uint64_t>(c)}));
          const int pa = tournament(rng, fit);
          const int pb = tournament(rng, fit);
          int* child = &next_pop[static_cast<std::size_t>(c) * len_];
          const int* a = &pop[static_cast<std::size_t>(pa) * len_];
          if (rng.uniform() < p_.operators.crossover_probability) {
            crossover(rng, a, &pop[static_cast<std::size_t>(pb) * len_], child);
          } else {
            std::copy_n(a, len_, child);
          }
          if (rng.uniform() < p_.operators.mutation_probability) mutate(rng, child);
          next_fit[c] = evaluate(child);
        });
      }
      errors.rethrow();
      res.evaluations += m - elites;
      pop.swap(next_pop);
      fit.swap(next_fit);
      record(res, pop, fit, elites, m, track);
      res.history.push_back(best_of(fit).cost);
      if (control.on_generation) control.on_generation(g, res.history.back());
    }
    finish(res, pop, fit, m, track);
    return res;
  }

 private:
  static Fitness best_of(const std::vector<Fitness>& fit) {
    Fitness b = fit[0];
    for (const Fitness& f : fit) {
      if (better(f, b)) b = f;
    }
    return b;
  }

  // Best path per arrival offset over the individuals scored in [from, to), in index order.
  void record(SegmentResult& res, const std::vector<int>& pop, const std::vector<Fitness>& fit,
              int from, int to, bool track) const {
    if (!track) return;
    for (int c = from; c < to; ++c) {
      if (fit[c].violations > 0) continue;
      const int* path = &pop[static_cast<std::size_t>(c) * len_];
      const int a = arrival(path);
      if (fit[c].cost < res.arrival_cost[a]) {
        res.arrival_cost[a] = fit[c].cost;
        res.arrival_path[a].assign(path, path + len_);
      }
    }
  }

  void finish(SegmentResult& res, const std::vector<int>& pop, const std::vector<Fitness>& fit,
              int m, bool track) const {
    record(res, pop, fit, 0, m, track);
    int best = 0;
    for (int c = 1; c < m; ++c) {
      if (better(fit[c], fit[best])) best = c;
    }
    res.feasible = fit[best].violations == 0;
    res.cost = fit[best].cost;
    res.path.assign(&pop[static_cast<std::size_t>(best) * len_],
                    &pop[static_cast<std::size_t>(best) * len_] + len_);
    if (res.history.empty()) res.history.push_back(res.cost);
  }

  const Lattice& lat_;
  Segment seg_;
  const ReachMask& mask_;
  const std::uint8_t* end_ok_;
  GaParams p_;
  int len_, ly_, dy_;
  int src_prev_row_ = 0;
};

}  // namespace

MemoryEstimate segment_ga_memory(const Lattice& lat, double population, double generations,
                                 double planes, bool track_arrivals) {
  MemoryEstimate e;
  e.add(2.0 * population * planes, sizeof(int));  // pop, next_pop
  e.add(2.0 * population, sizeof(Fitness));       // fit, next_fit
  e.add(population, sizeof(int));                 // order
  e.add(2.0 * (generations + 1.0), sizeof(double));
  e.add(planes, sizeof(int));  // the result's path
  if (track_arrivals)
    e.add(offset_count(lat), sizeof(double) + sizeof(std::vector<int>) + planes * sizeof(int));
  return e;
}

MemoryEstimate reach_memory(const Lattice& lat) {
  MemoryEstimate e;
  for (int k = 0; k < lat.planes(); ++k) {
    e.add(static_cast<double>(lat.plane_size(k)) * offset_count(lat) +
              sizeof(std::vector<std::uint8_t>),
          1.0);
  }
  return e;
}

MemoryEstimate reach_mask_memory(const Lattice& lat, int k0, int k1, double targets) {
  const double words = std::max(1.0, std::ceil(targets / 64.0));
  MemoryEstimate e;
  for (int k = k0; k <= k1; ++k) {
    e.add(static_cast<double>(lat.plane_size(k)) * offset_count(lat) * words,
          sizeof(std::uint64_t));
  }
  return e;
}

std::vector<std::vector<std::uint8_t>> reach_to_target(const Lattice& lat) {
  const int n = lat.planes();
  const int dy = offset_count(lat);
  const int ly = lat.l_y();
  std::vector<std::vector<std::uint8_t>> reach(n);
  reach[n - 1].assign(dy, 1);
  for (int k = n - 2; k >= 0; --k) {
    reach[k].assign(static_cast<std::size_t>(lat.plane_size(k)) * dy, 0);
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const int row = lat.row(k, u);
      for (int a = 0; a < dy; ++a) {
        bool ok = false;
        for (int d = 0; d < lat.decisions() && !ok; ++d) {
          if (lat.edge_cost(k, u, d) == kInf) continue;
          const int di = lat.decision_di(d);
          if (!turn_fine(lat, k, u, row - (a - ly), row + di)) continue;
          ok = reach[k + 1][lat.edge_target(k, u, d) * dy + di + ly] != 0;
        }
        reach[k][u * dy + a] = ok ? 1 : 0;
      }
    }
  }
  return reach;
}

ReachMask::ReachMask(const Lattice& lat, int k0, int k1, const std::vector<int>& targets,
                     const std::uint8_t* end_ok)
    : k0_(k0),
      k1_(k1),
      dy_(offset_count(lat)),
      words_(std::max<int>(1, (static_cast<int>(targets.size()) + 63) / 64)) {
  const int ly = lat.l_y();
  bits_.resize(k1 - k0 + 1);
  for (int k = k0; k <= k1; ++k) {
    bits_[k - k0].assign(static_cast<std::size_t>(lat.plane_size(k)) * dy_ * words_, 0);
  }
  for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
    for (int a = 0; a < dy_; ++a) {
      if (end_ok == nullptr || end_ok[targets[t] * dy_ + a]) {
        bits_[k1 - k0][(static_cast<std::size_t>(targets[t]) * dy_ + a) * words_ + (t >> 6)] |=
            std::uint64_t{1} << (t & 63);
      }
    }
  }
  for (int k = k1 - 1; k >= k0; --k) {
    std::vector<std::uint64_t>& here = bits_[k - k0];
    const std::vector<std::uint64_t>& next = bits_[k + 1 - k0];
    for (int u = 0; u < lat.plane_size(k); ++u) {
      const int row = lat.row(k, u);
      for (int d = 0; d < lat.decisions(); ++d) {
        if (lat.edge_cost(k, u, d) == kInf) continue;
        const int di = lat.decision_di(d);
        const std::uint64_t* src =
            &next[(static_cast<std::size_t>(lat.edge_target(k, u, d)) * dy_ + di + ly) * words_];
        bool any = false;
        for (int w = 0; w < words_; ++w) any = any || src[w] != 0;
        if (!any) continue;
        for (int a = 0; a < dy_; ++a) {
          if (!turn_fine(lat, k, u, row - (a - ly), row + di)) continue;
          std::uint64_t* dst = &here[(static_cast<std::size_t>(u) * dy_ + a) * words_];
          for (int w = 0; w < words_; ++w) dst[w] |= src[w];
        }
      }
    }
  }
}

SegmentResult run_segment_ga(const Lattice& lat, const Segment& seg, const ReachMask& mask,
                             const std::uint8_t* end_ok, const GaParams& params,
                             std::uint64_t stream, int threads, bool track_arrivals,
                             const GaControl& control) {
  return SegmentGa(lat, seg, mask, end_ok, params)
      .run(stream, std::max(1, threads), track_arrivals, control);
}

double path_cost(const Lattice& lat, const std::vector<int>& nodes) {
  double cost = 0.0;
  for (int k = 0; k + 1 < static_cast<int>(nodes.size()); ++k) {
    const int d = decision_between(lat, k, nodes[k], nodes[k + 1]);
    if (d < 0 || lat.edge_cost(k, nodes[k], d) == kInf) return kInf;
    if (k > 0 &&
        !turn_fine(lat, k, nodes[k], lat.row(k - 1, nodes[k - 1]), lat.row(k + 1, nodes[k + 1]))) {
      return kInf;
    }
    cost += lat.edge_cost(k, nodes[k], d);
  }
  return cost;
}

}  // namespace uavplan::detail
