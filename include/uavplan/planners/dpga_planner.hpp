// The dynamic programming-genetic algorithm of paper section IV.B and Algorithm 1: the n planes
// are split into q stages by eq. 11; a dynamic programme over the stage-boundary planes (eq. 8),
// whose state carries the incoming row offset so the turn across a boundary is exact, combines
// stage segments that the GA (the same code as the `ga` planner) plans between boundary nodes.
// Boundary nodes are screened before GA runs, either by the paper's non-inferior rule on
// (cost so far, best-trajectory-state value M of eq. 10) or by this project's lower-bound rule.
// q = 1 is the GA (same seed and budget give the same result); q = n - 1 is the exact DP.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "uavplan/planners/ga_planner.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/planners/screening.hpp"

namespace uavplan {

class Lattice;

// The stage GA's population M1 and generations N1 as a plan uses them.
struct StageGaSize {
  int population = 0;
  int generations = 0;
};

// The stage GA's operators (p_c, p_m, tournament, elites) are the GA's (`operators`).
struct DpgaOptions {
  int q = 4;  // stages (eq. 11); 1 <= q <= n - 1
  // M1 and N1 of each stage GA run; unset: sized from the lattice by stage_ga_size().
  std::optional<int> stage_population;
  std::optional<int> stage_generations;
  // eq. 18: when true, M1 = max(4, round(M / q)) and N1 = max(1, round(N * M / (q^2 * M1))),
  // so N1 * M1 = N * M / q^2 with (M, N) = (population, generations) below.
  bool equal_effort = false;
  int population = 100;   // M of the GA whose budget eq. 18 splits (equal_effort only)
  int generations = 200;  // N of that GA
  Screening screening = Screening::bound;
  int max_states = 4;           // boundary states kept as GA sources per stage
  int max_targets = 8;          // boundary nodes kept as GA targets per stage
  GaOperatorOptions operators;  // of every stage GA (flat keys in JSON)

  void validate() const;
  nlohmann::json to_json() const;
  static DpgaOptions from_json(const nlohmann::json& j);
  static std::vector<OptionInfo> describe();
  // The stage GA budget a plan on `lat` uses: eq. 18 when equal_effort, else the values given,
  // else the lattice rule of docs/planners.md (60 x 15 on the paper preset with q = 4).
  StageGaSize stage_ga_size(const Lattice& lat) const;
};

class DpgaPlanner final : public Planner {
 public:
  explicit DpgaPlanner(DpgaOptions options = {}) : options_(options) { options_.validate(); }
  std::string name() const override { return "dpga"; }
  nlohmann::json options_json() const override { return options_.to_json(); }
  PlannerNeeds needs() const override {
    return {.lattice_tables = true, .seed = true, .threads = true};
  }
  const DpgaOptions& options() const { return options_; }

 protected:
  // history: best boundary value f_k after each stage. evaluations: individuals scored over all
  // GA runs plus single edges scored by edge-only stages. details: stages, budgets, GA runs,
  // screening counts. Throws InputError("options.q", ...) when q does not fit the lattice.
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override;

 private:
  DpgaOptions options_;
};

}  // namespace uavplan
