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
#include "uavplan/io/result_json.hpp"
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

// The three checks every accepted point passes: the spec's sampled rule at the scenario's step,
// the same at the validation step, and the certified check.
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

nlohmann::json refine_result_to_json(const RefineResult& r) {
  nlohmann::json nodes = nlohmann::json::array();
  for (const Vec3& p : r.nodes) nodes.push_back({p.x, p.y, p.z});
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"start_feasible", r.start_feasible},
          {"start_cost", num(r.start_cost)},
          {"start_certified_verdict", to_string(r.start_certified_verdict)},
          {"start_certified_note", r.start_certified_note},
          {"refined_cost", num(r.refined_cost)},
          {"improvement", num(r.improvement)},
          {"improvement_percent", num(r.improvement_percent)},
          {"iterations", r.iterations},
          {"evaluations", r.evaluations},
          {"rounds", r.rounds},
          {"rejected_candidates", r.rejected},
          {"wall_seconds", r.wall_seconds},
          {"fine_sampled_feasible", r.fine_sampled_feasible},
          {"certified_verdict", to_string(r.certified_verdict)},
          {"certified_min_margin_km", num(r.certified_min_margin_km)},
          {"message", r.message},
          {"evaluation", evaluation_to_json(r.evaluation)},
          {"nodes", nodes}};
}

RefineResult refine(const Problem& problem, const Trajectory& start, const RefineOptions& options) {
  options.validate();
  {
    // The margin must leave every angle limit a positive room to fly in.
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
  }
  if (start.size() < 3) {
    throw InputError("refine.start", std::to_string(start.size()) + " nodes",
                     "a trajectory needs an interior node to refine");
  }
  Stopwatch watch;
  RefineResult out;
  const Terrain& terrain = problem.terrain();
  bool ok_gradient = true;
  {
    double gx, gy;
    ok_gradient = terrain.gradient(start[0].x, start[0].y, gx, gy);
  }
  const Verdict v0 = verify(problem, start, options.validation_step_km);
  out.evaluations += 3;
  out.start_feasible = v0.ok;
  out.start_certified_verdict = v0.evaluation.certified_verdict;
  out.start_certified_note = v0.evaluation.certified_note;
  out.start_cost = v0.evaluation.raw_cost;
  out.nodes = start;
  // Never above the start: a start the spec accepts caps the cost even when the certified check
  // does not pass it (then only a verified point below its cost replaces it).
  double best_cost = v0.evaluation.feasible ? v0.evaluation.cost : kInf;
  std::ostringstream msg;
  if (!ok_gradient) {
    msg << "terrain has no gradient; not refined";
  } else {
    // r_min for eq. 1's curvature term f^2 / r: the start's closest approach to the origin,
    // halved to leave the nodes room (the certified check has the last word anyway).
    double r_min = kInf;
    for (const Vec3& p : start) r_min = std::min(r_min, std::hypot(p.x, p.y));
    r_min = std::clamp(0.5 * r_min, 1e-3, 1.0);
    // The sample margin's curvature (refine_model.hpp): a true bound for the analytic terrain,
    // the inside of the cells for a raster, 0 when the terrain declares nothing.
    const double curvature = terrain.piece_curvature_bound(r_min);
    Trajectory current = start;
    // The first round makes the big move on the coarse points (a QP over half the constraints);
    // the later ones settle on the fine points from there.
    double step = std::max(options.coarse_step_km, options.sample_step_km);
    for (int round = 0; round < options.rounds; ++round) {
      const double remaining = options.time_limit_s - watch.seconds();
      if (remaining <= 0.0) break;
      ++out.rounds;
      const RefineModel model(problem, current, options.move_x, step, curvature, options.screen_km,
                              options.angle_margin_deg);
      nlopt::opt opt(nlopt_algorithm(options.algorithm), model.variables());
      if (options.algorithm == RefineAlgorithm::auglag) {
        nlopt::opt local(nlopt::LD_LBFGS, model.variables());
        local.set_ftol_rel(options.relative_tolerance);
        opt.set_local_optimizer(local);
      }
      std::vector<double> lo, hi, x;
      model.bounds(lo, hi);
      model.pack(current, x);
      for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
      opt.set_lower_bounds(lo);
      opt.set_upper_bounds(hi);
      // Only points strictly better than the best verified one are candidates.
      Search search{&model, {}, {}, current, best_cost, 0, &watch, options.time_limit_s};
      opt.set_min_objective(objective_cb, &search);
      opt.add_inequality_mconstraint(constraints_cb, &search,
                                     std::vector<double>(model.constraints(), 0.0));
      opt.set_ftol_rel(options.relative_tolerance);
      opt.set_xtol_rel(1e-12);
      opt.set_maxeval(options.max_evaluations);
      opt.set_maxtime(remaining);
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
      // Accept the cheapest candidate that passes every check and beats the best so far.
      const double before = best_cost;
      bool accepted = false;
      const Trajectory* rejected = nullptr;
      for (auto it = search.candidates.rbegin(); it != search.candidates.rend(); ++it) {
        if (!(it->cost < best_cost)) break;
        const Verdict v = verify(problem, it->nodes, options.validation_step_km);
        out.evaluations += 3;
        if (v.ok && v.evaluation.cost < best_cost) {
          best_cost = v.evaluation.cost;
          out.nodes = it->nodes;
          accepted = true;
          break;
        }
        if (!rejected) rejected = &it->nodes;
        ++out.rejected;
      }
      msg << (round ? "; " : "") << "round " << round + 1 << " (sample step " << format_number(step)
          << " km, " << model.constraints() << " constraints): " << result_name(r) << ", "
          << opt.get_numevals() << " evaluations, "
          << (accepted ? "verified cost " + format_number(best_cost)
                       : std::string("no verified improvement"));
      if (accepted) {
        // The next round re-screens and re-places the points on the new segment lengths; stop
        // once a round gains (relatively) nothing.
        const bool coarse = step > options.sample_step_km;
        step = std::min(step, options.sample_step_km);
        if (!coarse && std::isfinite(before) && before - best_cost <= 1e-7 * std::abs(best_cost)) {
          break;
        }
        current = out.nodes;
        continue;
      }
      if (search.candidates.empty() && r != nlopt::MAXEVAL_REACHED) {
        // The solver converged without finding a better point that satisfies the model; more
        // rounds would repeat it unless points were screened out (then re-screen at its end).
        const RefineModel full(problem, last, options.move_x, step, curvature, RefineModel::kInf,
                               options.angle_margin_deg);
        std::vector<double> c(full.constraints());
        if (full.constraints(last, c.data(), nullptr) <= RefineModel::kAccept) break;
      }
      if (rejected) {
        // Candidates satisfied the screened model but failed verification: either a screened-
        // out point (the full model says so) or a dip between the points (raster kinks, eq. 1
        // near the origin), which denser points remove.
        const RefineModel full(problem, *rejected, options.move_x, step, curvature,
                               RefineModel::kInf, options.angle_margin_deg);
        std::vector<double> c(full.constraints());
        if (full.constraints(*rejected, c.data(), nullptr) <= RefineModel::kAccept) step *= 0.5;
      }
      current = last;
    }
  }
  // The reported evaluation: the spec's check with the certified minimum to full tolerance.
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
  out.wall_seconds = watch.seconds();
  out.message = msg.str();
  return out;
}

}  // namespace uavplan
