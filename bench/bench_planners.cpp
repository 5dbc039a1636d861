// Google Benchmark programs for the figures in docs/performance.md. "DP total" is the honest
// comparison with the paper's 11.68 s: it builds the lattice tables (terrain sampling, edge
// feasibility) and runs the DP, from the scenario, every iteration.
#include <benchmark/benchmark.h>

#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;

Scenario paper_with_n(int n) {
  Scenario s = Scenario::paper();
  s.lattice.n = n;
  return s;
}

void BM_TerrainHeight(benchmark::State& state) {
  const Scenario s = Scenario::paper();
  auto terrain = make_terrain(s);
  double x = 0.1, acc = 0.0;
  for (auto _ : state) {
    acc += terrain->height_km(x, 100.0 - x);
    x += 0.37;
    if (x > 100.0) x -= 100.0;
  }
  state.counters["checksum"] = acc;
}
BENCHMARK(BM_TerrainHeight);

// Scenario -> Problem (lattice tables) -> DP result: the DP's whole cost.
// Scenario -> Problem (lattice tables) -> DP result with or without the pruning of edges no S-T
// path can use (ProblemOptions::prune_unreachable; the result is the same).
void dp_total(benchmark::State& state, bool prune) {
  const Scenario s = paper_with_n(static_cast<int>(state.range(0)));
  ProblemOptions options;
  options.threads = static_cast<int>(state.range(1));
  options.prune_unreachable = prune;
  DpPlanner dp;
  double cost = 0.0;
  for (auto _ : state) {
    Problem p = Problem::build(s, options);
    PlanResult r = dp.plan(p, {});
    // DoNotOptimize on a double is miscompiled by GCC in libbenchmark 1.7 (google/benchmark
    // issue 903): keep the result alive through a pointer instead.
    benchmark::DoNotOptimize(r.nodes.data());
    cost = r.cost();
  }
  state.counters["cost"] = benchmark::Counter(cost);
}
void BM_DpTotal(benchmark::State& state) { dp_total(state, true); }
void BM_DpTotalUnpruned(benchmark::State& state) { dp_total(state, false); }
BENCHMARK(BM_DpTotal)
    ->ArgsProduct({{10, 20}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_DpTotalUnpruned)
    ->ArgsProduct({{20}, {1, 2}})
    ->ArgNames({"n", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The DP recursion alone on prebuilt tables.
void BM_DpSearchOnly(benchmark::State& state) {
  const Problem p = Problem::build(paper_with_n(static_cast<int>(state.range(0))));
  DpPlanner dp;
  for (auto _ : state) {
    PlanResult r = dp.plan(p, {});
    benchmark::DoNotOptimize(r.nodes.data());
  }
  state.counters["states"] = static_cast<double>(p.lattice().stats().nodes);
}
BENCHMARK(BM_DpSearchOnly)->Arg(10)->Arg(20)->ArgName("n")->Unit(benchmark::kMillisecond);

// What `uavplan.plan(uavplan.preset("paper", n=N), algo)` does from Python, in C++: the planner
// from the registry, the problem built with the tables it needs, the plan. The Python side of
// the comparison is scripts/measure/python_overhead.py (docs/performance.md).
void plan_from_scenario(benchmark::State& state, const char* algo) {
  const Scenario s = paper_with_n(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    const std::unique_ptr<Planner> planner = make_planner(algo);
    ProblemOptions options;
    options.lattice_tables = planner->needs_lattice_tables();
    const Problem p = Problem::build(s, options);
    PlanResult r = planner->plan(p, {});
    benchmark::DoNotOptimize(r.nodes.data());
  }
}
BENCHMARK_CAPTURE(plan_from_scenario, astar, "astar")
    ->Arg(10)
    ->Arg(20)
    ->ArgName("n")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(plan_from_scenario, dp, "dp")
    ->Arg(10)
    ->Arg(20)
    ->ArgName("n")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
