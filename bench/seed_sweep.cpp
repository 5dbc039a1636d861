// The 100-seed measurement of docs/performance.md ("GA and DPGA"): builds the paper preset once,
// takes the DP optimum as the reference, then runs each planner configuration for seeds 1..S and
// reports how often it reaches the optimum (|cost - DP| <= 1e-9), the mean and worst gap in
// percent, the median wall time, mean evaluations and GA runs, and any run that is infeasible
// or below the optimum (a bug). The DP's median time is measured with and without the lattice
// build. Usage:
//   uavplan_seed_sweep [--seeds S] [--threads T] [--n N] [--config LABEL=ALGO:JSON]...
// With no --config, the configurations of docs/performance.md are run.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "uavplan/core/timer.hpp"
#include "uavplan/experiment/runner.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;

struct Config {
  std::string label, algo;
  nlohmann::json options;
};

struct Args {
  int seeds = 100, threads = 1, n = 20;
  std::vector<Config> configs;
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// LABEL=ALGO[:JSON]. The label may contain '='; the algorithm name is what follows the last '='
// before the options' ':'.
Config parse_config(const std::string& c) {
  const auto colon = c.find(':');
  const auto eq = c.rfind('=', colon == std::string::npos ? std::string::npos : colon);
  if (eq == std::string::npos) throw CLI::ValidationError("--config", "expected LABEL=ALGO[:JSON]");
  const std::string algo =
      c.substr(eq + 1, colon == std::string::npos ? std::string::npos : colon - eq - 1);
  return {c.substr(0, eq), algo,
          colon == std::string::npos ? nlohmann::json::object()
                                     : nlohmann::json::parse(c.substr(colon + 1))};
}

// The configurations of docs/performance.md ("GA and DPGA").
std::vector<Config> default_configs() {
  return {
      {"GA (default budget M=100, N=200)", "ga", nlohmann::json::object()},
      {"DPGA q=4 default (bound screening)", "dpga", {{"q", 4}}},
      {"DPGA q=4 default, paper screening", "dpga", {{"q", 4}, {"screening", "pareto"}}},
      {"DPGA q=4 equal effort (eq. 18)", "dpga", {{"q", 4}, {"equal_effort", true}}},
      {"DPGA q=4 equal effort, paper screening",
       "dpga",
       {{"q", 4}, {"equal_effort", true}, {"screening", "pareto"}}},
      {"DPGA q=4 60x10, 2 states x 4 targets",
       "dpga",
       {{"q", 4}, {"stage_generations", 10}, {"max_states", 2}, {"max_targets", 4}}},
  };
}

// The DP optimum and its median time over 21 runs, with and without the lattice build.
double dp_reference(const Scenario& scenario, const Args& args) {
  ProblemOptions build_options;
  build_options.threads = args.threads;
  std::vector<double> dp_total, dp_search;
  double opt = 0.0;
  auto dp = make_planner("dp");
  for (int r = 0; r < 21; ++r) {
    Stopwatch w;
    const Problem p = Problem::build(scenario, build_options);
    PlanRequest req;
    req.threads = args.threads;
    const PlanResult res = dp->plan(p, req);
    dp_total.push_back(w.seconds());
    dp_search.push_back(res.wall_seconds);
    opt = res.cost();
  }
  std::printf("paper preset, n = %d, %d seeds (1..%d), %d thread(s)\n", args.n, args.seeds,
              args.seeds, args.threads);
  std::printf(
      "DP optimum %.10f; DP median time %.2f ms with the lattice build, %.2f ms search only"
      " (21 runs)\n\n",
      opt, 1e3 * median(dp_total), 1e3 * median(dp_search));
  return opt;
}

// One configuration over seeds 1..S through the experiments' runner (the same planner
// construction and request as their runs); prints its row.
void sweep(const std::shared_ptr<const Problem>& problem, const Config& c, const Args& args,
           double opt) {
  PlanRunner runner(args.threads);
  int hits = 0, bugs = 0;
  double gap_sum = 0.0, gap_max = 0.0, evals = 0.0, runs = 0.0;
  std::vector<double> times;
  for (int s = 1; s <= args.seeds; ++s) {
    const RunRecord rec = runner.run({problem, "seeds", {c.algo, c.options, c.label}, s - 1},
                                     static_cast<std::uint64_t>(s));
    const PlanResult& r = rec.result;
    times.push_back(r.wall_seconds);
    evals += static_cast<double>(r.evaluations);
    if (r.details.contains("ga_runs")) runs += r.details["ga_runs"].get<double>();
    if (r.status != PlanStatus::solved || !r.evaluation.feasible || r.cost() < opt - 1e-9) {
      ++bugs;
      std::printf("  seed %d: status %s cost %.10f (exact optimum %.10f)\n", s, to_string(r.status),
                  r.cost(), opt);
      continue;
    }
    const double gap = 100.0 * (r.cost() - opt) / opt;
    if (std::abs(r.cost() - opt) <= 1e-9) ++hits;
    gap_sum += gap;
    gap_max = std::max(gap_max, gap);
  }
  std::printf("%-42s %5d/%-3d %10.3f %10.3f %11.2f %12.0f %8.0f %d\n", c.label.c_str(), hits,
              args.seeds, gap_sum / args.seeds, gap_max, 1e3 * median(times), evals / args.seeds,
              runs / args.seeds, bugs);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  std::vector<std::string> configs;
  CLI::App app{"GA and DPGA against the DP optimum over seeds 1..S on the paper preset"};
  app.add_option("--seeds", args.seeds, "seeds 1..S")->check(CLI::Range(1, 1000000));
  app.add_option("--threads", args.threads, "threads per run")->check(CLI::Range(1, 256));
  app.add_option("--n", args.n, "planes (lattice.n)")->check(CLI::Range(3, 100000));
  app.add_option("--config", configs,
                 "LABEL=ALGO[:JSON], repeatable; default: the set of "
                 "docs/performance.md");
  CLI11_PARSE(app, argc, argv);
  try {
    for (const std::string& c : configs) args.configs.push_back(parse_config(c));
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (args.configs.empty()) args.configs = default_configs();
  Scenario scenario = Scenario::paper();
  scenario.lattice.n = args.n;
  const double opt = dp_reference(scenario, args);
  ProblemOptions build_options;
  build_options.threads = args.threads;
  const auto problem = std::make_shared<const Problem>(Problem::build(scenario, build_options));
  std::printf("%-42s %9s %10s %10s %11s %12s %8s %s\n", "planner", "optimum", "mean gap%",
              "worst gap%", "median ms", "mean evals", "GA runs", "bugs");
  for (const Config& c : args.configs) sweep(problem, c, args, opt);
  return 0;
}
