// The `ga` planner: one run of the segment GA (detail/segment_ga.hpp) over the whole trajectory,
// from S to T. The initial population is drawn by random forward walks restricted to the states
// (node, incoming row offset) from which T is still reachable, computed once by a backward
// boolean pass over the lattice tables; so every individual is feasible from the start and the
// operators keep it so. Its random stream is derive_seed(seed, {0, 0}): stage 0, run 0, the same
// stream DPGA gives its single run when q = 1, which makes DPGA(q = 1) this GA exactly.
#include "uavplan/planners/ga_planner.hpp"

#include "planners/detail/options_json.hpp"
#include "planners/detail/segment_ga.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/core/timer.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

namespace {

void check(bool ok, const char* field, double value, const char* rule) {
  if (!ok) throw InputError(std::string("options.") + field, format_number(value), rule);
}

}  // namespace

void GaOptions::validate() const {
  check(population >= 2, "population", population, "must be >= 2");
  check(generations >= 0, "generations", generations, "must be >= 0");
  check(crossover_probability >= 0.0 && crossover_probability <= 1.0, "crossover_probability",
        crossover_probability, "must be in [0, 1]");
  check(mutation_probability >= 0.0 && mutation_probability <= 1.0, "mutation_probability",
        mutation_probability, "must be in [0, 1]");
  check(tournament_size >= 1 && tournament_size <= population, "tournament_size", tournament_size,
        "must be in [1, population]");
  check(elites >= 1 && elites < population, "elites", elites,
        "must be in [1, population - 1] (elitism keeps the best, Theorem 1)");
}

nlohmann::json GaOptions::to_json() const {
  return {{"population", population},
          {"generations", generations},
          {"crossover_probability", crossover_probability},
          {"mutation_probability", mutation_probability},
          {"tournament_size", tournament_size},
          {"elites", elites}};
}

GaOptions GaOptions::from_json(const nlohmann::json& j) {
  GaOptions o;
  detail::read_option(j, "population", o.population);
  detail::read_option(j, "generations", o.generations);
  detail::read_option(j, "crossover_probability", o.crossover_probability);
  detail::read_option(j, "mutation_probability", o.mutation_probability);
  detail::read_option(j, "tournament_size", o.tournament_size);
  detail::read_option(j, "elites", o.elites);
  o.validate();
  return o;
}

PlanResult GaPlanner::plan(const Problem& problem, const PlanRequest& request) const {
  Stopwatch watch;
  PlanResult result = make_result(*this, request);
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  const detail::ReachMask mask(lat, 0, n - 1, {0}, nullptr);
  detail::GaParams params{
      options_.population,           options_.generations,     options_.crossover_probability,
      options_.mutation_probability, options_.tournament_size, options_.elites};
  detail::Segment seg;
  seg.k0 = 0;
  seg.k1 = n - 1;
  seg.a0 = lat.l_y();
  const detail::SegmentResult r = detail::run_segment_ga(
      lat, seg, mask, nullptr, params, derive_seed(request.seed, {0, 0}), request.threads, false,
      detail::Deadline{&watch, request.time_limit_s});
  result.evaluations = r.evaluations;
  result.history = r.history;
  result.details = {{"population", options_.population},
                    {"generations", options_.generations},
                    {"budget", static_cast<long>(options_.population) * options_.generations}};
  if (!r.feasible) {
    result.status = PlanStatus::infeasible;
    result.message =
        "no feasible trajectory: no lattice path from S reaches T under the edge and turn limits";
    result.wall_seconds = watch.seconds();
    return result;
  }
  result.nodes.resize(n);
  for (int k = 0; k < n; ++k) result.nodes[k] = lat.node(k, r.path[k]);
  result.cost = detail::path_cost(lat, r.path);
  const int generations = static_cast<int>(r.history.size()) - 1;
  if (r.stopped) {
    result.status = PlanStatus::budget_exhausted;
    result.message = "time limit of " + format_number(request.time_limit_s) + " s reached after " +
                     std::to_string(generations) + " of " + std::to_string(options_.generations) +
                     " generations; the best trajectory found so far is returned";
  } else {
    result.status = PlanStatus::solved;
    result.message = "best of " + std::to_string(options_.generations) + " generations of " +
                     std::to_string(options_.population);
  }
  result.wall_seconds = watch.seconds();
  finalize_result(problem, result);
  return result;
}

}  // namespace uavplan
