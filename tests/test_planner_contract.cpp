// The contract every planner of the registry keeps, whatever its algorithm (the shape of OMPL's
// planner test), as the library states it (planners/contract.hpp): every check on every
// registered planner, one test each, so a new entry is tested without editing this file. The
// checks themselves are tested here too: a planner that breaks one part of the contract must
// fail exactly that check.
#include <gtest/gtest.h>

#include <chrono>
#include <limits>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/astar_planner.hpp"
#include "uavplan/planners/contract.hpp"
#include "uavplan/planners/dp_planner.hpp"
#include "uavplan/planners/dpga_planner.hpp"
#include "uavplan/planners/ga_planner.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;

std::string joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

class PlannerContract : public ::testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(PlannerContract, Holds) {
  const auto& [planner, check] = GetParam();
  for (const ContractCheck& c : planner_contract_checks()) {
    if (c.name == check) {
      const std::vector<std::string> failures = c.run(planner);
      EXPECT_TRUE(failures.empty()) << c.rule << ":\n" << joined(failures);
      return;
    }
  }
  FAIL() << "no check " << check;
}

std::vector<std::tuple<std::string, std::string>> cases() {
  std::vector<std::tuple<std::string, std::string>> out;
  for (const PlannerEntry& e : planner_registry()) {
    for (const ContractCheck& c : planner_contract_checks()) out.emplace_back(e.name, c.name);
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(AllRegistered, PlannerContract, ::testing::ValuesIn(cases()),
                         [](const auto& info) {
                           return std::get<0>(info.param) + "_" + std::get<1>(info.param);
                         });

// The DP with one fault switched on, registered under a name of its own.
enum class Fault { ignores_deadline, wrong_reason };

class FaultyDp final : public Planner {
 public:
  explicit FaultyDp(Fault fault) : fault_(fault) {}
  std::string name() const override {
    return fault_ == Fault::ignores_deadline ? "faulty_deadline" : "faulty_reason";
  }
  nlohmann::json options_json() const override { return nlohmann::json::object(); }

 protected:
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline&) const override {
    PlanRequest unlimited = request;
    unlimited.time_limit_s = std::numeric_limits<double>::infinity();
    unlimited.cancel = CancelToken{};  // a token of its own: the caller's is never seen
    PlanStep r = as_step(DpPlanner().plan(problem, unlimited));
    if (fault_ == Fault::wrong_reason && r.status == PlanStatus::infeasible) {
      r.message = "no path";
    }
    return r;
  }

 private:
  Fault fault_;
};

std::vector<std::string> failed_checks(const std::string& planner) {
  std::vector<std::string> names;
  for (const std::string& f : check_planner_contract(planner)) {
    const std::string check = f.substr(0, f.find(':'));
    if (names.empty() || names.back() != check) names.push_back(check);  // one per check
  }
  return names;
}

TEST(PlannerContractChecks, CatchAPlannerThatIgnoresItsDeadlineAndToken) {
  register_planner({"faulty_deadline", "test", {}, [](const nlohmann::json&) {
                      return std::make_unique<FaultyDp>(Fault::ignores_deadline);
                    }});
  const std::vector<std::string> failed = failed_checks("faulty_deadline");
  unregister_planner("faulty_deadline");
  EXPECT_EQ(failed, (std::vector<std::string>{"time_limit", "cancel"})) << joined(failed);
}

TEST(PlannerContractChecks, CatchAPlannerWithItsOwnInfeasibilityReason) {
  register_planner({"faulty_reason", "test", {}, [](const nlohmann::json&) {
                      return std::make_unique<FaultyDp>(Fault::wrong_reason);
                    }});
  const std::vector<std::string> failed = failed_checks("faulty_reason");
  unregister_planner("faulty_reason");
  // Its own token hides the caller's, so the cancel check fails too.
  EXPECT_EQ(failed, (std::vector<std::string>{"time_limit", "infeasible", "cancel"}))
      << joined(failed);
}

TEST(PlannerRegistry, RegisteredPlannersAreMadeByNameAndRefuseUnknownKeys) {
  register_planner({"dp_copy", "the DP again", {}, [](const nlohmann::json&) {
                      return std::make_unique<DpPlanner>();
                    }});
  EXPECT_THROW(make_planner("dp_copy"), std::logic_error);  // it builds "dp", not "dp_copy"
  EXPECT_THROW(
      register_planner({"dp_copy",
                        "twice",
                        {},
                        [](const nlohmann::json&) { return std::make_unique<DpPlanner>(); }}),
      InputError);
  EXPECT_TRUE(unregister_planner("dp_copy"));
  EXPECT_FALSE(unregister_planner("dp"));  // a built-in stays
  EXPECT_THROW(
      register_planner({"Bad Name",
                        "",
                        {},
                        [](const nlohmann::json&) { return std::make_unique<DpPlanner>(); }}),
      InputError);
  try {
    make_planner("ga", {{"populaton", 5}});
    FAIL() << "a misspelt key was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "options.populaton: 5: not an option of planner 'ga'; allowed: population, "
              "generations, crossover_probability, mutation_probability, tournament_size, "
              "elites");
  }
  // from_json itself refuses it, not only the registry in front of it.
  EXPECT_THROW(GaOptions::from_json({{"populaton", 5}}), InputError);
}

// Each built-in options struct refuses a misspelt key itself, not only behind the registry: the
// key and the allowed ones (or that there are none) are in the message.
template <class Options>
std::string from_json_error() {
  try {
    Options::from_json({{"no_such_key", 1}});
  } catch (const InputError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(PlannerOptions, EveryFromJsonRefusesAnUnknownKeyNamingTheAllowedOnes) {
  EXPECT_EQ(from_json_error<AstarOptions>(),
            "options.no_such_key: 1: not an option of planner 'astar' (it has none)");
  EXPECT_EQ(from_json_error<DpOptions>(),
            "options.no_such_key: 1: not an option of planner 'dp' (it has none)");
  EXPECT_EQ(from_json_error<GaOptions>(),
            "options.no_such_key: 1: not an option of planner 'ga'; allowed: population, "
            "generations, crossover_probability, mutation_probability, tournament_size, elites");
  const std::string dpga = from_json_error<DpgaOptions>();
  EXPECT_EQ(dpga.rfind("options.no_such_key: 1: not an option of planner 'dpga'; allowed: ", 0), 0u)
      << dpga;
  std::string allowed;
  for (const OptionInfo& o : DpgaOptions::describe())
    allowed += (allowed.empty() ? "" : ", ") + o.name;
  EXPECT_NE(dpga.find(allowed), std::string::npos) << dpga;
}

// A long GA (10^6 generations) cancelled from another thread after 50 ms returns well within a
// second; so does the build of a lattice of 40 times the paper's nodes.
TEST(Cancellation, AnotherThreadStopsALongPlanAndALatticeBuild) {
  Scenario s = Scenario::paper();
  s.lattice.n = 10;
  const Problem p = Problem::build(s);
  GaOptions o;
  o.generations = 1000000;  // far more than fit in the time the test allows
  PlanRequest r;
  std::thread trip([token = r.cancel] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    token.cancel();
  });
  const Deadline clock;
  EXPECT_THROW(GaPlanner(o).plan(p, r), CancelledError);
  trip.join();
  EXPECT_LT(clock.elapsed_s(), 1.0);

  s.lattice.n.reset();
  s.lattice.h_y_km = 0.25;  // 40 times the paper's nodes: 0.7 s to build, measured
  s.lattice.h_z_km = 0.025;
  ProblemOptions po;
  std::thread trip2([token = po.cancel] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    token.cancel();
  });
  const Deadline clock2;
  EXPECT_THROW(Problem::build(s, po), CancelledError);
  trip2.join();
  EXPECT_LT(clock2.elapsed_s(), 1.0);
}

}  // namespace
