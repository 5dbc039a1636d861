// The `ga` planner: one run of the segment GA (detail/segment_ga.hpp) over the whole trajectory,
// from S to T. The initial population is drawn by random forward walks restricted to the states
// (node, incoming row offset) from which T is still reachable, computed once by a backward
// boolean pass over the lattice tables; so every individual is feasible from the start and the
// operators keep it so. Its random stream is derive_seed(seed, {0, 0}): stage 0, run 0, the same
// stream DPGA gives its single run when q = 1, which makes DPGA(q = 1) this GA exactly.
#include "uavplan/planners/ga_planner.hpp"

#include "planners/detail/options_json.hpp"
#include "planners/detail/segment_ga.hpp"
#include "uavplan/core/budget.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/core/random.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"

namespace uavplan {

namespace {

const std::vector<detail::OptionField<GaOptions>>& fields() {
  static const std::vector<detail::OptionField<GaOptions>> table = [] {
    std::vector<detail::OptionField<GaOptions>> t = {
        {"population", &GaOptions::population, [](const GaOptions& o) { return o.population >= 2; },
         "must be >= 2", "M, individuals per generation"},
        {"generations", &GaOptions::generations,
         [](const GaOptions& o) { return o.generations >= 0; }, "must be >= 0",
         "N, generations after the initial population"},
    };
    for (auto& f : detail::operator_fields<GaOptions>()) t.push_back(f);
    return t;
  }();
  return table;
}

}  // namespace

int detail::operator_population(const GaOptions& o) { return o.population; }

void GaOptions::validate() const { detail::check_fields(fields(), *this); }

nlohmann::json GaOptions::to_json() const { return detail::write_fields(fields(), *this); }

GaOptions GaOptions::from_json(const nlohmann::json& j) {
  GaOptions o;
  detail::read_fields(fields(), j, o, "ga");
  o.validate();
  return o;
}

std::vector<OptionInfo> GaOptions::describe() { return detail::describe_fields(fields()); }

PlanStep GaPlanner::solve(const Problem& problem, const PlanRequest& request,
                          const Deadline& deadline) const {
  PlanStep result;
  const Lattice& lat = problem.lattice();
  const int n = lat.planes();
  // Before anything is allocated: the population and the reachability mask.
  check_memory(detail::segment_ga_memory(lat, options_.population, options_.generations, n, false)
                   .add(detail::reach_mask_memory(lat, 0, n - 1, 1)),
               request.max_memory_bytes,
               "ga: population (population x planes), cost history (2 x (generations + 1)) "
               "and reachability tables",
               "options.population, options.generations (or the lattice's size)");
  const detail::ReachMask mask(lat, 0, n - 1, {0}, nullptr);
  const detail::GaParams params{options_.operators, options_.population, options_.generations};
  detail::Segment seg;
  seg.k0 = 0;
  seg.k1 = n - 1;
  seg.a0 = lat.l_y();
  detail::GaControl control{&deadline, {}};
  if (request.progress) {
    const int total = options_.generations;
    control.on_generation = [&request, total](int g, double best) {
      request.progress(static_cast<double>(g) / std::max(1, total),
                       "ga: generation " + std::to_string(g) + " of " + std::to_string(total) +
                           ", best cost " + format_fixed(best, 4));
    };
  }
  const detail::SegmentResult r =
      detail::run_segment_ga(lat, seg, mask, nullptr, params, derive_seed(request.seed, {0, 0}),
                             request.threads, false, control);
  result.evaluations = r.evaluations;
  result.history = r.history;
  result.details = {{"population", options_.population},
                    {"generations", options_.generations},
                    {"budget", static_cast<long>(options_.population) * options_.generations}};
  if (!r.feasible) {
    result.status = PlanStatus::infeasible;
    result.message = diagnose_infeasible(problem);  // the DP's reason, from the model
    return result;
  }
  result.nodes.resize(n);
  for (int k = 0; k < n; ++k) result.nodes[k] = lat.node(k, r.path[k]);
  result.own_cost = detail::path_cost(lat, r.path);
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
  return result;
}

}  // namespace uavplan
