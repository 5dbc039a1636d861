// The explicit planner list. Each entry turns a JSON options object into a configured planner.
#include "uavplan/planners/registry.hpp"

#include "uavplan/core/error.hpp"
#include "uavplan/planners/astar_planner.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/dpga_planner.hpp"
#include "uavplan/planners/ga_planner.hpp"

namespace uavplan {

namespace {

void reject_unknown(const nlohmann::json& options, const std::string& planner,
                    std::initializer_list<const char*> allowed) {
  if (!options.is_object()) {
    throw InputError("options", options.dump(), "planner options must be a JSON object");
  }
  for (const auto& [key, value] : options.items()) {
    bool ok = false;
    std::string list;
    for (const char* a : allowed) {
      ok = ok || key == a;
      list += list.empty() ? a : std::string(", ") + a;
    }
    if (!ok) {
      throw InputError("options." + key, value.dump(),
                       "not an option of planner '" + planner + "'" +
                           (list.empty() ? " (it has none)" : "; allowed: " + list));
    }
  }
}

}  // namespace

const std::vector<PlannerEntry>& planner_registry() {
  static const std::vector<PlannerEntry> entries = {
      {"astar",
       "exact best-first search over the DP's states, edges decided on demand (same optimum as "
       "dp, no edge tables)",
       [](const nlohmann::json& options) -> std::unique_ptr<Planner> {
         reject_unknown(options, "astar", {});
         return std::make_unique<AstarPlanner>(AstarOptions{});
       }},
      {"dp", "exact dynamic programming over the lattice (paper eq. 7-8, turn-aware state)",
       [](const nlohmann::json& options) -> std::unique_ptr<Planner> {
         reject_unknown(options, "dp", {});
         return std::make_unique<DpPlanner>(DpOptions{});
       }},
      {"ga", "genetic algorithm over whole lattice paths with elitism (paper IV.A.2, Theorem 1)",
       [](const nlohmann::json& options) -> std::unique_ptr<Planner> {
         reject_unknown(options, "ga",
                        {"population", "generations", "crossover_probability",
                         "mutation_probability", "tournament_size", "elites"});
         return std::make_unique<GaPlanner>(GaOptions::from_json(options));
       }},
      {"dpga", "dynamic programming over stage boundaries with GA stage segments (Algorithm 1)",
       [](const nlohmann::json& options) -> std::unique_ptr<Planner> {
         reject_unknown(options, "dpga",
                        {"q", "stage_population", "stage_generations", "crossover_probability",
                         "mutation_probability", "tournament_size", "elites", "equal_effort",
                         "population", "generations", "screening", "max_states", "max_targets"});
         return std::make_unique<DpgaPlanner>(DpgaOptions::from_json(options));
       }},
  };
  return entries;
}

std::unique_ptr<Planner> make_planner(const std::string& name, const nlohmann::json& options) {
  std::string known;
  for (const PlannerEntry& e : planner_registry()) {
    if (e.name == name) return e.make(options);
    known += known.empty() ? e.name : ", " + e.name;
  }
  throw InputError("algo", name, "unknown planner; known: " + known);
}

}  // namespace uavplan
