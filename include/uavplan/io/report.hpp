// Human-readable reports of a plan and of an evaluation, in the style of Ceres'
// Summary::BriefReport / FullReport: brief_report is one line for logs and progress, full_report
// is the text `uavplan plan` and `uavplan eval` print. They live in the library so that a program
// embedding uavplan prints what the command line prints, and so that the command line holds no
// report logic of its own. Every figure comes from the evaluator's re-check, never from the
// planner's own bookkeeping.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan {

// Columns aligned to their content, two spaces apart, trailing blanks removed; align holds one
// letter per column, 'l' for text and 'r' for numbers. One line per row, header first.
std::string text_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows, const std::string& align);

// What a plan report says beside the problem and the planner's result (values: the report
// borrows the problem and result only for the call). After refinement the refined trajectory
// is the reported one.
struct PlanReportExtras {
  std::optional<RefineResult> refined;
  int threads = 1;                   // the lattice build's threads, as the caller resolved them
  std::vector<std::string> figures;  // figure files written beside the result, if any
};

// "astar: solved, feasible, cost 460.0429, 10 nodes, 610 evaluations, 0.002 s" (the reported
// trajectory's cost and evaluation: the refined one when there is one).
std::string brief_report(const Problem& problem, const PlanResult& result,
                         const PlanReportExtras& extras = {});
// The scenario, frame, lattice, seed and budget lines, the table of the lattice path (and the
// refined trajectory), the source-DEM check of geo scenarios and the refinement's figures.
std::string full_report(const Problem& problem, const PlanResult& result,
                        const PlanReportExtras& extras = {});

// Where an evaluated trajectory came from, for its report.
struct EvalSource {
  std::string source;  // the trajectory's file name (echoed escaped) or another label
  std::string format;  // "xyz", "qgc", ... (to_string of a TrackFormat, mission_import.hpp)
  std::size_t nodes = 0;
  std::vector<std::string> notes;  // what a mission held but was not judged (a take-off item)
};

// "feasible, cost 460.0429, 10 nodes, 0 violations" or "infeasible: 2 violations (turn, ...)".
std::string brief_report(const Problem& problem, const Evaluation& evaluation,
                         const EvalSource& source);
// Every metric on its own line, the source-DEM and certified checks, one row per violation.
std::string full_report(const Problem& problem, const Evaluation& evaluation,
                        const EvalSource& source);

}  // namespace uavplan
