// The plan and evaluation reports (io/report.hpp): the text the command line prints, built from
// the problem, the result and the evaluator's re-check. Column sets and digits are part of the
// interface (scripts and the README's examples read them), so they change only on purpose.
#include "uavplan/io/report.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "uavplan/core/error.hpp"
#include "uavplan/geo/geo_frame.hpp"
#include "uavplan/geo/vertical_datum.hpp"
#include "uavplan/model/lattice.hpp"

namespace uavplan {

std::string text_table(const std::vector<std::string>& header,
                       const std::vector<std::vector<std::string>>& rows,
                       const std::string& align) {
  std::vector<std::size_t> width(header.size());
  for (std::size_t c = 0; c < header.size(); ++c) width[c] = header[c].size();
  for (const auto& row : rows) {
    for (std::size_t c = 0; c < row.size() && c < width.size(); ++c) {
      width[c] = std::max(width[c], row[c].size());
    }
  }
  std::string out;
  auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::size_t w = c < width.size() ? width[c] : cells[c].size();
      const std::string pad(w - cells[c].size(), ' ');
      if (c > 0) text += "  ";
      text += c < align.size() && align[c] == 'r' ? pad + cells[c] : cells[c] + pad;
    }
    while (!text.empty() && text.back() == ' ') text.pop_back();
    out += text + '\n';
  };
  line(header);
  for (const auto& row : rows) line(row);
  return out;
}

namespace {

// One report's inputs, borrowed for the call that formats it.
struct PlanView {
  const Problem& problem;
  const PlanResult& result;
  const RefineResult* refined;
  const PlanReportExtras& extras;
};
struct EvalView {
  const Problem& problem;
  const Evaluation& evaluation;
  const EvalSource& from;
};

// Geo scenarios: what the evaluator's source check measured (metres, over the source DEM itself)
// and what of the trajectory rests on no-data voids (and on which statement about their ground).
// label_width aligns with the caller.
std::string source_check(const Evaluation& e, const std::string& label, std::size_t label_width) {
  if (!e.source_checked) return "";
  auto pad = [&](const std::string& l) { return l + std::string(label_width - l.size(), ' '); };
  std::ostringstream out;
  out << pad(label + "source") << "min clearance "
      << format_fixed(e.source_min_clearance_km * 1e3, 2) << " m over the source DEM (every "
      << format_number(e.source_step_km * 1e3) << " m, " << e.source_samples
      << " samples); clearance rule "
      << (e.certified_rule ? "certified (whole segments)" : "sampled (docs/problem.md section 3)")
      << '\n';
  if (std::isfinite(e.source_excess_median_km)) {
    out << pad(label + "excess") << "median " << format_fixed(e.source_excess_median_km * 1e3, 2)
        << " m, max " << format_fixed(e.source_excess_max_km * 1e3, 2)
        << " m above the clearance over the source DEM (real cells, the same samples)\n";
  }
  out << pad(label + "nodata") << e.void_legs << " legs, " << e.void_samples
      << " samples over no-data voids (not counted in the figure above)";
  if (e.void_legs > 0) {
    out << "; largest void crossed " << e.largest_void_cells << " cells (~"
        << format_fixed(e.largest_void_m2, 0) << " m^2)";
    if (!e.void_statement.empty()) {
      out << "; they rely on " << e.void_statement << ", min clearance over that "
          << format_fixed(e.void_min_clearance_km * 1e3, 2) << " m";
    } else {
      out << "; their ground is unknown (no terrain.void_ground_max_m or "
             "terrain.void_rim_allowance_m)";
    }
  }
  out << '\n';
  if (e.dem_error_km > 0.0) {
    out << pad(label + "dem error") << format_number(e.dem_error_km * 1e3)
        << " m (constraints.dem_error_m) added to the clearance and taken off the ceiling\n";
  }
  if (e.flight_checked) {
    out << pad(label + "flight") << e.flight_assumption << "; " << e.corners_checked
        << " corners judged";
    if (e.corner_worst >= 0) {
      out << ", lowest corner " << format_fixed(e.corner_min_margin_km * 1e3, 2)
          << " m above the highest ground near it + clearance (node " << e.corner_worst << ")";
    }
    out << '\n';
  }
  if (e.ceiling_checked) {
    out << pad(label + "ceiling") << "max " << format_fixed(e.source_max_agl_km * 1e3, 2)
        << " m above the source DEM (real cells); ceiling " << format_fixed(e.max_agl_km * 1e3, 2)
        << " m above ground "
        << (e.ceiling_certified ? "proven over every whole segment" : "NOT proven everywhere")
        << '\n';
  }
  return out.str();
}

// Geo scenarios: what the DEM's heights and the mission's altitudes are above, and, when they
// differ, S and T as the mission states them.
std::string datum_line(const Problem& problem) {
  if (!problem.geo_frame() || !problem.scenario().geo) return "";
  const GeoSpec& g = *problem.scenario().geo;
  std::ostringstream out;
  if (g.vertical_datum == VerticalDatum::unstated) {
    return "datum     not stated (terrain.vertical_datum): heights and mission altitudes as the "
           "DEM gives them\n";
  }
  out << "datum     DEM heights above " << describe(g.vertical_datum);
  if (g.mission_datum() == g.vertical_datum) {
    out << "; mission altitudes the same\n";
    return out.str();
  }
  std::vector<double> lon(2), lat(2);
  const Vec3 ends[2] = {problem.start(), problem.target()};
  for (int i = 0; i < 2; ++i) problem.geo_frame()->to_geo(ends[i].x, ends[i].y, lon[i], lat[i]);
  const std::vector<double> shift = vertical_shift_m(g.vertical_datum, g.mission_datum(), lon, lat);
  out << "; mission altitudes above " << describe(g.mission_datum()) << " (" << kEgm96Grid
      << "): S " << format_fixed(ends[0].z * 1e3 + shift[0], 2) << " m, T "
      << format_fixed(ends[1].z * 1e3 + shift[1], 2) << " m (geoid height N "
      << format_fixed(g.mission_datum() == VerticalDatum::ellipsoid ? shift[0] : -shift[0], 2)
      << " m at S)\n";
  return out.str();
}

// The scenario, frame, lattice, seed and budget lines at the head of a plan report.
std::string plan_header(const PlanView& r) {
  const Problem& problem = r.problem;
  const Lattice& lat = problem.lattice_geometry();
  const LatticeStats& st = lat.stats();
  std::ostringstream out;
  out << "scenario  " << problem.scenario().name << " (" << problem.terrain().describe() << ")\n"
      << (problem.geo_frame() ? "frame     " + problem.geo_frame()->describe() + "\n"
                              : std::string())
      << datum_line(problem) << "lattice   n = " << problem.n() << ", l_y = " << problem.l_y()
      << ", l_z = " << problem.l_z() << "; " << st.nodes << " nodes, ";
  if (lat.has_tables()) {
    out << st.feasible_edges << " feasible edges of " << st.edges << " (" << st.pruned_edges
        << " off every S-T path, not evaluated); built in "
        << format_fixed(problem.lattice_build_seconds(), 3) << " s on " << r.extras.threads
        << (r.extras.threads == 1 ? " thread\n" : " threads\n");
  } else {
    out << lat.candidate_edges() << " candidate edges, decided on demand (no edge "
        << "tables); geometry built in " << format_fixed(problem.lattice_build_seconds(), 3)
        << " s\n";
  }
  out << "seed      " << r.result.seed << "\nbudget    " << r.result.evaluations << " evaluations; "
      << r.result.message << "\n\n";
  return out.str();
}

// One row per trajectory; "reported" marks the one the result file's top level, --csv and
// export carry.
std::string plan_table(const PlanView& r) {
  const PlanResult& result = r.result;
  // With no trajectory the evaluator's zeros are not measurements; show them as absent.
  const bool have = !result.nodes.empty();
  auto metric = [have](double v, int digits) { return have ? format_fixed(v, digits) : "-"; };
  auto row = [&](const std::string& trajectory, const Evaluation& e, std::size_t nodes,
                 double seconds) -> std::vector<std::string> {
    return {result.planner,
            trajectory,
            to_string(result.status),
            e.feasible ? "yes" : "no",
            metric(e.cost, 4),
            metric(e.length_km, 3),
            metric(e.max_turn_deg, 2),
            metric(e.max_climb_deg, 2),
            metric(e.min_clearance_km, 3),
            std::to_string(nodes),
            format_fixed(seconds, 3)};
  };
  std::vector<std::vector<std::string>> rows;
  rows.push_back(row(r.refined ? "lattice_path" : "lattice_path (reported)", result.evaluation,
                     result.nodes.size(), result.wall_seconds));
  if (r.refined) {
    rows.push_back(row("refined (reported)", r.refined->evaluation, r.refined->nodes.size(),
                       r.refined->wall_seconds));
  }
  return text_table({"planner", "trajectory", "status", "feasible", "cost", "length_km",
                     "max_turn_deg", "max_climb_deg", "min_clearance_km", "nodes", "time_s"},
                    rows, "llllrrrrrrr");
}

std::string refine_lines(const RefineResult& r) {
  std::ostringstream out;
  out << "\nrefined   cost " << format_fixed(r.start_cost, 4) << " -> "
      << format_fixed(r.refined_cost, 4) << " (" << format_fixed(r.improvement_percent, 2)
      << " % lower), feasible " << (r.evaluation.feasible ? "yes" : "no") << " (sampled), "
      << (r.fine_sampled_feasible ? "yes" : "no") << " (0.01 km), certified "
      << to_string(r.certified_verdict)
      << " (min margin >= " << format_fixed(r.certified_min_margin_km, 6) << " km); "
      << r.iterations << " iterations, " << format_fixed(r.wall_seconds, 3) << " s\n";
  if (!r.evaluation.certified_note.empty()) {
    out << "          " << r.evaluation.certified_note << '\n';
  }
  out << source_check(r.evaluation, "r.", 10);
  return out.str();
}

std::string brief_plan(const PlanView& r) {
  const bool refined = r.refined != nullptr;
  const Evaluation& e = refined ? r.refined->evaluation : r.result.evaluation;
  const std::size_t nodes = refined ? r.refined->nodes.size() : r.result.nodes.size();
  const bool have = nodes > 0;
  std::ostringstream out;
  out << r.result.planner << (refined ? " + refine" : "") << ": " << to_string(r.result.status)
      << ", " << (e.feasible ? "feasible" : "infeasible") << ", cost "
      << (have ? format_fixed(e.cost, 4) : "-") << ", " << nodes << " nodes, "
      << r.result.evaluations << " evaluations, "
      << format_fixed(r.result.wall_seconds + (refined ? r.refined->wall_seconds : 0.0), 3) << " s";
  return out.str();
}

std::string full_plan(const PlanView& r) {
  std::string out = plan_header(r) + plan_table(r);
  if (!r.result.nodes.empty()) {
    const std::string check = source_check(r.result.evaluation, "", 10);
    out += "\n" + check;
  }
  if (r.refined) out += refine_lines(*r.refined);
  if (!r.extras.figures.empty()) {
    out += "\nfigures  ";
    for (std::size_t i = 0; i < r.extras.figures.size(); ++i)
      out += (i ? ", " : "") + r.extras.figures[i];
    out += '\n';
  }
  return out;
}

bool has_off_map(const Evaluation& e) {
  for (const Violation& v : e.violations) {
    if (v.kind == ConstraintKind::off_map) return true;
  }
  return false;
}

std::string point_text(const Vec3& p) {
  return "(" + format_number(p.x) + ", " + format_number(p.y) + ", " + format_number(p.z) + ")";
}

// The metric lines of an evaluation. With a node off the map the evaluator stops before the
// segments: the segment metrics were not measured, and printing its zeros would read as
// measurements.
std::string eval_metrics(const Evaluation& e) {
  const bool off_map = has_off_map(e);
  auto metric = [off_map](double v, int digits) {
    return off_map ? std::string("n/a (a node is off the map)") : format_fixed(v, digits);
  };
  std::ostringstream out;
  out << "feasible          " << (e.feasible ? "yes" : "no") << '\n'
      << "cost              " << format_fixed(e.cost, 4)
      << (e.feasible ? ""
                     : " (eq. 4 sum ignoring the violations: " + format_fixed(e.raw_cost, 4) + ")")
      << '\n'
      << "length_km         " << metric(e.length_km, 3) << '\n'
      << "min_segment_km    " << metric(e.min_segment_km, 3) << '\n'
      << "max_turn_deg      " << metric(e.max_turn_deg, 2) << '\n'
      << "max_climb_deg     " << metric(e.max_climb_deg, 2) << '\n'
      << "min_clearance_km  " << metric(e.min_clearance_km, 3) << '\n'
      << "altitude_km       " << format_fixed(e.min_altitude_km, 3) << " .. "
      << format_fixed(e.max_altitude_km, 3) << '\n'
      << "samples_checked   " << e.samples_checked << '\n'
      << "violations        " << e.violations.size() << '\n';
  return out.str();
}

// Lower bound over every point of every segment (model/certified.hpp); the verdict above it
// stays the problem statement's sampled one.
std::string certified_lines(const Evaluation& e) {
  if (!e.certified_checked) return "";
  std::ostringstream out;
  out << "certified         " << to_string(e.certified_verdict)
      << ": min margin >= " << format_number(e.certified_min_margin_km) << " km (attained "
      << format_number(e.certified_attained_margin_km) << " km on segment "
      << e.certified_worst_segment << " at t = " << format_fixed(e.certified_worst_t, 6) << "; "
      << e.certified_evaluations << " terrain evaluations)\n";
  if (!e.certified_note.empty()) out << "certified_note    " << e.certified_note << '\n';
  return out.str();
}

std::string violation_table(const Evaluation& e) {
  if (e.violations.empty()) return "";
  std::vector<std::vector<std::string>> rows;
  for (const Violation& v : e.violations) {
    rows.push_back({to_string(v.kind), std::to_string(v.index),
                    v.sample >= 0 ? std::to_string(v.sample) : "-", format_number(v.value),
                    format_number(v.limit), v.message});
  }
  return "\n" +
         text_table({"kind", "index", "sample", "value", "limit", "message"}, rows, "lrrrrl");
}

std::string brief_eval(const EvalView& r) {
  const Evaluation& e = r.evaluation;
  std::string out = (e.feasible ? "feasible, cost " : "infeasible, eq. 4 sum ") +
                    format_fixed(e.feasible ? e.cost : e.raw_cost, 4) + ", " +
                    std::to_string(r.from.nodes) + " nodes, " +
                    std::to_string(e.violations.size()) + " violations";
  if (!e.violations.empty()) {
    // Each kind once, in the order the evaluator found them.
    std::vector<std::string> kinds;
    for (const Violation& v : e.violations) {
      if (std::find(kinds.begin(), kinds.end(), to_string(v.kind)) == kinds.end()) {
        kinds.emplace_back(to_string(v.kind));
      }
    }
    std::string list;
    for (const std::string& k : kinds) list += (list.empty() ? "" : ", ") + k;
    out += " (" + list + ")";
  }
  return out;
}

std::string full_eval(const EvalView& r) {
  const Problem& problem = r.problem;
  std::ostringstream out;
  out << "scenario          " << problem.scenario().name << " (" << problem.terrain().describe()
      << ")\n"
      << "endpoints         S = " << point_text(problem.start())
      << ", T = " << point_text(problem.target()) << '\n'
      << "trajectory        " << printable(r.from.source, 200) << " (" << r.from.format << "), "
      << r.from.nodes << " nodes\n";
  for (const std::string& note : r.from.notes) out << "note              " << note << '\n';
  out << eval_metrics(r.evaluation) << source_check(r.evaluation, "", 18)
      << certified_lines(r.evaluation) << violation_table(r.evaluation);
  return out.str();
}

}  // namespace

std::string brief_report(const Problem& problem, const PlanResult& result,
                         const PlanReportExtras& extras) {
  return brief_plan({problem, result, extras.refined ? &*extras.refined : nullptr, extras});
}

std::string full_report(const Problem& problem, const PlanResult& result,
                        const PlanReportExtras& extras) {
  return full_plan({problem, result, extras.refined ? &*extras.refined : nullptr, extras});
}

std::string brief_report(const Problem& problem, const Evaluation& evaluation,
                         const EvalSource& source) {
  return brief_eval({problem, evaluation, source});
}

std::string full_report(const Problem& problem, const Evaluation& evaluation,
                        const EvalSource& source) {
  return full_eval({problem, evaluation, source});
}

}  // namespace uavplan
