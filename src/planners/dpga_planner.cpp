// DPGA (paper Algorithm 1). Boundaries b_0 = 0, b_i = i * floor(n / q) (i < q), b_q = n - 1, so
// stage i holds the nodes of eq. 11. The DP of eq. 8 runs over boundary states (node, incoming
// row offset a): f_i(s', a') = min over kept (s, a) of f_{i-1}(s, a) + v(s, a -> s', a'), where v
// is the best segment the stage GA found from (s, a) to s' (Algorithm 1 line 11) arriving with
// offset a'. Every stage GA run records its best path per arrival offset, so the turn at s' can
// be met by any of them. Before a stage runs GAs, its sources are screened to max_states and its
// candidate targets (nodes forward-reachable from the sources and backward-reachable to T) to
// max_targets, by the paper's non-inferior rule on (cost so far, M of eq. 10) or by this
// project's lower-bound rule (f + h); a stage of single edges runs no GA and is screened by
// nothing, which makes q = n - 1 the exact DP. The GA runs of a stage are independent and run in
// parallel; each draws from derive_seed(seed, {stage, run}) and results are combined in run
// order, so the result does not depend on the thread count.
#include "uavplan/planners/dpga_planner.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "planners/detail/options_json.hpp"
#include "planners/detail/segment_ga.hpp"
#include "planners/detail/stage_bounds.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/parallel.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

namespace {

constexpr double kInf = Lattice::kInfinity;

using detail::check_option;

struct State {
  int node = 0;
  int a = 0;
  double f = kInf;
  int parent = -1;       // index into the previous boundary's states
  std::vector<int> seg;  // nodes of planes b_{i-1}..b_i
};

class Boundary {
 public:
  Boundary(int plane_size, int dy)
      : dy_(dy), index_(static_cast<std::size_t>(plane_size) * dy, -1) {}
  void offer(int node, int a, double f, int parent, const std::vector<int>& seg) {
    int& i = index_[static_cast<std::size_t>(node) * dy_ + a];
    if (i < 0) {
      i = static_cast<int>(states_.size());
      states_.push_back({node, a, f, parent, seg});
    } else if (f < states_[i].f) {
      states_[i] = {node, a, f, parent, seg};
    }
  }
  const std::vector<State>& states() const { return states_; }

 private:
  int dy_;
  std::vector<int> index_;
  std::vector<State> states_;
};

// Indices of the `keep` smallest scores (ties by index), returned in index order.
std::vector<int> keep_lowest(const std::vector<double>& score, int keep) {
  std::vector<int> idx(score.size());
  std::iota(idx.begin(), idx.end(), 0);
  if (static_cast<int>(idx.size()) <= keep) return idx;
  std::stable_sort(idx.begin(), idx.end(), [&](int x, int y) { return score[x] < score[y]; });
  idx.resize(keep);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// The non-inferior rule: successive Pareto fronts of (f, m), both minimised, until `keep` are
// taken; the last front is cut in order of f. Returned in index order.
std::vector<int> keep_pareto(const std::vector<double>& f, const std::vector<double>& m, int keep,
                             int* fronts_used) {
  std::vector<int> rest(f.size());
  std::iota(rest.begin(), rest.end(), 0);
  std::stable_sort(rest.begin(), rest.end(),
                   [&](int x, int y) { return f[x] != f[y] ? f[x] < f[y] : m[x] < m[y]; });
  std::vector<int> kept;
  *fronts_used = 0;
  while (!rest.empty() && static_cast<int>(kept.size()) < keep) {
    std::vector<int> front, next;
    double best_m = kInf;
    bool first = true;
    for (int i : rest) {
      // Sorted by f then m: i is non-dominated iff its m beats every earlier front member's.
      if (first || m[i] < best_m) {
        front.push_back(i);
        best_m = std::min(best_m, m[i]);
        first = false;
      } else {
        next.push_back(i);
      }
    }
    ++*fronts_used;
    for (int i : front) {
      if (static_cast<int>(kept.size()) < keep) kept.push_back(i);
    }
    rest.swap(next);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

// Upper bound of what plan() allocates for stage boundaries b: the reach tables, every
// boundary's states, and the largest stage's working set.
MemoryEstimate dpga_memory(const DpgaOptions& options, const Lattice& lat,
                           const std::vector<int>& b, const detail::GaParams& params, int threads) {
  const double dy = detail::offset_count(lat);
  const double pairs = static_cast<double>(options.max_states) * options.max_targets;
  MemoryEstimate e = detail::reach_memory(lat);
  for (int k = 0; k < lat.planes(); ++k) e.add(lat.plane_size(k), sizeof(double));  // free_
  double stage_max = 0.0;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const double states = lat.plane_size(b[i]) * dy;
    const double len = i == 0 ? 1.0 : b[i] - b[i - 1] + 1.0;
    // Boundary i: its index and at most one state (with its segment) per (node, offset).
    e.add(states, sizeof(int) + sizeof(State) + len * sizeof(int));
    if (i == 0) continue;
    // Stage i, freed before the next: forward marks and costs, screening scores, the reach mask,
    // the (source, target) pairs, every run's result and the populations of the runs in flight.
    MemoryEstimate st;
    for (int k = b[i - 1]; k <= b[i]; ++k) st.add(lat.plane_size(k), dy + sizeof(double));
    st.add(lat.plane_size(b[i - 1]) * dy + lat.plane_size(b[i]), 4 * sizeof(double));
    st.add(detail::reach_mask_memory(lat, b[i - 1], b[i], options.max_targets));
    st.add(pairs, 2 * sizeof(int) + sizeof(detail::SegmentResult));
    st.add(detail::segment_ga_memory(lat, 0.0, params.generations, len, true).bytes, pairs);
    st.add(detail::segment_ga_memory(lat, params.population, params.generations, len, true).bytes,
           std::min<double>(threads, pairs));
    stage_max = std::max(stage_max, st.bytes);
  }
  return e.add(stage_max, 1.0);
}

int eq18_population(const DpgaOptions& o) {
  return std::max(4, static_cast<int>(std::lround(static_cast<double>(o.population) / o.q)));
}

int eq18_generations(const DpgaOptions& o) {
  const double budget = static_cast<double>(o.population) * o.generations / (double(o.q) * o.q);
  return std::max(1, static_cast<int>(std::lround(budget / eq18_population(o))));
}

// The smallest stage population the lattice rule gives, so the operator options (tournament of
// 3, one elite by default) can be checked before the lattice is known.
constexpr int kMinAutoPopulation = 10;

// The stage GA size from the lattice. A stage segment of p edges has p - 1 free nodes, each
// moved by mutation among up to D = decisions-per-node candidates, so the search space a run
// must cover grows as s = (p - 1) D; the budget M1 N1 grows linearly with s, split evenly
// between population and generations (each by sqrt(s)), calibrated to 60 x 15 at s = 100, the
// paper preset with q = 4 (p = 5, D = 25), where that size met 200 of 200 per-segment trials.
StageGaSize lattice_stage_ga_size(int p, int decisions) {
  const double scale = std::sqrt(std::max(0, p - 1) * static_cast<double>(decisions) / 100.0);
  return {std::max(kMinAutoPopulation, static_cast<int>(std::lround(60.0 * scale))),
          std::max(1, static_cast<int>(std::lround(15.0 * scale)))};
}

// An integer option that may also be given as "auto" (unset: the lattice rule).
void read_auto_option(const nlohmann::json& j, const char* key, std::optional<int>& out) {
  if (!j.contains(key)) return;
  if (j.at(key) == "auto") {
    out.reset();
    return;
  }
  int v = 0;
  detail::read_option(j, key, v);
  out = v;
}

}  // namespace

void DpgaOptions::validate() const {
  check_option(q >= 1, "q", q, "must be >= 1 (and <= n - 1)");
  check_option(stage_population.value_or(2) >= 2, "stage_population", stage_population.value_or(2),
               "must be >= 2");
  check_option(stage_generations.value_or(0) >= 0, "stage_generations",
               stage_generations.value_or(0), "must be >= 0");
  check_option(population >= 2, "population", population, "must be >= 2");
  check_option(generations >= 0, "generations", generations, "must be >= 0");
  check_option(screening == "bound" || screening == "pareto", "screening", screening,
               "must be \"bound\" or \"pareto\"");
  check_option(max_states >= 1, "max_states", max_states, "must be >= 1");
  check_option(max_targets >= 1, "max_targets", max_targets, "must be >= 1");
  if (equal_effort || stage_population) {
    detail::check_operator_options(*this,
                                   equal_effort ? eq18_population(*this) : *stage_population);
  } else {
    detail::check_operator_options(*this, kMinAutoPopulation);
  }
}

StageGaSize DpgaOptions::stage_ga_size(const Lattice& lat) const {
  if (equal_effort) return {eq18_population(*this), eq18_generations(*this)};
  const StageGaSize rule = lattice_stage_ga_size(lat.planes() / q, lat.decisions());
  return {stage_population.value_or(rule.population), stage_generations.value_or(rule.generations)};
}

nlohmann::json DpgaOptions::to_json() const {
  auto size = [&](const std::optional<int>& given, int eq18) -> nlohmann::json {
    if (equal_effort) return eq18;
    return given ? nlohmann::json(*given) : nlohmann::json("auto");
  };
  nlohmann::json j = {{"q", q},
                      {"stage_population", size(stage_population, eq18_population(*this))},
                      {"stage_generations", size(stage_generations, eq18_generations(*this))},
                      {"equal_effort", equal_effort},
                      {"population", population},
                      {"generations", generations},
                      {"screening", screening},
                      {"max_states", max_states},
                      {"max_targets", max_targets}};
  detail::write_operator_options(*this, j);
  return j;
}

DpgaOptions DpgaOptions::from_json(const nlohmann::json& j) {
  DpgaOptions o;
  detail::read_option(j, "q", o.q);
  read_auto_option(j, "stage_population", o.stage_population);
  read_auto_option(j, "stage_generations", o.stage_generations);
  detail::read_operator_options(j, o);
  detail::read_option(j, "equal_effort", o.equal_effort);
  detail::read_option(j, "population", o.population);
  detail::read_option(j, "generations", o.generations);
  detail::read_option(j, "screening", o.screening);
  detail::read_option(j, "max_states", o.max_states);
  detail::read_option(j, "max_targets", o.max_targets);
  o.validate();
  return o;
}

PlanResult DpgaPlanner::plan(const Problem& problem, const PlanRequest& request) const {
  Stopwatch watch;
  PlanResult result = make_result(*this, request);
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const int q = options_.q;
  if (q > n - 1) {
    throw InputError("options.q", std::to_string(q),
                     "must be <= n - 1 = " + std::to_string(n - 1) + " (one edge per stage)");
  }
  const int ly = lat.l_y();
  const int dy = detail::offset_count(lat);
  const int threads = std::max(1, request.threads);
  const bool pareto = options_.screening == "pareto";
  const StageGaSize size = options_.stage_ga_size(lat);
  detail::check_operator_options(options_, size.population);
  const detail::GaParams params{size.population,
                                size.generations,
                                options_.crossover_probability,
                                options_.mutation_probability,
                                options_.tournament_size,
                                options_.elites};

  // Stage boundaries by eq. 11 (Algorithm 1 line 4: k = i * p).
  const int p = n / q;
  std::vector<int> b(q + 1);
  for (int i = 0; i < q; ++i) b[i] = i * p;
  b[q] = n - 1;

  check_memory(dpga_memory(options_, lat, b, params, threads), request.max_memory_bytes,
               "dpga: stage tables and GA populations",
               "options.stage_population, options.stage_generations, options.max_states, "
               "options.max_targets (or the lattice's size)");
  const auto reach = detail::reach_to_target(lat);
  const detail::StageBounds bounds(problem);

  std::vector<Boundary> boundary;
  boundary.reserve(q + 1);
  boundary.emplace_back(lat.plane_size(0), dy);
  if (reach[0][ly]) boundary[0].offer(0, ly, 0.0, -1, {0});  // f_1(s_1) = 0 (eq. 8)

  long evaluations = 0;
  long ga_runs = 0;
  const detail::GaControl control{&watch, request.time_limit_s, {}};
  int stopped_stage = 0;  // first stage with a GA run cut short by the time limit (0: none)
  nlohmann::json stages = nlohmann::json::array();
  for (int i = 1; i <= q; ++i) {
    const int k0 = b[i - 1], k1 = b[i];
    const std::vector<State>& src = boundary[i - 1].states();
    boundary.emplace_back(lat.plane_size(k1), dy);
    Boundary& out = boundary[i];
    nlohmann::json info = {{"from_plane", k0}, {"to_plane", k1}, {"states_in", src.size()}};
    if (src.empty()) break;

    if (k1 - k0 == 1) {
      // A stage of single edges: the segment is one decision, scored exactly (eq. 8 as in DP).
      for (int s = 0; s < static_cast<int>(src.size()); ++s) {
        const State& st = src[s];
        const int row = lat.row(k0, st.node);
        for (int d = 0; d < lat.decisions(); ++d) {
          const double c = lat.edge_cost(k0, st.node, d);
          if (c == kInf) continue;
          const int di = lat.decision_di(d);
          if (k0 > 0 && !lat.turn_ok(k0, st.node, row - (st.a - ly), row + di)) continue;
          const int v = lat.edge_target(k0, st.node, d);
          if (!reach[k1][v * dy + di + ly]) continue;
          ++evaluations;
          out.offer(v, di + ly, st.f + c, s, {st.node, v});
        }
      }
      info["ga_runs"] = 0;
    } else {
      // Screen the sources (Algorithm 1 line 5 restricted to promising states).
      std::vector<int> kept;
      int fronts = 0;
      if (pareto) {
        std::vector<double> f(src.size()), m(src.size());
        for (std::size_t s = 0; s < src.size(); ++s) {
          f[s] = src[s].f;
          m[s] = bounds.best_state_value(k0, src[s].node);
        }
        kept = keep_pareto(f, m, options_.max_states, &fronts);
      } else {
        std::vector<double> score(src.size());
        for (std::size_t s = 0; s < src.size(); ++s) {
          score[s] = src[s].f + bounds.cost_to_go_bound(k0, src[s].node, src[s].a);
        }
        kept = keep_lowest(score, options_.max_states);
      }
      info["states_kept"] = kept.size();
      if (pareto) info["source_fronts"] = fronts;

      // Candidate targets: forward-reachable from the kept sources, able to continue to T.
      std::vector<int> targets;
      if (k1 == n - 1) {
        targets = {0};
      } else {
        std::vector<std::vector<std::uint8_t>> fw(k1 - k0 + 1);
        for (int k = k0; k <= k1; ++k)
          fw[k - k0].assign(static_cast<std::size_t>(lat.plane_size(k)) * dy, 0);
        for (int s : kept) fw[0][src[s].node * dy + src[s].a] = 1;
        for (int k = k0; k < k1; ++k) {
          for (int u = 0; u < lat.plane_size(k); ++u) {
            const int row = lat.row(k, u);
            for (int a = 0; a < dy; ++a) {
              if (!fw[k - k0][u * dy + a]) continue;
              for (int d = 0; d < lat.decisions(); ++d) {
                if (lat.edge_cost(k, u, d) == kInf) continue;
                const int di = lat.decision_di(d);
                if (k > 0 && !lat.turn_ok(k, u, row - (a - ly), row + di)) continue;
                fw[k + 1 - k0][lat.edge_target(k, u, d) * dy + di + ly] = 1;
              }
            }
          }
        }
        std::vector<int> feasible;
        for (int v = 0; v < lat.plane_size(k1); ++v) {
          for (int a = 0; a < dy; ++a) {
            if (fw[k1 - k0][v * dy + a] && reach[k1][v * dy + a]) {
              feasible.push_back(v);
              break;
            }
          }
        }
        info["targets_feasible"] = feasible.size();
        std::vector<std::vector<double>> fc(k1 - k0 + 1);
        for (int k = k0; k <= k1; ++k) fc[k - k0].assign(lat.plane_size(k), kInf);
        for (int s : kept) fc[0][src[s].node] = std::min(fc[0][src[s].node], src[s].f);
        for (int k = k0; k < k1; ++k) {
          for (int u = 0; u < lat.plane_size(k); ++u) {
            if (fc[k - k0][u] == kInf) continue;
            for (int d = 0; d < lat.decisions(); ++d) {
              const double c = lat.edge_cost(k, u, d);
              if (c == kInf) continue;
              double& to = fc[k + 1 - k0][lat.edge_target(k, u, d)];
              to = std::min(to, fc[k - k0][u] + c);
            }
          }
        }
        std::vector<double> fhat(feasible.size(), kInf);
        for (std::size_t t = 0; t < feasible.size(); ++t) fhat[t] = fc[k1 - k0][feasible[t]];
        std::vector<int> chosen;
        if (pareto) {
          std::vector<double> m(feasible.size());
          for (std::size_t t = 0; t < feasible.size(); ++t) {
            m[t] = bounds.best_state_value(k1, feasible[t]);
          }
          chosen = keep_pareto(fhat, m, options_.max_targets, &fronts);
          info["target_fronts"] = fronts;
        } else {
          std::vector<double> score(feasible.size());
          for (std::size_t t = 0; t < feasible.size(); ++t) {
            double h = kInf;
            for (int a = 0; a < dy; ++a) {
              if (reach[k1][feasible[t] * dy + a]) {
                h = std::min(h, bounds.cost_to_go_bound(k1, feasible[t], a));
              }
            }
            score[t] = fhat[t] + h;
          }
          chosen = keep_lowest(score, options_.max_targets);
        }
        for (int t : chosen) targets.push_back(feasible[t]);
      }
      info["targets_kept"] = targets.size();

      // One GA per feasible (source, target) pair (Algorithm 1 lines 6-11).
      const detail::ReachMask mask(lat, k0, k1, targets, reach[k1].data());
      struct Pair {
        int s, t;
      };
      std::vector<Pair> pairs;
      for (int s : kept) {
        for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
          if (mask.test(k0, src[s].node, src[s].a, t)) pairs.push_back({s, t});
        }
      }
      const int runs = static_cast<int>(pairs.size());
      std::vector<detail::SegmentResult> res(runs);
      const bool to_target = k1 == n - 1;
      const int inner = runs == 1 ? threads : 1;
      ParallelErrors errors;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) if (threads > 1 && runs > 1)
      for (int r = 0; r < runs; ++r) {
        errors.run(r, [&] {
          detail::Segment seg;
          seg.k0 = k0;
          seg.k1 = k1;
          seg.u0 = src[pairs[r].s].node;
          seg.a0 = src[pairs[r].s].a;
          seg.u1 = targets[pairs[r].t];
          seg.target = pairs[r].t;
          res[r] = detail::run_segment_ga(
              lat, seg, mask, reach[k1].data(), params,
              derive_seed(request.seed,
                          {static_cast<std::uint64_t>(i - 1), static_cast<std::uint64_t>(r)}),
              inner, !to_target, control);
        });
      }
      errors.rethrow();
      // eq. 8, in run order.
      long stage_evals = 0;
      for (int r = 0; r < runs; ++r) {
        const State& st = src[pairs[r].s];
        stage_evals += res[r].evaluations;
        if (res[r].stopped && stopped_stage == 0) stopped_stage = i;
        if (!res[r].feasible) continue;
        if (to_target) {
          out.offer(0,
                    res[r].path.size() >= 2
                        ? lat.row(k1, 0) - lat.row(k1 - 1, res[r].path[res[r].path.size() - 2]) + ly
                        : ly,
                    st.f + res[r].cost, pairs[r].s, res[r].path);
          continue;
        }
        for (int a = 0; a < dy; ++a) {
          if (res[r].arrival_cost[a] == kInf) continue;
          out.offer(targets[pairs[r].t], a, st.f + res[r].arrival_cost[a], pairs[r].s,
                    res[r].arrival_path[a]);
        }
      }
      evaluations += stage_evals;
      ga_runs += runs;
      info["ga_runs"] = runs;
      info["evaluations"] = stage_evals;
    }
    double best = kInf;
    for (const State& st : out.states()) best = std::min(best, st.f);
    result.history.push_back(best);
    info["states_out"] = out.states().size();
    info["best"] = best;
    stages.push_back(info);
    if (request.progress) {
      request.progress(static_cast<double>(i) / q,
                       "dpga: stage " + std::to_string(i) + " of " + std::to_string(q) + " done");
    }
  }

  result.evaluations = evaluations;
  result.options["stage_population"] = params.population;  // as used on this lattice
  result.options["stage_generations"] = params.generations;
  result.details = {{"q", q},
                    {"boundaries", b},
                    {"stage_population", params.population},
                    {"stage_generations", params.generations},
                    {"run_budget", static_cast<long>(params.population) * params.generations},
                    {"screening", options_.screening},
                    {"ga_runs", ga_runs},
                    {"stages", stages}};
  const std::vector<State>& last = boundary.back().states();
  if (static_cast<int>(boundary.size()) != q + 1 || last.empty()) {
    result.status = PlanStatus::infeasible;
    result.message =
        "no feasible trajectory: no lattice path from S reaches T under the edge and turn limits";
    result.wall_seconds = watch.seconds();
    return result;
  }
  int best = 0;
  for (int s = 1; s < static_cast<int>(last.size()); ++s) {
    if (last[s].f < last[best].f) best = s;
  }
  // Backtrack (Algorithm 1 lines 18-24): each stage's segment ends where the next begins.
  std::vector<int> path(n);
  int state = best;
  for (int i = q; i >= 1; --i) {
    const State& st = boundary[i].states()[state];
    for (int k = b[i - 1]; k <= b[i]; ++k) path[k] = st.seg[k - b[i - 1]];
    state = st.parent;
  }
  result.nodes.resize(n);
  for (int k = 0; k < n; ++k) result.nodes[k] = lat.node(k, path[k]);
  result.cost = detail::path_cost(lat, path);
  if (stopped_stage > 0) {
    result.status = PlanStatus::budget_exhausted;
    result.message = "time limit of " + format_number(request.time_limit_s) +
                     " s reached in stage " + std::to_string(stopped_stage) + " of " +
                     std::to_string(q) +
                     "; GA runs from there on stopped early, the best trajectory found so far is "
                     "returned";
  } else {
    result.status = PlanStatus::solved;
    result.message = "DPGA, q = " + std::to_string(q) + ", " + std::to_string(ga_runs) +
                     " GA runs of " + std::to_string(params.population) + " x " +
                     std::to_string(params.generations);
  }
  result.wall_seconds = watch.seconds();
  finalize_result(problem, result);
  return result;
}

}  // namespace uavplan
