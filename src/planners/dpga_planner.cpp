// DPGA (paper Algorithm 1). Boundaries b_0 = 0, b_i = i * floor(n / q) (i < q), b_q = n - 1, so
// stage i holds the nodes of eq. 11. The DP of eq. 8 runs over boundary states (node, incoming
// row offset a): f_i(s', a') = min over kept (s, a) of f_{i-1}(s, a) + v(s, a -> s', a'), where v
// is the best segment the stage GA found from (s, a) to s' (Algorithm 1 line 11) arriving with
// offset a'. Every stage GA run records its best path per arrival offset, so the turn at s' can
// be met by any of them. Before a stage runs GAs, its sources are screened to max_states and its
// candidate targets (nodes forward-reachable from the sources and backward-reachable to T) to
// max_targets, by the paper's non-inferior rule on (cost so far, M of eq. 10) or by this
// project's lower-bound rule (f + h); a stage of single edges runs no GA and is screened by
// nothing, which makes q = n - 1 the exact DP. Unless given, the stage GA's size follows the
// lattice (decisions per node, stage length). The GA runs of a stage are independent and run in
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
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

namespace {

constexpr double kInf = Lattice::kInfinity;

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
// must cover grows as s = (p - 1) D / 100; the budget M1 N1 grows linearly with s, split evenly
// between population and generations (each by sqrt(s)), calibrated to 60 x 15 at s = 1, the
// paper preset with q = 4 (p = 5, D = 25), where that size met 200 of 200 per-segment trials.
StageGaSize lattice_stage_ga_size(int p, int decisions) {
  const double scale = std::sqrt(std::max(0, p - 1) * static_cast<double>(decisions) / 100.0);
  return {std::max(kMinAutoPopulation, static_cast<int>(std::lround(60.0 * scale))),
          std::max(1, static_cast<int>(std::lround(15.0 * scale)))};
}

const std::vector<detail::OptionField<DpgaOptions>>& fields() {
  using O = DpgaOptions;
  static const std::vector<detail::OptionField<O>> table = [] {
    std::vector<detail::OptionField<O>> t = {
        {"q", &O::q, [](const O& o) { return o.q >= 1; }, "must be >= 1 (and <= n - 1)",
         "stages (eq. 11)"},
        {"stage_population", &O::stage_population,
         [](const O& o) { return o.stage_population.value_or(2) >= 2; }, "must be >= 2 or \"auto\"",
         "M1 of each stage GA run; auto: from the lattice"},
        {"stage_generations", &O::stage_generations,
         [](const O& o) { return o.stage_generations.value_or(0) >= 0; },
         "must be >= 0 or \"auto\"", "N1 of each stage GA run; auto: from the lattice"},
        {"equal_effort", &O::equal_effort, nullptr, "",
         "true: M1, N1 from eq. 18 and (population, generations)"},
        {"population", &O::population, [](const O& o) { return o.population >= 2; }, "must be >= 2",
         "M of the GA budget N*M that eq. 18 splits"},
        {"generations", &O::generations, [](const O& o) { return o.generations >= 0; },
         "must be >= 0", "N of the GA budget N*M that eq. 18 splits"},
        {"screening", &O::screening, nullptr, "must be one of bound, pareto",
         "bound: f + admissible cost-to-go bound; pareto: the paper's non-inferior rule"},
        {"max_states", &O::max_states, [](const O& o) { return o.max_states >= 1; }, "must be >= 1",
         "boundary states kept as GA sources per stage"},
        {"max_targets", &O::max_targets, [](const O& o) { return o.max_targets >= 1; },
         "must be >= 1", "boundary nodes kept as GA targets per stage"},
    };
    for (auto& f : detail::operator_fields<O>()) t.push_back(f);
    return t;
  }();
  return table;
}

}  // namespace

int detail::operator_population(const DpgaOptions& o) {
  if (o.equal_effort) return eq18_population(o);
  return o.stage_population.value_or(kMinAutoPopulation);
}

const char* to_string(Screening screening) {
  switch (screening) {
    case Screening::bound:
      return "bound";
    case Screening::pareto:
      return "pareto";
  }
  return "?";
}

bool from_string(const std::string& value, Screening* out) {
  for (Screening s : {Screening::bound, Screening::pareto}) {
    if (value == to_string(s)) {
      *out = s;
      return true;
    }
  }
  return false;
}

std::string screening_names() { return "bound, pareto"; }

void DpgaOptions::validate() const { detail::check_fields(fields(), *this); }

StageGaSize DpgaOptions::stage_ga_size(const Lattice& lat) const {
  if (equal_effort) return {eq18_population(*this), eq18_generations(*this)};
  const StageGaSize rule = lattice_stage_ga_size(lat.planes() / q, lat.decisions());
  return {stage_population.value_or(rule.population), stage_generations.value_or(rule.generations)};
}

nlohmann::json DpgaOptions::to_json() const { return detail::write_fields(fields(), *this); }

DpgaOptions DpgaOptions::from_json(const nlohmann::json& j) {
  DpgaOptions o;
  detail::read_fields(fields(), j, o, "dpga");
  o.validate();
  return o;
}

std::vector<OptionInfo> DpgaOptions::describe() { return detail::describe_fields(fields()); }

namespace {

// What every stage reads: the lattice, its bounds and reachability, the options as used on this
// lattice and the call's request.
struct StageContext {
  const Lattice& lat;
  const detail::StageBounds& bounds;
  const std::vector<std::vector<std::uint8_t>>& reach;  // reach_to_target
  const DpgaOptions& options;
  const detail::GaParams& params;
  const PlanRequest& request;
  const detail::GaControl& control;
  int threads;
  int ly, dy;
  bool pareto() const { return options.screening == Screening::pareto; }
};

// What a stage adds to the plan's totals.
struct StageTally {
  long evaluations = 0;
  long ga_runs = 0;
  bool stopped = false;  // a GA run was cut short by the time limit
};

// Stage boundaries by eq. 11 (Algorithm 1 line 4: k = i * p, the last one T's plane).
std::vector<int> stage_boundaries(int n, int q) {
  const int p = n / q;
  std::vector<int> b(q + 1);
  for (int i = 0; i < q; ++i) b[i] = i * p;
  b[q] = n - 1;
  return b;
}

// A stage of single edges: the segment is one decision, scored exactly (eq. 8 as in the DP).
void run_edge_stage(const StageContext& c, int k0, const std::vector<State>& src, Boundary& out,
                    StageTally& tally) {
  const Lattice& lat = c.lat;
  for (int s = 0; s < static_cast<int>(src.size()); ++s) {
    const State& st = src[s];
    const int row = lat.row(k0, st.node);
    for (int d = 0; d < lat.decisions(); ++d) {
      const double cost = lat.edge_cost(k0, st.node, d);
      if (cost == kInf) continue;
      const int di = lat.decision_di(d);
      if (k0 > 0 && !lat.turn_ok(k0, st.node, row - (st.a - c.ly), row + di)) continue;
      const int v = lat.edge_target(k0, st.node, d);
      if (!c.reach[k0 + 1][v * c.dy + di + c.ly]) continue;
      ++tally.evaluations;
      out.offer(v, di + c.ly, st.f + cost, s, {st.node, v});
    }
  }
}

// The sources of a stage (Algorithm 1 line 5 restricted to promising states), by the rule.
std::vector<int> screen_sources(const StageContext& c, int k0, const std::vector<State>& src,
                                nlohmann::json& info) {
  std::vector<double> f(src.size()), score(src.size());
  for (std::size_t s = 0; s < src.size(); ++s) {
    f[s] = src[s].f;
    score[s] = c.pareto() ? c.bounds.best_state_value(k0, src[s].node)
                          : src[s].f + c.bounds.cost_to_go_bound(k0, src[s].node, src[s].a);
  }
  if (!c.pareto()) return keep_lowest(score, c.options.max_states);
  int fronts = 0;
  std::vector<int> kept = keep_pareto(f, score, c.options.max_states, &fronts);
  info["source_fronts"] = fronts;
  return kept;
}

// Boundary nodes of plane k1 forward-reachable from the kept sources under the edge and turn
// rules (a boolean pass over states) that can still continue to T.
std::vector<int> feasible_targets(const StageContext& c, int k0, int k1,
                                  const std::vector<State>& src, const std::vector<int>& kept) {
  const Lattice& lat = c.lat;
  const int dy = c.dy;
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
          if (k > 0 && !lat.turn_ok(k, u, row - (a - c.ly), row + di)) continue;
          fw[k + 1 - k0][lat.edge_target(k, u, d) * dy + di + c.ly] = 1;
        }
      }
    }
  }
  std::vector<int> feasible;
  for (int v = 0; v < lat.plane_size(k1); ++v) {
    for (int a = 0; a < dy; ++a) {
      if (fw[k1 - k0][v * dy + a] && c.reach[k1][v * dy + a]) {
        feasible.push_back(v);
        break;
      }
    }
  }
  return feasible;
}

// A lower bound on the cost so far at each node of plane k1 through the kept sources: the best
// source value plus the cheapest path over the stage's edges with the turn limit dropped.
std::vector<double> turn_free_cost_so_far(const StageContext& c, int k0, int k1,
                                          const std::vector<State>& src,
                                          const std::vector<int>& kept) {
  const Lattice& lat = c.lat;
  std::vector<double> cur(lat.plane_size(k0), kInf);
  for (int s : kept) cur[src[s].node] = std::min(cur[src[s].node], src[s].f);
  for (int k = k0; k < k1; ++k) {
    std::vector<double> next(lat.plane_size(k + 1), kInf);
    for (int u = 0; u < lat.plane_size(k); ++u) {
      if (cur[u] == kInf) continue;
      for (int d = 0; d < lat.decisions(); ++d) {
        const double cost = lat.edge_cost(k, u, d);
        if (cost == kInf) continue;
        double& to = next[lat.edge_target(k, u, d)];
        to = std::min(to, cur[u] + cost);
      }
    }
    cur.swap(next);
  }
  return cur;
}

// The targets of a stage: T for the last one, else the feasible boundary nodes screened by the
// rule, with their cost so far estimated by turn_free_cost_so_far.
std::vector<int> screen_targets(const StageContext& c, int k0, int k1,
                                const std::vector<State>& src, const std::vector<int>& kept,
                                nlohmann::json& info) {
  if (k1 == c.lat.planes() - 1) return {0};
  const std::vector<int> feasible = feasible_targets(c, k0, k1, src, kept);
  info["targets_feasible"] = feasible.size();
  const std::vector<double> so_far = turn_free_cost_so_far(c, k0, k1, src, kept);
  std::vector<double> fhat(feasible.size()), score(feasible.size());
  for (std::size_t t = 0; t < feasible.size(); ++t) {
    fhat[t] = so_far[feasible[t]];
    if (c.pareto()) {
      score[t] = c.bounds.best_state_value(k1, feasible[t]);
      continue;
    }
    double h = kInf;
    for (int a = 0; a < c.dy; ++a) {
      if (c.reach[k1][feasible[t] * c.dy + a]) {
        h = std::min(h, c.bounds.cost_to_go_bound(k1, feasible[t], a));
      }
    }
    score[t] = fhat[t] + h;
  }
  std::vector<int> chosen;
  if (c.pareto()) {
    int fronts = 0;
    chosen = keep_pareto(fhat, score, c.options.max_targets, &fronts);
    info["target_fronts"] = fronts;
  } else {
    chosen = keep_lowest(score, c.options.max_targets);
  }
  std::vector<int> targets;
  for (int t : chosen) targets.push_back(feasible[t]);
  return targets;
}

struct Pair {
  int s, t;  // index into the sources, index into the targets
};

// One GA per feasible (source, target) pair (Algorithm 1 lines 6-11), in parallel; each run
// draws from derive_seed(seed, {stage - 1, run}), so the results do not depend on the schedule.
std::vector<detail::SegmentResult> run_stage_gas(const StageContext& c, int stage, int k0, int k1,
                                                 const std::vector<State>& src,
                                                 const std::vector<int>& targets,
                                                 const detail::ReachMask& mask,
                                                 const std::vector<Pair>& pairs) {
  const int runs = static_cast<int>(pairs.size());
  std::vector<detail::SegmentResult> res(runs);
  const bool to_target = k1 == c.lat.planes() - 1;
  const int inner = runs == 1 ? c.threads : 1;
  ParallelErrors errors;
#pragma omp parallel for num_threads(c.threads) schedule(dynamic, 1) if (c.threads > 1 && runs > 1)
  for (int r = 0; r < runs; ++r) {
    errors.run(r, [&] {
      detail::Segment seg;
      seg.k0 = k0;
      seg.k1 = k1;
      seg.u0 = src[pairs[r].s].node;
      seg.a0 = src[pairs[r].s].a;
      seg.u1 = targets[pairs[r].t];
      seg.target = pairs[r].t;
      const std::uint64_t stream = derive_seed(
          c.request.seed, {static_cast<std::uint64_t>(stage - 1), static_cast<std::uint64_t>(r)});
      res[r] = detail::run_segment_ga(c.lat, seg, mask, c.reach[k1].data(), c.params, stream, inner,
                                      !to_target, c.control);
    });
  }
  errors.rethrow();
  return res;
}

// A stage with GA segments: screen, run the GAs, and combine their segments by eq. 8 in run
// order with strict improvement (Boundary::offer), so ties resolve the same on any schedule.
void run_ga_stage(const StageContext& c, int stage, int k0, int k1, const std::vector<State>& src,
                  Boundary& out, StageTally& tally, nlohmann::json& info) {
  const Lattice& lat = c.lat;
  const std::vector<int> kept = screen_sources(c, k0, src, info);
  info["states_kept"] = kept.size();
  const std::vector<int> targets = screen_targets(c, k0, k1, src, kept, info);
  info["targets_kept"] = targets.size();
  const detail::ReachMask mask(lat, k0, k1, targets, c.reach[k1].data());
  std::vector<Pair> pairs;
  for (int s : kept) {
    for (int t = 0; t < static_cast<int>(targets.size()); ++t) {
      if (mask.test(k0, src[s].node, src[s].a, t)) pairs.push_back({s, t});
    }
  }
  const std::vector<detail::SegmentResult> res =
      run_stage_gas(c, stage, k0, k1, src, targets, mask, pairs);
  long stage_evals = 0;
  for (std::size_t r = 0; r < res.size(); ++r) {
    const double f = src[pairs[r].s].f;
    stage_evals += res[r].evaluations;
    tally.stopped = tally.stopped || res[r].stopped;
    if (!res[r].feasible) continue;
    if (k1 == lat.planes() - 1) {
      const std::vector<int>& path = res[r].path;
      const int a =
          path.size() >= 2 ? lat.row(k1, 0) - lat.row(k1 - 1, path[path.size() - 2]) + c.ly : c.ly;
      out.offer(0, a, f + res[r].cost, pairs[r].s, path);
      continue;
    }
    for (int a = 0; a < c.dy; ++a) {
      if (res[r].arrival_cost[a] == kInf) continue;
      out.offer(targets[pairs[r].t], a, f + res[r].arrival_cost[a], pairs[r].s,
                res[r].arrival_path[a]);
    }
  }
  tally.evaluations += stage_evals;
  tally.ga_runs += static_cast<long>(res.size());
  info["ga_runs"] = res.size();
  info["evaluations"] = stage_evals;
}

// Stages 1..q (Algorithm 1 lines 3-16) from f_1(S) = 0 (eq. 8), each boundary's states offered
// by the stage's edges or GA segments; stops after a stage that leaves no state. Returns the
// per-stage details; history gets the best boundary value after each stage.
nlohmann::json run_stages(const StageContext& ctx, const std::vector<int>& b,
                          std::vector<Boundary>& boundary, StageTally& tally, int& stopped_stage,
                          std::vector<double>& history) {
  const Lattice& lat = ctx.lat;
  const int q = static_cast<int>(b.size()) - 1;
  boundary.reserve(q + 1);
  boundary.emplace_back(lat.plane_size(0), ctx.dy);
  if (ctx.reach[0][ctx.ly]) boundary[0].offer(0, ctx.ly, 0.0, -1, {0});
  nlohmann::json stages = nlohmann::json::array();
  for (int i = 1; i <= q; ++i) {
    // Cancelled: no stage after this one (a time limit instead lets the stages finish early).
    if (ctx.control.deadline != nullptr && ctx.control.deadline->cancelled()) break;
    const std::vector<State>& src = boundary[i - 1].states();
    boundary.emplace_back(lat.plane_size(b[i]), ctx.dy);
    nlohmann::json info = {{"from_plane", b[i - 1]}, {"to_plane", b[i]}, {"states_in", src.size()}};
    if (src.empty()) break;
    if (b[i] - b[i - 1] == 1) {
      run_edge_stage(ctx, b[i - 1], src, boundary[i], tally);
      info["ga_runs"] = 0;
    } else {
      run_ga_stage(ctx, i, b[i - 1], b[i], src, boundary[i], tally, info);
    }
    if (tally.stopped && stopped_stage == 0) stopped_stage = i;
    double best = kInf;
    for (const State& st : boundary[i].states()) best = std::min(best, st.f);
    history.push_back(best);
    info["states_out"] = boundary[i].states().size();
    info["best"] = best;
    stages.push_back(info);
    if (ctx.request.progress) {
      ctx.request.progress(static_cast<double>(i) / q, "dpga: stage " + std::to_string(i) + " of " +
                                                           std::to_string(q) + " done");
    }
  }
  return stages;
}

// The best state at T traced back through the stored segments (Algorithm 1 lines 17-24: each
// stage's segment ends where the next begins), as lattice node indices per plane.
std::vector<int> backtrack(const std::vector<Boundary>& boundary, const std::vector<int>& b) {
  const std::vector<State>& last = boundary.back().states();
  int state = 0;
  for (int s = 1; s < static_cast<int>(last.size()); ++s) {
    if (last[s].f < last[state].f) state = s;
  }
  std::vector<int> path(b.back() + 1);
  for (int i = static_cast<int>(b.size()) - 1; i >= 1; --i) {
    const State& st = boundary[i].states()[state];
    for (int k = b[i - 1]; k <= b[i]; ++k) path[k] = st.seg[k - b[i - 1]];
    state = st.parent;
  }
  return path;
}

std::string outcome_message(const DpgaOptions& used, int stopped_stage, long ga_runs,
                            double time_limit_s) {
  const std::string q = std::to_string(used.q);
  if (stopped_stage > 0) {
    return "time limit of " + format_number(time_limit_s) + " s reached in stage " +
           std::to_string(stopped_stage) + " of " + q +
           "; GA runs from there on stopped early, the best trajectory found so far is returned";
  }
  return "DPGA, q = " + q + ", " + std::to_string(ga_runs) + " GA runs of " +
         std::to_string(*used.stage_population) + " x " + std::to_string(*used.stage_generations);
}

}  // namespace

PlanStep DpgaPlanner::solve(const Problem& problem, const PlanRequest& request,
                            const Deadline& deadline) const {
  PlanStep result;
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const int q = options_.q;
  if (q > n - 1) {
    throw InputError("options.q", std::to_string(q),
                     "must be <= n - 1 = " + std::to_string(n - 1) + " (one edge per stage)");
  }
  // The options as used on this lattice: the stage GA's size resolved, its operators checked
  // against that size.
  DpgaOptions used = options_;
  const StageGaSize size = options_.stage_ga_size(lat);
  used.stage_population = size.population;
  used.stage_generations = size.generations;
  used.validate();
  result.options = used.to_json();
  const detail::GaParams params{used.operators, size.population, size.generations};
  const int threads = std::max(1, request.threads);
  const std::vector<int> b = stage_boundaries(n, q);
  check_memory(dpga_memory(used, lat, b, params, threads), request.max_memory_bytes,
               "dpga: stage tables, GA populations and their cost histories (generations)",
               "options.stage_population, options.stage_generations, options.max_states, "
               "options.max_targets (or the lattice's size)");
  const auto reach = detail::reach_to_target(lat);
  const detail::StageBounds bounds(problem);
  const detail::GaControl control{&deadline, {}};
  const StageContext ctx{lat,     bounds,  reach,   used,      params,
                         request, control, threads, lat.l_y(), detail::offset_count(lat)};

  std::vector<Boundary> boundary;
  StageTally tally;
  int stopped_stage = 0;  // first stage with a GA run cut short by the time limit (0: none)
  const nlohmann::json stages = run_stages(ctx, b, boundary, tally, stopped_stage, result.history);
  result.evaluations = tally.evaluations;
  result.details = {{"q", q},
                    {"boundaries", b},
                    {"stage_population", params.population},
                    {"stage_generations", params.generations},
                    {"run_budget", static_cast<long>(params.population) * params.generations},
                    {"screening", to_string(used.screening)},
                    {"ga_runs", tally.ga_runs},
                    {"stages", stages}};
  if (static_cast<int>(boundary.size()) != q + 1 || boundary.back().states().empty()) {
    result.status = PlanStatus::infeasible;
    result.message = diagnose_infeasible(problem);  // the DP's reason, from the model
    return result;
  }
  const std::vector<int> path = backtrack(boundary, b);
  result.nodes.resize(n);
  for (int k = 0; k < n; ++k) result.nodes[k] = lat.node(k, path[k]);
  result.own_cost = detail::path_cost(lat, path);
  result.status = stopped_stage > 0 ? PlanStatus::budget_exhausted : PlanStatus::solved;
  result.message = outcome_message(used, stopped_stage, tally.ga_runs, request.time_limit_s);
  return result;
}

}  // namespace uavplan
