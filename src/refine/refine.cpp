// Refinement by nonlinear programming (NLopt). Variables: (y_k, z_k[, x_k]) of the interior
// nodes. Objective: eq. 4, f = sum w1 L_i^2 + w2 (z_i + z_{i+1}) / 2. Inequalities c <= 0:
// L_min - L_i, +-dz_i - tan(theta_2) h_i, cos(theta_1) - cos(turn_k), and per clearance point
// terrain(p) + clearance + delta_i - z(p) with delta_i = H (h_i / m_i)^2 / 8 (docs/refinement.md
// §3: with margin delta at points h_i / m_i apart, the curvature bound H proves the whole segment
// clear). Every gradient is in closed form (terrain gradients from Terrain::gradient). Candidate
// points are those satisfying every constraint as modelled; the best is accepted only after the
// evaluator (two sampling steps) and the certified check agree.
#include "uavplan/refine/refine.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/model/segment.hpp"
#include "uavplan/refine/refine_model.hpp"

namespace uavplan {

const char* to_string(RefineAlgorithm algorithm) {
  switch (algorithm) {
    case RefineAlgorithm::slsqp:
      return "slsqp";
    case RefineAlgorithm::mma:
      return "mma";
    case RefineAlgorithm::auglag:
      return "auglag";
  }
  return "?";
}

void RefineOptions::validate() const {
  if (max_evaluations < 1) {
    throw InputError("refine.max_evaluations", std::to_string(max_evaluations), "must be >= 1");
  }
  if (rounds < 1) throw InputError("refine.rounds", std::to_string(rounds), "must be >= 1");
  if (!(sample_step_km > 0.0) || !std::isfinite(sample_step_km)) {
    throw InputError("refine.sample_step_km", format_number(sample_step_km), "must be > 0");
  }
  if (!(coarse_step_km > 0.0) || !std::isfinite(coarse_step_km)) {
    throw InputError("refine.coarse_step_km", format_number(coarse_step_km), "must be > 0");
  }
  if (!(screen_km > 0.0)) {
    throw InputError("refine.screen_km", format_number(screen_km), "must be > 0 (inf: keep all)");
  }
  if (!(validation_step_km > 0.0) || !std::isfinite(validation_step_km)) {
    throw InputError("refine.validation_step_km", format_number(validation_step_km), "must be > 0");
  }
  if (!(relative_tolerance >= 0.0) || !std::isfinite(relative_tolerance)) {
    throw InputError("refine.relative_tolerance", format_number(relative_tolerance),
                     "must be >= 0 and finite");
  }
  if (!(time_limit_s > 0.0)) {
    throw InputError("refine.time_limit_s", format_number(time_limit_s), "must be > 0");
  }
  if (!(angle_margin_deg >= 0.0) || !std::isfinite(angle_margin_deg)) {
    throw InputError("refine.angle_margin_deg", format_number(angle_margin_deg),
                     "must be >= 0 degrees and finite");
  }
  if (!(trust_radius_km >= 0.0) || !std::isfinite(trust_radius_km)) {
    throw InputError("refine.trust_radius_km", format_number(trust_radius_km),
                     "must be >= 0 km and finite (0: two lattice rows)");
  }
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Candidate {
  double cost;
  Trajectory nodes;
};

struct Search {
  const RefineModel* model;
  std::vector<double> c;
  std::vector<Candidate> candidates;  // increasing order of discovery, decreasing cost
  Trajectory last;                    // the latest iterate (NLopt returns its best feasible one)
  double best = kInf;
  long evaluations = 0;
  const Stopwatch* watch;
  double time_limit_s;
};

double objective_cb(unsigned n, const double* v, double* grad, void* data) {
  auto* s = static_cast<Search*>(data);
  (void)n;
  const Trajectory t = s->model->unpack(v);
  const double f = s->model->objective(t, grad);
  s->last = t;
  ++s->evaluations;
  // Candidate test: every modelled constraint at this point (no Jacobian needed).
  if (f < s->best) {
    s->c.resize(s->model->constraints());
    if (s->model->constraints(t, s->c.data(), nullptr) <= RefineModel::kAccept) {
      s->best = f;
      s->candidates.push_back({f, t});
      if (s->candidates.size() > 64) s->candidates.erase(s->candidates.begin());
    }
  }
  return f;
}

void constraints_cb(unsigned m, double* result, unsigned n, const double* v, double* grad,
                    void* data) {
  auto* s = static_cast<Search*>(data);
  (void)m;
  (void)n;
  ++s->evaluations;
  s->model->constraints(s->model->unpack(v), result, grad);
}

struct Verdict {
  bool ok = false;
  Evaluation evaluation;
  bool fine = false;
};

// The three checks every accepted point passes: the problem statement's sampled rule at the
// scenario's step, the same at the validation step, and the certified check.
Verdict verify(const Problem& problem, const Trajectory& t, double validation_step_km) {
  Verdict v;
  EvaluateOptions opt;
  opt.certified = true;
  opt.certify.verdict_only = true;
  v.evaluation = evaluate(problem, t, opt);
  if (!v.evaluation.feasible || v.evaluation.certified_verdict != CertifiedVerdict::clear) {
    return v;
  }
  EvaluateOptions fine;
  fine.sampling_step_km = validation_step_km;
  v.fine = evaluate(problem, t, fine).feasible;
  v.ok = v.fine;
  return v;
}

nlopt::algorithm nlopt_algorithm(RefineAlgorithm a) {
  switch (a) {
    case RefineAlgorithm::slsqp:
      return nlopt::LD_SLSQP;
    case RefineAlgorithm::mma:
      return nlopt::LD_MMA;
    case RefineAlgorithm::auglag:
      return nlopt::AUGLAG;
  }
  return nlopt::LD_SLSQP;
}

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS:
      return "success";
    case nlopt::STOPVAL_REACHED:
      return "stopval reached";
    case nlopt::FTOL_REACHED:
      return "ftol reached";
    case nlopt::XTOL_REACHED:
      return "xtol reached";
    case nlopt::MAXEVAL_REACHED:
      return "max evaluations reached";
    case nlopt::MAXTIME_REACHED:
      return "time limit reached";
    case nlopt::ROUNDOFF_LIMITED:
      return "roundoff limited";
    case nlopt::FORCED_STOP:
      return "forced stop";
    default:
      return "failure";
  }
}

}  // namespace

namespace {

// The margin must leave every angle limit a positive room to fly in, and there must be an
// interior node to move.
void check_refine_inputs(const Problem& problem, const Trajectory& start,
                         const RefineOptions& options) {
  options.validate();
  const Constraints& c = problem.scenario().constraints;
  const std::pair<const char*, double> limits[] = {{"constraints.max_turn_deg", c.max_turn_deg},
                                                   {"constraints.max_climb_deg", c.max_climb_deg},
                                                   {"constraints.max_dive_deg", c.dive_deg()}};
  for (const auto& [key, limit] : limits) {
    if (!(options.angle_margin_deg < limit)) {
      throw InputError("refine.angle_margin_deg", format_number(options.angle_margin_deg),
                       std::string("must be smaller than every angle limit; ") + key + " = " +
                           format_number(limit));
    }
  }
  if (start.size() < 3) {
    throw InputError("refine.start", std::to_string(start.size()) + " nodes",
                     "a trajectory needs an interior node to refine");
  }
}

// What carries from one round to the next.
struct Rounds {
  Trajectory current;                   // where the next round starts
  double step_km;                       // the model's sample step
  double best_cost;                     // the best verified cost so far (never above the start's)
  double curvature;                     // the curvature margin's H over the whole map
  double r_min_km = 1.0;                // eq. 1's cone-point distance the bounds are taken at
  double trust_km = RefineModel::kInf;  // the round's trust radius (inf: none)
  std::ostringstream message;
};

// Each segment's H for a round from `base`: the terrain's bound over the box the segment can
// reach while its nodes stay within trust_km of the base (S and T do not move). Returns the
// global H for every segment when no local bound is smaller, so that such terrains keep the
// unrestricted rounds.
std::vector<double> segment_curvatures(const Terrain& terrain, const Trajectory& base,
                                       const Rounds& st, bool& local) {
  std::vector<double> h(base.size() - 1, st.curvature);
  local = false;
  if (!std::isfinite(st.trust_km)) return h;
  for (std::size_t i = 0; i + 1 < base.size(); ++i) {
    const Vec3& a = base[i];
    const Vec3& b = base[i + 1];
    const Extent box{std::min(a.x, b.x) - st.trust_km, std::max(a.x, b.x) + st.trust_km,
                     std::min(a.y, b.y) - st.trust_km, std::max(a.y, b.y) + st.trust_km};
    h[i] = std::min(st.curvature, terrain.piece_curvature_bound_in(box, st.r_min_km));
    local = local || h[i] < st.curvature;
  }
  if (!local) std::fill(h.begin(), h.end(), st.curvature);
  return h;
}

// The round's model around st.current: per-segment curvature inside a trust region where the
// terrain's local bounds are smaller than its global one, else the global bound everywhere.
RefineModel round_model(const Problem& problem, const RefineOptions& options, const Rounds& st,
                        double screen_km) {
  bool local = false;
  std::vector<double> h = segment_curvatures(problem.terrain(), st.current, st, local);
  return RefineModel(problem, st.current, options.move_x, st.step_km, std::move(h),
                     local ? st.trust_km : RefineModel::kInf, screen_km, options.angle_margin_deg);
}

// The NLopt solver of one round over the model's variables, bounds and constraints.
nlopt::opt make_solver(const RefineModel& model, const RefineOptions& options, Search& search,
                       const std::vector<double>& lo, const std::vector<double>& hi,
                       double remaining_s) {
  nlopt::opt opt(nlopt_algorithm(options.algorithm), model.variables());
  if (options.algorithm == RefineAlgorithm::auglag) {
    nlopt::opt local(nlopt::LD_LBFGS, model.variables());
    local.set_ftol_rel(options.relative_tolerance);
    opt.set_local_optimizer(local);
  }
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_min_objective(objective_cb, &search);
  opt.add_inequality_mconstraint(constraints_cb, &search,
                                 std::vector<double>(model.constraints(), 0.0));
  opt.set_ftol_rel(options.relative_tolerance);
  opt.set_xtol_rel(1e-12);
  opt.set_maxeval(options.max_evaluations);
  opt.set_maxtime(remaining_s);
  return opt;
}

// Accepts the cheapest candidate that passes every check and beats the best so far; returns
// whether one did, and points `rejected` at the first that failed verification.
bool accept_candidate(const Problem& problem, const RefineOptions& options, const Search& search,
                      Rounds& st, RefineResult& out, const Trajectory*& rejected) {
  for (auto it = search.candidates.rbegin(); it != search.candidates.rend(); ++it) {
    if (!(it->cost < st.best_cost)) break;
    const Verdict v = verify(problem, it->nodes, options.validation_step_km);
    out.evaluations += 3;
    if (v.ok && v.evaluation.cost < st.best_cost) {
      st.best_cost = v.evaluation.cost;
      out.nodes = it->nodes;
      return true;
    }
    if (!rejected) rejected = &it->nodes;
    ++out.rejected;
  }
  return false;
}

// Whether `t` satisfies the full (unscreened) model at the round's step.
bool full_model_holds(const Problem& problem, const Trajectory& t, const RefineOptions& options,
                      const Rounds& st) {
  bool local = false;
  const RefineModel full(
      problem, t, options.move_x, st.step_km, segment_curvatures(problem.terrain(), t, st, local),
      local ? st.trust_km : RefineModel::kInf, RefineModel::kInf, options.angle_margin_deg);
  std::vector<double> c(full.constraints());
  return full.constraints(t, c.data(), nullptr) <= RefineModel::kAccept;
}

// One round: solve the model around st.current, verify the candidates, decide the next step.
// Returns false when more rounds would gain nothing.
bool refine_round(const Problem& problem, const RefineOptions& options, const Stopwatch& watch,
                  int round, Rounds& st, RefineResult& out) {
  const double remaining = options.time_limit_s - watch.seconds();
  if (remaining <= 0.0) return false;
  ++out.rounds;
  const RefineModel model = round_model(problem, options, st, options.screen_km);
  // Only points strictly better than the best verified one are candidates.
  Search search{&model, {}, {}, st.current, st.best_cost, 0, &watch, options.time_limit_s};
  std::vector<double> lo, hi, x;
  model.bounds(lo, hi);
  nlopt::opt opt = make_solver(model, options, search, lo, hi, remaining);
  model.pack(st.current, x);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
  double f = 0.0;
  nlopt::result r = nlopt::FAILURE;
  try {
    r = opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    r = nlopt::ROUNDOFF_LIMITED;
  } catch (const std::runtime_error&) {
    r = nlopt::FAILURE;
  }
  const Trajectory last = search.last;
  out.iterations += opt.get_numevals();
  out.evaluations += search.evaluations;
  const double before = st.best_cost;
  const Trajectory* rejected = nullptr;
  const bool accepted = accept_candidate(problem, options, search, st, out, rejected);
  st.message << (round ? "; " : "") << "round " << round + 1 << " (sample step "
             << format_number(st.step_km) << " km, " << model.constraints()
             << " constraints): " << result_name(r) << ", " << opt.get_numevals()
             << " evaluations, "
             << (accepted ? "verified cost " + format_number(st.best_cost)
                          : std::string("no verified improvement"));
  if (accepted) {
    // The next round re-screens and re-places the points on the new segment lengths; stop
    // once a round gains (relatively) nothing.
    const bool coarse = st.step_km > options.sample_step_km;
    st.step_km = std::min(st.step_km, options.sample_step_km);
    if (!coarse && std::isfinite(before) &&
        before - st.best_cost <= 1e-7 * std::abs(st.best_cost)) {
      return false;
    }
    st.current = out.nodes;
    return true;
  }
  // The solver converged without finding a better point that satisfies the model; more rounds
  // would repeat it unless points were screened out (then re-screen at its end).
  if (search.candidates.empty() && r != nlopt::MAXEVAL_REACHED &&
      full_model_holds(problem, last, options, st)) {
    return false;
  }
  // Candidates satisfied the screened model but failed verification: either a screened-out
  // point (the full model says so) or a dip between the points (raster kinks, eq. 1 near the
  // origin), which denser points remove.
  if (rejected && full_model_holds(problem, *rejected, options, st)) st.step_km *= 0.5;
  st.current = last;
  return true;
}

// The reported evaluation: the problem statement's check with the certified minimum to full
// tolerance, the fine-step re-check, and the figures derived from them.
void finish_refinement(const Problem& problem, const RefineOptions& options, RefineResult& out) {
  EvaluateOptions final_options;
  final_options.certified = true;
  out.evaluation = evaluate(problem, out.nodes, final_options);
  EvaluateOptions fine;
  fine.sampling_step_km = options.validation_step_km;
  out.fine_sampled_feasible = evaluate(problem, out.nodes, fine).feasible;
  out.evaluations += 2;
  out.refined_cost = out.evaluation.feasible ? out.evaluation.cost : out.evaluation.raw_cost;
  out.improvement = out.start_feasible ? out.start_cost - out.refined_cost : 0.0;
  out.improvement_percent =
      out.start_feasible && out.start_cost != 0.0 ? 100.0 * out.improvement / out.start_cost : 0.0;
  out.certified_verdict = out.evaluation.certified_verdict;
  out.certified_min_margin_km = out.evaluation.certified_min_margin_km;
}

}  // namespace

RefineResult refine(const Problem& problem, const Trajectory& start, const RefineOptions& options) {
  check_refine_inputs(problem, start, options);
  Stopwatch watch;
  RefineResult out;
  const Terrain& terrain = problem.terrain();
  const bool ok_gradient = terrain.gradient(start[0].x, start[0].y).has_value();
  const Verdict v0 = verify(problem, start, options.validation_step_km);
  out.evaluations += 3;
  out.start_feasible = v0.ok;
  out.start_certified_verdict = v0.evaluation.certified_verdict;
  out.start_certified_note = v0.evaluation.certified_note;
  out.start_cost = v0.evaluation.raw_cost;
  out.nodes = start;
  Rounds st;
  // Never above the start: a start the problem statement accepts caps the cost even when the
  // certified check does not pass it (then only a verified point below its cost replaces it).
  st.best_cost = v0.evaluation.feasible ? v0.evaluation.cost : kInf;
  if (!ok_gradient) {
    st.message << "terrain has no gradient; not refined";
  } else {
    // r_min for eq. 1's curvature term f^2 / r: the start's closest approach to the origin,
    // halved to leave the nodes room (the certified check has the last word anyway).
    double r_min = kInf;
    for (const Vec3& p : start) r_min = std::min(r_min, std::hypot(p.x, p.y));
    // The sample margin's curvature (refine_model.hpp): a true bound for the analytic terrain,
    // the inside of the cells for a raster, 0 when the terrain declares nothing.
    st.r_min_km = std::clamp(0.5 * r_min, 1e-3, 1.0);
    st.curvature = terrain.piece_curvature_bound(st.r_min_km);
    st.trust_km = options.trust_radius_km > 0.0 ? options.trust_radius_km
                                                : 2.0 * problem.scenario().lattice.h_y_km;
    st.current = start;
    // The first round makes the big move on the coarse points (a QP over half the constraints);
    // the later ones settle on the fine points from there.
    st.step_km = std::max(options.coarse_step_km, options.sample_step_km);
    for (int round = 0; round < options.rounds; ++round) {
      if (!refine_round(problem, options, watch, round, st, out)) break;
    }
  }
  finish_refinement(problem, options, out);
  out.wall_seconds = watch.seconds();
  out.message = st.message.str();
  return out;
}

}  // namespace uavplan
