// The library's plan and evaluation reports (io/report.hpp) and the one mapping from an error
// to an exit code (core/error.hpp, exit_for). The command line prints these reports verbatim, so
// what is checked here is the text a user reads: the lines, the columns, the digits, and that an
// absent measurement shows as absent rather than as the evaluator's zero.
#include <gtest/gtest.h>

#include <filesystem>
#include <new>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "uavplan/core/error.hpp"
#include "uavplan/io/report.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/registry.hpp"
#include "uavplan/refine/refine.hpp"

namespace {

using namespace uavplan;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

bool has_line_starting(const std::string& text, const std::string& head) {
  for (const std::string& l : lines_of(text)) {
    if (l.starts_with(head)) return true;
  }
  return false;
}

const Problem& paper10() {
  static const Problem p = [] {
    Scenario s = Scenario::paper();
    s.lattice.n = 10;
    ProblemOptions o;
    o.lattice_tables = false;  // astar decides edges on demand
    return Problem::build(s, o);
  }();
  return p;
}

PlanResult plan_astar(const Problem& p) {
  PlanRequest r;
  r.seed = 1;
  r.threads = 1;
  return make_planner("astar")->plan(p, r);
}

TEST(TextTable, ColumnsFollowTheContentAndNumbersAlignRight) {
  const std::string t = text_table({"name", "v"}, {{"a", "1.5"}, {"longer", "10.25"}}, "lr");
  EXPECT_EQ(t,
            "name        v\n"
            "a         1.5\n"
            "longer  10.25\n");
  // A last text column leaves no trailing blanks.
  EXPECT_EQ(text_table({"k", "text"}, {{"x", ""}}, "ll"), "k  text\nx\n");
}

TEST(PlanReport, FullReportHasTheHeaderLinesAndOneRowForTheLatticePath) {
  const Problem& p = paper10();
  const PlanResult res = plan_astar(p);
  ASSERT_EQ(res.status, PlanStatus::solved);
  const std::string text = full_report(p, res, {std::nullopt, 1, {}});
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_GE(lines.size(), 7u);
  EXPECT_EQ(lines[0], "scenario  " + p.scenario().name + " (" + p.terrain().describe() + ")");
  EXPECT_TRUE(lines[1].starts_with("lattice   n = 10, l_y = 4, l_z = 4; ")) << lines[1];
  EXPECT_NE(lines[1].find("candidate edges, decided on demand"), std::string::npos);
  EXPECT_EQ(lines[2], "seed      1");
  EXPECT_EQ(lines[3],
            "budget    " + std::to_string(res.evaluations) + " evaluations; " + res.message);
  EXPECT_EQ(lines[4], "");
  EXPECT_TRUE(lines[5].starts_with("planner  trajectory               status  feasible"));
  // The row carries the evaluator's figures at the report's digits.
  const std::string& row = lines[6];
  EXPECT_TRUE(row.starts_with("astar    lattice_path (reported)  solved  yes")) << row;
  EXPECT_NE(row.find(" " + format_fixed(res.evaluation.cost, 4) + " "), std::string::npos);
  EXPECT_NE(row.find(" " + format_fixed(res.evaluation.length_km, 3) + " "), std::string::npos);
  EXPECT_FALSE(has_line_starting(text, "refined"));
  EXPECT_FALSE(has_line_starting(text, "figures"));
  // A paper scenario has no source DEM: no source lines.
  EXPECT_FALSE(has_line_starting(text, "source"));
}

TEST(PlanReport, WithoutATrajectoryTheMetricsAreAbsentNotZero) {
  const Problem& p = paper10();
  PlanResult res;
  res.planner = "dp";
  res.status = PlanStatus::infeasible;
  res.message = "no feasible trajectory: test";
  const std::string text = full_report(p, res, {std::nullopt, 2, {}});
  const std::vector<std::string> lines = lines_of(text);
  ASSERT_GE(lines.size(), 7u);
  EXPECT_EQ(lines[6],
            "dp       lattice_path (reported)  infeasible  no  "
            "         -          -             -              -                 -      0   0.000");
  EXPECT_EQ(brief_report(p, res, {std::nullopt, 2, {}}),
            "dp: infeasible, infeasible, cost -, 0 nodes, 0 evaluations, 0.000 s");
}

TEST(PlanReport, RefinedTrajectoryIsTheReportedRowAndHasItsLine) {
  const Problem& p = paper10();
  const PlanResult res = plan_astar(p);
  RefineResult r;
  r.nodes = res.nodes;
  r.evaluation = res.evaluation;
  r.start_cost = 460.0;
  r.refined_cost = 440.0;
  r.improvement_percent = 100.0 * 20.0 / 460.0;
  r.fine_sampled_feasible = true;
  r.certified_verdict = CertifiedVerdict::clear;
  r.certified_min_margin_km = 0.000375;
  r.iterations = 32;
  r.wall_seconds = 1.25;
  const std::string text = full_report(p, res, {r, 1, {"a.png", "a.svg"}});
  EXPECT_TRUE(has_line_starting(text, "astar    lattice_path        solved"));
  EXPECT_TRUE(has_line_starting(text, "astar    refined (reported)  solved"));
  EXPECT_NE(text.find("\nrefined   cost 460.0000 -> 440.0000 (4.35 % lower), feasible " +
                      std::string(res.evaluation.feasible ? "yes" : "no") +
                      " (sampled), yes (0.01 km), certified clear (min margin >= 0.000375 km); "
                      "32 iterations, 1.250 s\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("\nfigures  a.png, a.svg\n"), std::string::npos);
  EXPECT_TRUE(brief_report(p, res, {r, 1, {}}).starts_with("astar + refine: solved"));
}

TEST(EvalReport, OffMapNodeShowsUnmeasuredMetricsAsNotApplicable) {
  const Problem& p = paper10();
  Trajectory nodes = {p.start(), Vec3{50.0, 1.0e4, 1.0}, p.target()};
  const Evaluation e = evaluate(p, nodes);
  ASSERT_FALSE(e.feasible);
  const std::string text = full_report(p, e, EvalSource{"t.csv", "xyz", nodes.size(), {}});
  EXPECT_TRUE(has_line_starting(text, "trajectory        t.csv (xyz), 3 nodes"));
  EXPECT_TRUE(has_line_starting(text, "feasible          no"));
  EXPECT_TRUE(has_line_starting(text, "length_km         n/a (a node is off the map)"));
  EXPECT_NE(text.find("(eq. 4 sum ignoring the violations: "), std::string::npos);
  EXPECT_TRUE(has_line_starting(text, "kind     index  sample"));
  EXPECT_TRUE(has_line_starting(text, "off_map"));
  EXPECT_TRUE(brief_report(p, e, EvalSource{"t.csv", "xyz", nodes.size(), {}})
                  .starts_with("infeasible, eq. 4 sum "));
  EXPECT_NE(brief_report(p, e, EvalSource{"t.csv", "xyz", 3, {}}).find("(off_map"),
            std::string::npos);
}

TEST(EvalReport, FeasibleTrajectoryHasNoViolationTableAndEchoesNotes) {
  const Problem& p = paper10();
  const PlanResult res = plan_astar(p);
  const std::string text = full_report(
      p, res.evaluation, EvalSource{"m\x01.plan", "qgc", res.nodes.size(), {"skipped takeoff"}});
  EXPECT_TRUE(has_line_starting(text, "trajectory        m\\x01.plan (qgc), 10 nodes"));
  EXPECT_TRUE(has_line_starting(text, "note              skipped takeoff"));
  EXPECT_TRUE(has_line_starting(text, "cost              " + format_fixed(res.evaluation.cost, 4)));
  EXPECT_TRUE(has_line_starting(text, "violations        0"));
  EXPECT_FALSE(has_line_starting(text, "kind"));
  EXPECT_EQ(brief_report(p, res.evaluation, EvalSource{"x", "xyz", 10, {}}),
            "feasible, cost " + format_fixed(res.evaluation.cost, 4) + ", 10 nodes, 0 violations");
}

ErrorExit exit_of(const std::exception_ptr& e) { return exit_for(e); }

TEST(ExitFor, EachErrorKindHasItsOwnCode) {
  EXPECT_EQ(exit_of(std::make_exception_ptr(InputError("f", "v", "rule"))).code,
            ExitCode::bad_input);
  EXPECT_EQ(exit_of(std::make_exception_ptr(InputError("f", "v", "rule"))).message,
            "error: f: v: rule");
  EXPECT_EQ(exit_of(std::make_exception_ptr(IoError("out: disk full"))).code, ExitCode::io);
  EXPECT_EQ(exit_of(std::make_exception_ptr(ToolError("no matplotlib"))).code, ExitCode::tool);
  // A write the file system refuses is an output failure, not bad input and not a bug.
  const auto fs_error = std::filesystem::filesystem_error(
      "cannot create", std::make_error_code(std::errc::no_space_on_device));
  EXPECT_EQ(exit_of(std::make_exception_ptr(fs_error)).code, ExitCode::io);
  EXPECT_EQ(exit_of(std::make_exception_ptr(std::bad_alloc())).code, ExitCode::bad_input);
  const ErrorExit bug = exit_of(std::make_exception_ptr(std::logic_error("invariant")));
  EXPECT_EQ(bug.code, ExitCode::internal);
  EXPECT_EQ(bug.message, "internal error: invariant");
  EXPECT_EQ(exit_of(std::make_exception_ptr(42)).code, ExitCode::internal);
  EXPECT_EQ(static_cast<int>(ExitCode::io), 5);
  EXPECT_EQ(static_cast<int>(ExitCode::tool), 4);
}

}  // namespace
