// The explicit planner list. Each entry turns a JSON options object into a configured planner.
#include "uavplan/planners/registry.hpp"

#include <algorithm>
#include <type_traits>

#include "uavplan/core/error.hpp"
#include "uavplan/planners/astar_planner.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/dpga_planner.hpp"
#include "uavplan/planners/ga_planner.hpp"

namespace uavplan {

namespace {

// The allowed keys are the planner's option table (PlannerEntry::options).
void reject_unknown(const nlohmann::json& options, const std::string& planner,
                    const std::vector<OptionInfo>& allowed) {
  if (!options.is_object()) {
    throw InputError("options", options.dump(), "planner options must be a JSON object");
  }
  std::string list;
  for (const OptionInfo& a : allowed) list += (list.empty() ? "" : ", ") + a.name;
  for (auto it = options.begin(); it != options.end(); ++it) {
    // Named, not a structured binding: clang 14 (the sanitizer build) cannot capture one.
    const std::string& key = it.key();
    const nlohmann::json& value = it.value();
    const bool ok = std::any_of(allowed.begin(), allowed.end(),
                                [&](const OptionInfo& a) { return a.name == key; });
    if (!ok) {
      throw InputError("options." + key, value.dump(),
                       "not an option of planner '" + planner + "'" +
                           (list.empty() ? " (it has none)" : "; allowed: " + list));
    }
  }
}

// An entry whose options are read by Options::from_json after the unknown keys are rejected.
template <class P, class Options>
PlannerEntry entry(std::string name, std::string summary, std::vector<OptionInfo> options) {
  PlannerEntry e{std::move(name), std::move(summary), std::move(options), {}};
  e.make = [name = e.name,
            allowed = e.options](const nlohmann::json& j) -> std::unique_ptr<Planner> {
    reject_unknown(j, name, allowed);
    if constexpr (std::is_empty_v<Options>) {
      return std::make_unique<P>(Options{});
    } else {
      return std::make_unique<P>(Options::from_json(j));
    }
  };
  return e;
}

}  // namespace

const std::vector<PlannerEntry>& planner_registry() {
  static const std::vector<PlannerEntry> entries = {
      entry<AstarPlanner, AstarOptions>(
          "astar",
          "exact best-first search over the DP's states, edges decided on demand (same optimum as "
          "dp, no edge tables)",
          {}),
      entry<DpPlanner, DpOptions>(
          "dp", "exact dynamic programming over the lattice (paper eq. 7-8, turn-aware state)", {}),
      entry<GaPlanner, GaOptions>(
          "ga", "genetic algorithm over whole lattice paths with elitism (paper IV.A.2, Theorem 1)",
          GaOptions::describe()),
      entry<DpgaPlanner, DpgaOptions>(
          "dpga", "dynamic programming over stage boundaries with GA stage segments (Algorithm 1)",
          DpgaOptions::describe()),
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
