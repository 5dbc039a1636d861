// The contract checks of planners/contract.hpp. They judge a planner only through the registry
// and the model: the trajectory is re-evaluated here (not read from the planner's evaluation),
// the optimum is the DP's, the infeasibility reason is diagnose_infeasible's.
#include "uavplan/planners/contract.hpp"

#include <cmath>
#include <exception>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace uavplan {

namespace {

using Failures = std::vector<std::string>;

const Problem& paper_n10() {
  static const Problem p = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    return Problem::build(s);
  }();
  return p;
}

// A 6.5 km wall across the whole map at x = 50: above z_max = 6 there, so no trajectory exists.
const Problem& walled() {
  static const Problem p = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    s.threats.gaussian_peaks.push_back({6.5, 50.0, 50.0, 2.0, 1000.0});
    return Problem::build(s);
  }();
  return p;
}

PlanRequest request(std::uint64_t seed, int threads) {
  PlanRequest r;
  r.seed = seed;
  r.threads = threads;
  return r;
}

// Appends `what` when `ok` is false.
void expect(Failures& f, bool ok, const std::string& what) {
  if (!ok) f.push_back(what);
}

std::string num(double v) { return format_number(v); }

bool same_point(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// Equal, or both NaN (no trajectory either time).
bool same_cost(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

Failures solves(const std::string& name) {
  Failures f;
  const Problem& p = paper_n10();
  const double optimum = DpPlanner().plan(p, {}).cost();
  const PlanResult r = make_planner(name)->plan(p, request(3, 1));
  if (r.status != PlanStatus::solved) return {"not solved on the paper preset: " + r.message};
  expect(f, r.planner == name, "result names planner '" + r.planner + "'");
  if (static_cast<int>(r.nodes.size()) != p.n()) {
    return {std::to_string(r.nodes.size()) + " nodes, not one per plane (" + std::to_string(p.n()) +
            ")"};
  }
  expect(f, same_point(r.nodes.front(), p.start()), "the trajectory does not start at S");
  expect(f, same_point(r.nodes.back(), p.target()), "the trajectory does not end at T");
  const Evaluation e = evaluate(p, r.nodes);  // re-checked here, not read from the result
  expect(f, e.feasible,
         "the evaluator rejects the trajectory: " +
             (e.violations.empty() ? "" : e.violations.front().message));
  expect(f, r.cost() == e.cost,
         "reported cost " + num(r.cost()) + " is not the evaluator's " + num(e.cost));
  expect(f, r.cost() >= optimum - 1e-9,
         "cost " + num(r.cost()) + " below the exact optimum " + num(optimum));
  expect(f, r.evaluations > 0, "no evaluations counted");
  expect(f, r.seed == 3u, "seed " + std::to_string(r.seed) + " instead of the request's 3");
  expect(f, !r.message.empty(), "empty message");
  return f;
}

Failures same_seed_same_result(const std::string& name) {
  const PlanResult a = make_planner(name)->plan(paper_n10(), request(11, 1));
  const PlanResult b = make_planner(name)->plan(paper_n10(), request(11, 2));
  if (a.status != PlanStatus::solved || b.status != PlanStatus::solved) {
    return {"not solved with seed 11 on 1 and 2 threads"};
  }
  Failures f;
  expect(f, a.cost() == b.cost(),
         "cost " + num(a.cost()) + " on 1 thread, " + num(b.cost()) + " on 2");
  expect(f, a.evaluations == b.evaluations, "evaluations differ between 1 and 2 threads");
  bool same = a.nodes.size() == b.nodes.size();
  for (std::size_t i = 0; same && i < a.nodes.size(); ++i)
    same = same_point(a.nodes[i], b.nodes[i]);
  expect(f, same, "nodes differ between 1 and 2 threads");
  return f;
}

Failures progress(const std::string& name) {
  PlanRequest r = request(7, 1);
  std::vector<double> fractions;
  bool empty_what = false;
  r.progress = [&](double fraction, const std::string& what) {
    fractions.push_back(fraction);
    empty_what = empty_what || what.empty();
  };
  const PlanResult with = make_planner(name)->plan(paper_n10(), r);
  const PlanResult without = make_planner(name)->plan(paper_n10(), request(7, 1));
  if (fractions.empty()) return {"no progress reported"};
  Failures f;
  for (std::size_t i = 0; i < fractions.size(); ++i) {
    if (!(fractions[i] >= 0.0 && fractions[i] <= 1.0)) {
      f.push_back("fraction " + num(fractions[i]) + " outside [0, 1]");
    } else if (i > 0 && fractions[i] < fractions[i - 1]) {
      f.push_back("fraction decreases from " + num(fractions[i - 1]) + " to " + num(fractions[i]));
    }
  }
  expect(f, fractions.back() == 1.0, "last fraction " + num(fractions.back()) + ", not 1");
  expect(f, !empty_what, "a progress report without a description");
  expect(f,
         with.status == without.status && same_cost(with.cost(), without.cost()) &&
             with.evaluations == without.evaluations,
         "reporting progress changes the result");
  return f;
}

Failures time_limit(const std::string& name) {
  PlanRequest r = request(1, 1);
  r.time_limit_s = 1e-9;  // passes before any planner finishes its first step
  const PlanResult res = make_planner(name)->plan(paper_n10(), r);
  Failures f;
  expect(f, res.status == PlanStatus::budget_exhausted,
         std::string("status ") + to_string(res.status) + " under a 1e-9 s limit");
  expect(f, res.message.find("time limit") != std::string::npos,
         "message without \"time limit\": " + res.message);
  if (!res.nodes.empty()) {
    expect(f, evaluate(paper_n10(), res.nodes).feasible, "the trajectory returned is infeasible");
  }
  return f;
}

Failures infeasible(const std::string& name) {
  const PlanResult r = make_planner(name)->plan(walled(), request(1, 1));
  Failures f;
  expect(f, r.status == PlanStatus::infeasible,
         std::string("status ") + to_string(r.status) + " on a walled-off map");
  expect(f, r.nodes.empty() || !r.evaluation.feasible, "a feasible trajectory through a wall");
  // The model's precise reason (model/diagnosis.hpp), the DP's own.
  const std::string reason = diagnose_infeasible(walled());
  expect(f, r.message == reason,
         "message \"" + r.message + "\", not the model's \"" + reason + "\"");
  return f;
}

Failures unknown_option(const std::string& name) {
  try {
    make_planner(name, {{"no_such_option", 1}});
  } catch (const InputError& e) {
    const std::string m = e.what();
    Failures f;
    expect(f, m.find("no_such_option") != std::string::npos, "message does not name the key: " + m);
    expect(f,
           m.find("allowed: ") != std::string::npos || m.find("(it has none)") != std::string::npos,
           "message does not list the allowed keys: " + m);
    return f;
  }
  return {"accepted an unknown option"};
}

Failures cancel(const std::string& name) {
  PlanRequest r = request(1, 1);
  int after_trip = -1;  // progress reports after the token was tripped
  r.progress = [&](double, const std::string&) {
    if (after_trip < 0) r.cancel.cancel();  // trips the token the planner holds a copy of
    ++after_trip;
  };
  try {
    make_planner(name)->plan(paper_n10(), r);
  } catch (const CancelledError&) {
    Failures f;
    // One report may be under way when the token trips; a planner that polls the deadline
    // between its steps stops before a second.
    expect(f, after_trip <= 1, std::to_string(after_trip) + " progress reports after cancel()");
    return f;
  }
  return {"a plan cancelled from its first progress report did not throw CancelledError"};
}

}  // namespace

const std::vector<ContractCheck>& planner_contract_checks() {
  static const std::vector<ContractCheck> checks = {
      {"solves", "solves the paper preset; S..T, accepted by the evaluator at its cost, >= DP",
       solves},
      {"same_seed_same_result", "seed 11 on 1 and 2 threads gives the same result",
       same_seed_same_result},
      {"progress", "progress in [0, 1], non-decreasing, ending at 1; changes nothing", progress},
      {"time_limit", "a 1e-9 s limit is budget_exhausted with \"time limit\" in the message",
       time_limit},
      {"infeasible", "a walled-off map is infeasible with diagnose_infeasible's message",
       infeasible},
      {"unknown_option", "an unknown option is an InputError naming it and the allowed keys",
       unknown_option},
      {"cancel", "a tripped token stops the plan with CancelledError within one step", cancel},
  };
  return checks;
}

std::vector<std::string> check_planner_contract(const std::string& planner) {
  std::vector<std::string> out;
  for (const ContractCheck& c : planner_contract_checks()) {
    try {
      for (const std::string& f : c.run(planner)) out.push_back(c.name + ": " + f);
    } catch (const std::exception& e) {
      out.push_back(c.name + ": threw " + e.what());
    }
  }
  return out;
}

}  // namespace uavplan
