// Every registered planner's result on the paper preset, compared bit for bit with results
// stored in tests/data/paper_results.json: the guard that lets the code be restructured without
// changing a single answer. Stored per planner and per n (10 and 20), seed 1, 1 and 2 threads:
// the nodes, the planner's cost, the evaluator's cost and the evaluation count. A change that is
// meant to alter results regenerates the file deliberately, and its commit says why:
//     UAVPLAN_STORE_RESULTS=tests/data/paper_results.json ./build/tests/test_stored_results
// (one run writes every entry; the file is written only when the variable is set).
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>

#include "test_util.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"

namespace {

using namespace uavplan;
using nlohmann::json;

const std::string kStored = UAVPLAN_STORED_RESULTS;

json run_entry(const std::string& planner, int n, int threads) {
  Scenario s = Scenario::paper();
  s.lattice.n = n;
  const Problem p = Problem::build(s);
  const PlanResult r = make_planner(planner)->plan(p, uavplan_test::plan_request(1, threads));
  json nodes = json::array();
  for (const auto& v : r.nodes) nodes.push_back({v.x, v.y, v.z});
  return {{"status", to_string(r.status)},
          {"nodes", nodes},
          {"cost", r.cost()},
          {"evaluated_cost", r.evaluation.cost},
          {"evaluations", r.evaluations}};
}

std::string key(const std::string& planner, int n) { return planner + "/n" + std::to_string(n); }

json load_stored() {
  std::ifstream in(kStored);
  if (!in) return json::object();
  return json::parse(in);
}

TEST(StoredResults, EveryPlannerOnThePaperPresetIsBitIdentical) {
  if (const char* out = std::getenv("UAVPLAN_STORE_RESULTS")) {
    json all = json::object();
    for (const auto& e : planner_registry())
      for (int n : {10, 20}) all[key(e.name, n)] = run_entry(e.name, n, 1);
    const std::string path = out;
    std::ofstream(path + ".tmp") << all.dump(1) << "\n";
    std::rename((path + ".tmp").c_str(), path.c_str());
    GTEST_SKIP() << "stored results written to " << path;
  }
  const json stored = load_stored();
  ASSERT_FALSE(stored.empty()) << "no stored results at " << kStored;
  for (const auto& e : planner_registry()) {
    for (int n : {10, 20}) {
      const std::string k = key(e.name, n);
      ASSERT_TRUE(stored.contains(k)) << k << " has no stored result: regenerate the file "
                                      << "(see the head of this test) and say why in the commit";
      for (int threads : {1, 2}) {
        const json got = run_entry(e.name, n, threads);
        const json& want = stored.at(k);
        SCOPED_TRACE(k + ", threads " + std::to_string(threads));
        EXPECT_EQ(got.at("status"), want.at("status"));
        // Exact comparison of doubles, on purpose: JSON numbers round-trip bit for bit.
        EXPECT_EQ(got.at("cost").get<double>(), want.at("cost").get<double>());
        EXPECT_EQ(got.at("evaluated_cost").get<double>(), want.at("evaluated_cost").get<double>());
        EXPECT_EQ(got.at("evaluations"), want.at("evaluations"));
        EXPECT_EQ(got.at("nodes"), want.at("nodes"));
      }
    }
  }
}

}  // namespace
