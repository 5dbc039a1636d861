// A plan's result as Python sees it (arrays, dicts, the problem it belongs to), refinement,
// mission export and the experiments' runner.
#include <cmath>
#include <limits>

#include "bindings.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/experiment/experiment.hpp"
#include "uavplan/experiment/ompl_log.hpp"
#include "uavplan/experiment/runner.hpp"
#include "uavplan/io/atomic_file.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/evaluator.hpp"

namespace uavplan::python {

namespace {

// The refinement's options from keyword arguments; an unknown key names the allowed ones.
RefineOptions refine_options(const py::kwargs& kwargs) {
  RefineOptions o;
  const std::vector<std::pair<const char*, double*>> reals = {
      {"sample_step_km", &o.sample_step_km},
      {"coarse_step_km", &o.coarse_step_km},
      {"screen_km", &o.screen_km},
      {"validation_step_km", &o.validation_step_km},
      {"relative_tolerance", &o.relative_tolerance},
      {"time_limit_s", &o.time_limit_s},
      {"angle_margin_deg", &o.angle_margin_deg}};
  const std::vector<std::pair<const char*, int*>> ints = {{"max_evaluations", &o.max_evaluations},
                                                          {"rounds", &o.rounds}};
  for (const auto& [key, value] : kwargs) {
    const std::string k = text(key);
    bool known = false;
    for (const auto& [name, member] : reals) {
      if (k == name) *member = value.cast<double>(), known = true;
    }
    for (const auto& [name, member] : ints) {
      if (k == name) *member = value.cast<int>(), known = true;
    }
    if (k == "move_x") o.move_x = value.cast<bool>(), known = true;
    if (!known) {
      std::string allowed = "move_x";
      for (const auto& r : reals) allowed += std::string(", ") + r.first;
      for (const auto& i : ints) allowed += std::string(", ") + i.first;
      throw InputError("refine." + k, text(value), "not a refinement option; allowed: " + allowed);
    }
  }
  o.validate();
  return o;
}

PyRefineResult refine_result(const PyPlanResult& r, const py::kwargs& kwargs) {
  const RefineOptions o = refine_options(kwargs);
  if (r.result.nodes.empty()) {
    throw InputError("result", to_string(r.result.status), "has no trajectory to refine");
  }
  py::gil_scoped_release release;
  return {r.problem, r.result, refine(*r.problem, r.result.nodes, o)};
}

MissionExportInfo export_to(const nlohmann::json& result, const std::string& path,
                            const std::string& format, const std::string& altitude,
                            bool allow_infeasible) {
  MissionExportOptions o;
  if (altitude == "relative") {
    o.altitude = MissionAltitude::relative;
  } else if (altitude != "amsl") {
    throw InputError("altitude", altitude, "must be amsl or relative");
  }
  o.allow_infeasible = allow_infeasible;
  return export_mission(result, "result", parse_mission_format(format), path, o);
}

py::dict export_info(const MissionExportInfo& info) {
  return py::dict(py::arg("refusal") = info.refusal, py::arg("marked") = info.marked);
}

void bind_plan_result(py::module_& m) {
  py::class_<PyPlanResult>(m, "PlanResult",
                           "A planner's result, re-checked by the evaluator (its cost is the "
                           "evaluator's), with the problem it was planned on.")
      .def_property_readonly("planner", [](const PyPlanResult& r) { return r.result.planner; })
      .def_property_readonly(
          "status", [](const PyPlanResult& r) { return to_string(r.result.status); },
          "'solved', 'infeasible' or 'budget_exhausted'")
      .def_property_readonly("solved",
                             [](const PyPlanResult& r) {
                               return r.result.status == PlanStatus::solved &&
                                      r.result.evaluation.feasible;
                             })
      .def_property_readonly("message", [](const PyPlanResult& r) { return r.result.message; })
      .def_property_readonly(
          "cost", [](const PyPlanResult& r) { return r.result.cost(); },
          "eq. 4 of the evaluator on nodes; NaN without a trajectory")
      .def_property_readonly("seed", [](const PyPlanResult& r) { return r.result.seed; })
      .def_property_readonly("evaluations",
                             [](const PyPlanResult& r) { return r.result.evaluations; })
      .def_property_readonly("wall_seconds",
                             [](const PyPlanResult& r) { return r.result.wall_seconds; })
      .def_property_readonly(
          "nodes", [](const PyPlanResult& r) { return nodes_array(r.result.nodes); },
          "(N, 3) array of x, y, z in km, S first")
      .def_property_readonly("history",
                             [](const PyPlanResult& r) {
                               return py::array_t<double>(
                                   static_cast<py::ssize_t>(r.result.history.size()),
                                   r.result.history.data());
                             })
      .def_property_readonly("options",
                             [](const PyPlanResult& r) { return from_json(r.result.options); })
      .def_property_readonly("details",
                             [](const PyPlanResult& r) { return from_json(r.result.details); })
      .def_property_readonly("evaluation",
                             [](const PyPlanResult& r) { return r.result.evaluation; })
      .def_property_readonly(
          "problem",
          [](const PyPlanResult& r) { return std::const_pointer_cast<Problem>(r.problem); })
      .def(
          "to_dict",
          [](const PyPlanResult& r) { return from_json(result_to_json(*r.problem, r.result)); },
          "The result file of `uavplan plan --out` as a dict.")
      .def("refine", &refine_result,
           "Continuous refinement of the trajectory (refine/refine.hpp); keyword arguments are "
           "RefineOptions fields (max_evaluations, rounds, time_limit_s, ...).")
      .def(
          "export",
          [](const PyPlanResult& r, const std::string& path, const std::string& format,
             const std::string& altitude, bool allow_infeasible) {
            return export_info(export_to(result_to_json(*r.problem, r.result), path, format,
                                         altitude, allow_infeasible));
          },
          py::arg("path"), py::arg("format") = "qgc", py::arg("altitude") = "amsl",
          py::arg("allow_infeasible") = false,
          "Writes the mission (geo scenarios): format qgc, wpl, kml, geojson or csv.");
}

void bind_refine_result(py::module_& m) {
  py::class_<PyRefineResult>(m, "RefineResult", "A refined trajectory, verified by the evaluator.")
      .def_property_readonly("nodes",
                             [](const PyRefineResult& r) { return nodes_array(r.refined.nodes); })
      .def_property_readonly("evaluation",
                             [](const PyRefineResult& r) { return r.refined.evaluation; })
      .def_property_readonly("start_cost",
                             [](const PyRefineResult& r) { return r.refined.start_cost; })
      .def_property_readonly("cost", [](const PyRefineResult& r) { return r.refined.refined_cost; })
      .def_property_readonly("improvement_percent",
                             [](const PyRefineResult& r) { return r.refined.improvement_percent; })
      .def_property_readonly(
          "certified_verdict",
          [](const PyRefineResult& r) { return to_string(r.refined.certified_verdict); })
      .def_property_readonly(
          "certified_min_margin_km",
          [](const PyRefineResult& r) { return r.refined.certified_min_margin_km; })
      .def_property_readonly("rejected", [](const PyRefineResult& r) { return r.refined.rejected; })
      .def_property_readonly("message", [](const PyRefineResult& r) { return r.refined.message; })
      .def(
          "to_dict",
          [](const PyRefineResult& r) {
            return from_json(result_to_json(*r.problem, r.planned, &r.refined));
          },
          "The result file of `uavplan plan --refine --out` as a dict.")
      .def(
          "export",
          [](const PyRefineResult& r, const std::string& path, const std::string& format,
             const std::string& altitude, bool allow_infeasible) {
            return export_info(export_to(result_to_json(*r.problem, r.planned, &r.refined), path,
                                         format, altitude, allow_infeasible));
          },
          py::arg("path"), py::arg("format") = "qgc", py::arg("altitude") = "amsl",
          py::arg("allow_infeasible") = false, "Writes the refined trajectory as a mission.");
}

void bind_runner(py::module_& m) {
  py::class_<PlanRunner>(m, "PlanRunner",
                         "One seeded run of a registry planner as the experiments make it.")
      .def(py::init<int, std::uint64_t>(), py::arg("threads") = 1, py::arg("max_memory_bytes") = 0)
      .def(
          "run",
          [](PlanRunner& runner, std::shared_ptr<Problem> problem, const std::string& algo,
             std::uint64_t seed, const py::dict& options, const std::string& label,
             double time_limit_s) {
            RunJob job{problem,
                       "python",
                       {algo, to_json(options), label.empty() ? algo : label},
                       0,
                       time_limit_s};
            const RunRecord rec =
                run_interruptible<RunRecord>(job.cancel, [&] { return runner.run(job, seed); });
            return PyPlanResult{problem, rec.result};
          },
          py::arg("problem"), py::arg("algo"), py::arg("seed") = 1, py::arg("options") = py::dict(),
          py::arg("label") = "", py::arg("time_limit_s") = std::numeric_limits<double>::infinity(),
          "Plans `problem` with the registry planner `algo` (made once per options, reused).");
}

// Runs collected from Python (PlanRunner.run or plan) into one OMPL benchmark log: the
// experiments' own writer (experiment/ompl_log.hpp), so Planner Arena and OMPL's
// ompl_benchmark_statistics.py read a Python study as they read `uavplan experiment`.
struct PyBenchmarkLog {
  OmplLogHeader header;
  std::vector<RunRecord> records;
};

void bind_benchmark_log(py::module_& m) {
  py::class_<PyBenchmarkLog>(
      m, "BenchmarkLog",
      "Results gathered into one OMPL benchmark log (the format of ompl::tools::Benchmark): "
      "add() each run, then write(path) or text(). Each (label, variant) is one OMPL planner.")
      .def(py::init([](const std::string& experiment, std::uint64_t seed,
                       const std::vector<std::string>& setup) {
             PyBenchmarkLog log;
             log.header.experiment = experiment;
             log.header.host = "python";
             log.header.seed = seed;
             log.header.setup = setup;
             log.header.setup.push_back("machine " + machine_description());
             log.header.time_limit_s = std::numeric_limits<double>::infinity();
             return log;
           }),
           py::arg("experiment") = "python", py::arg("seed") = 0,
           py::arg("setup") = std::vector<std::string>{})
      .def(
          "add",
          [](PyBenchmarkLog& log, const PyPlanResult& r, const std::string& label,
             const std::string& variant, int run) {
            RunRecord rec;
            rec.experiment = log.header.experiment;
            rec.variant = variant;
            rec.n = r.problem->n();
            rec.config = {r.result.planner, r.result.options,
                          label.empty() ? r.result.planner : label};
            rec.run = run < 0 ? static_cast<int>(log.records.size()) : run;
            rec.seed = r.result.seed;
            rec.result = r.result;
            rec.lattice_s = r.problem->lattice_build_seconds();
            log.records.push_back(std::move(rec));
            log.header.total_s += log.records.back().total_s();
          },
          py::arg("result"), py::arg("label") = "", py::arg("variant") = "python",
          py::arg("run") = -1,
          "Adds one PlanResult; label (default: the planner's name) and variant name its group.")
      .def("__len__", [](const PyBenchmarkLog& log) { return log.records.size(); })
      .def(
          "text",
          [](PyBenchmarkLog& log, const std::string& date) {
            log.header.date = date;
            return ompl_benchmark_log(log.header, log.records);
          },
          py::arg("date") = "1970-01-01T00:00:00Z", "The log as text.")
      .def(
          "write",
          [](PyBenchmarkLog& log, const std::string& path, const std::string& date) {
            log.header.date = date;
            write_file_atomic(path, ompl_benchmark_log(log.header, log.records));
          },
          py::arg("path"), py::arg("date") = "1970-01-01T00:00:00Z",
          "Writes the log (atomically: a temporary renamed into place).");
}

}  // namespace

void bind_results(py::module_& m) {
  bind_plan_result(m);
  bind_refine_result(m);
  bind_runner(m);
  bind_benchmark_log(m);
}

}  // namespace uavplan::python
