// The genetic algorithm of paper section IV.A.2 over whole trajectories on the shared lattice:
// an individual is one lattice node per interior plane from S to T; tournament selection,
// one-point crossover at a feasible junction (probability p_c), one-node mutation within the
// limits of its neighbours (probability p_m), and elitism so the best is never lost (Theorem 1).
// Fitness is eq. 4 of docs/problem.md cost read from the lattice tables. Options and defaults are
// listed in docs/planners.md.
#pragma once

#include <vector>

#include "uavplan/planners/ga_operators.hpp"
#include "uavplan/planners/planner.hpp"

namespace uavplan {

struct GaOptions {
  int population = 100;         // M
  int generations = 200;        // N
  GaOperatorOptions operators;  // p_c, p_m, tournament, elites (flat keys in JSON)

  // Throws InputError("options.<field>", value, rule) on the first bad field.
  void validate() const;
  nlohmann::json to_json() const;
  // Defaults overridden by the keys present; throws InputError naming an unknown key.
  static GaOptions from_json(const nlohmann::json& j);
  // Every option: key, default, rule, help (the registry's and the CLI's list).
  static std::vector<OptionInfo> describe();
};

class GaPlanner final : public Planner {
 public:
  explicit GaPlanner(GaOptions options = {}) : options_(options) { options_.validate(); }
  std::string name() const override { return "ga"; }
  nlohmann::json options_json() const override { return options_.to_json(); }
  PlannerNeeds needs() const override {
    return {.lattice_tables = true, .seed = true, .threads = true};
  }
  const GaOptions& options() const { return options_; }

 protected:
  // history: best cost after the initial population and after each of the N generations.
  // evaluations: individuals scored. details: budget and generations run.
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override;

 private:
  GaOptions options_;
};

}  // namespace uavplan
