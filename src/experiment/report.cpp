// The experiment report (experiment/report.hpp): figures, warnings, summary.json and report.md.
// The header of report.md says what can and cannot be compared with the paper, so that no
// reader takes our km costs or our times for the paper's.
#include "experiment/report.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/core/version.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"

namespace uavplan::detail {

namespace fs = std::filesystem;
using nlohmann::json;

std::string fmt(double v, int digits) { return format_fixed(v, digits); }

std::string fmt_sig(double v, int significant) {
  if (!std::isfinite(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, std::fabs(v) >= 1e6 ? "%.*e" : "%.*g",
                std::fabs(v) >= 1e6 ? significant - 1 : significant, v);
  return buf;
}

std::string pct(double v, int digits) { return std::isfinite(v) ? fmt(v, digits) + " %" : "-"; }

std::string md_table(const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows) {
  std::string s = "|";
  for (const auto& h : header) s += " " + h + " |";
  s += "\n|";
  for (std::size_t i = 0; i < header.size(); ++i) s += " --- |";
  s += "\n";
  for (const auto& r : rows) {
    s += "|";
    for (const auto& c : r) s += " " + c + " |";
    s += "\n";
  }
  return s;
}

namespace {

// ", 7 x 6.9 in, text >= 8 pt": what the plot script measured on the figure it saved (its
// base.figure.json sidecar), so that the report states the size a journal will see.
std::string figure_size_note(const std::string& base) {
  std::ifstream in(base + ".figure.json");
  if (!in) return "";
  const nlohmann::json m = nlohmann::json::parse(in, nullptr, false);
  if (!m.is_object() || !m.contains("width_in") || !m["width_in"].is_number() ||
      !m.contains("height_in") || !m["height_in"].is_number() || !m.contains("min_font_pt") ||
      !m["min_font_pt"].is_number()) {
    return "";
  }
  return " (" + format_number(m["width_in"].get<double>()) + " x " +
         format_number(m["height_in"].get<double>()) +
         " in, text >= " + format_number(m["min_font_pt"].get<double>()) + " pt)";
}

}  // namespace

void ExperimentReport::plot(const std::string& script, const std::vector<std::string>& args,
                            const std::vector<std::string>& figures) {
  if (!plot_env_) return;
  // A failed figure must not cost the runs already made: note it, keep going, report it.
  try {
    run_plot_script(*plot_env_, script, args);
  } catch (const ToolError& e) {
    warnings_.push_back(e.what());
    return;
  }
  for (const std::string& f : figures) add_figures(figure_files(*plot_env_, f));
}

void ExperimentReport::add_figures(const std::vector<std::string>& paths) {
  for (const std::string& p : paths) figures_.push_back(p);
}

std::string ExperimentReport::figure_md(const std::string& base, const std::string& caption) const {
  if (!plot_env_) return "*(figure " + caption + " not drawn: run without --no-plots)*\n";
  const std::string rel = fs::relative(base + ".png", out_dir_).string();
  std::string links;
  for (const std::string& f : plot_env_->formats) {
    if (f == "png") continue;
    std::string upper = f;
    for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    links += " ([" + upper + "](" + fs::relative(base + "." + f, out_dir_).string() + "))";
  }
  return "![" + caption + "](" + rel + ")\n\n*" + caption + "*" + figure_size_note(base) + links +
         "\n";
}

void ExperimentReport::mark_interrupted(int signal_number, const std::string& experiment,
                                        std::size_t runs) {
  interrupted_by_ = signal_number;
  warnings_.push_back("interrupted by signal " + std::to_string(signal_number) +
                      (experiment.empty() ? "" : " during experiment `" + experiment + "`") +
                      " after " + std::to_string(runs) +
                      " runs. runs.csv holds every run completed before it; the sections below "
                      "are those of the experiments that finished.");
}

std::string ExperimentReport::report_text(const ExperimentOptions& options,
                                          const std::vector<std::string>& experiments,
                                          double wall_seconds) const {
  std::ostringstream md;
  std::string names;
  for (const std::string& e : experiments) names += (names.empty() ? "" : ", ") + e;
  md << "# uavplan experiments: " << names << (interrupted_by_ != 0 ? " (INTERRUPTED)" : "")
     << "\n\n"
     << "Reproduction of section V of \"3D Trajectory Planning of UAV Based on DPGA\" with "
        "uavplan "
     << uavplan_version() << ".\n\n"
     << "* Our machine: " << machine_description() << "; " << options.threads
     << (options.threads == 1 ? " thread" : " threads") << " per run, runs one at a time.\n"
     << "* Paper's machine: " << PaperNumbers::machine << ".\n"
     << "* Scenario: " << options.scenario_label << " (" << options.scenario.name << "); base seed "
     << options.seed << "; run i of every configuration uses the seed derive_seed(base, {i}).\n"
     << (options.timings
             ? "* Wall time of this report: " + fmt(wall_seconds, 1) + " s (measured).\n\n"
             : std::string("* Timings left out (--no-timings): every time below is "
                           "recorded as 0.\n\n"))
     << "**What can be compared.** The paper's values (37.51, 39.89, 37.64, ...) come from a "
        "normalisation of eq. 4 it does not give (docs/problem.md section 3); our costs are eq. 4 "
        "of docs/problem.md "
        "in km. Absolute values and absolute times (other machine, other code) cannot be "
        "compared; gaps to the optimum in percent, probabilities of reaching it, and time "
        "ratios can, and the tables set those side by side.\n\n"
     << "**Time accounting.** DP, GA and DPGA all read the same precomputed lattice tables "
        "(edges, costs, turn verdicts). `search` times are the planner alone; `incl. lattice` "
        "adds the one lattice build of that problem to every planner alike, which is what a "
        "user running one planner once pays.\n\n";
  for (const std::string& w : warnings_) md << "**Warning:** " << w << "\n\n";
  for (const std::string& s : sections_) md << s << "\n";
  md << "## Files\n\n"
     << "* `runs.csv`: one row per run: experiment, scenario, variant (which problem), n, "
        "planner, options (JSON as passed), run, seed, status, cost (eq. 4, empty when not "
        "solved), gap_pct (to the DP optimum of the same problem), optimal (1/0), evaluations, "
        "lattice_s (build of the shared lattice), wall_s (planner), total_s (sum).\n"
     << "* `summary.json`: every table of this report as data.\n"
     << "* `data/`: the inputs of the figures (terrain grids, trajectories with the terrain "
        "sampled under them, result JSON of the plotted runs).\n"
     << "* `figures/`: PNG and SVG, drawn by `scripts/plots/*.py` (matplotlib).\n";
  return md.str();
}

ExperimentOutput ExperimentReport::write(const ExperimentOptions& options,
                                         const std::vector<std::string>& experiments,
                                         double wall_seconds) const {
  ExperimentOutput out;
  out.runs_csv = (fs::path(out_dir_) / "runs.csv").string();
  out.summary_json = (fs::path(out_dir_) / "summary.json").string();
  out.report_md = (fs::path(out_dir_) / "report.md").string();
  out.wall_seconds = wall_seconds;
  json summary = {
      {"uavplan_version", uavplan_version()},
      {"machine", machine_description()},
      {"scenario", options.scenario_label},
      {"scenario_json", scenario_to_json(options.scenario)},
      {"seed", options.seed},
      {"threads", options.threads},
      {"runs_option", options.runs},
      {"interrupted_by_signal", interrupted_by_ != 0 ? json(interrupted_by_) : json(nullptr)},
      {"experiments", summary_},
      {"wall_seconds", wall_seconds}};
  write_json_file(out.summary_json, summary);
  out.summary = summary;
  write_file_atomic(out.report_md, report_text(options, experiments, wall_seconds));
  out.figures = figures_;
  out.warnings = warnings_;
  out.interrupted_by = interrupted_by_;
  return out;
}

}  // namespace uavplan::detail
