// plan(), its result, the evaluator, refinement, mission export, the runner, the registry's list
// and the contract checks. A plan builds the problem (when given a scenario) and plans with the
// GIL released (run_interruptible: on the calling thread, Ctrl-C trips the request's token).
#include <cmath>

#include "bindings.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/experiment/runner.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/planners/contract.hpp"
#include "uavplan/planners/registry.hpp"

namespace uavplan::python {

namespace {

// A Python callable as the library's progress callback. Held by a shared_ptr whose deleter takes
// the GIL, so the library may copy the callback on any thread.
std::function<void(double, const std::string&)> progress_of(const py::object& callback) {
  if (callback.is_none()) return {};
  std::shared_ptr<py::object> held(new py::object(callback), [](py::object* o) {
    py::gil_scoped_acquire gil;
    delete o;
  });
  return [held](double fraction, const std::string& what) {
    py::gil_scoped_acquire gil;
    (*held)(fraction, what);
  };
}

std::shared_ptr<const Problem> problem_of(const py::object& target) {
  if (py::isinstance<Problem>(target)) return target.cast<std::shared_ptr<Problem>>();
  return nullptr;
}

PyPlanResult plan(const py::object& target, const std::string& algo, std::uint64_t seed,
                  int threads, double time_limit_s, std::uint64_t max_memory_bytes,
                  bool certified_edges, std::shared_ptr<Terrain> terrain,
                  const py::object& progress, const py::dict& options) {
  // With the GIL: a planner written in Python is built by its Python factory.
  const std::unique_ptr<Planner> planner = make_planner(algo, to_json(options));
  PlanRequest request;
  request.seed = seed;
  request.threads = threads;
  request.time_limit_s = time_limit_s;
  request.max_memory_bytes = max_memory_bytes;
  request.progress = progress_of(progress);
  std::shared_ptr<const Problem> given = problem_of(target);
  std::optional<Scenario> scenario;
  if (!given) scenario = target.cast<Scenario>();
  return run_interruptible<PyPlanResult>(request.cancel, [&] {
    std::shared_ptr<const Problem> problem = given;
    if (!problem) {  // as `uavplan plan` builds it
      ProblemOptions o;
      o.threads = threads;
      o.certified_edges = certified_edges;
      o.lattice_tables = planner->needs_lattice_tables();
      o.max_memory_bytes = max_memory_bytes;
      o.cancel = request.cancel;
      problem = std::make_shared<Problem>(terrain ? Problem::build(*scenario, terrain, o)
                                                  : Problem::build(*scenario, o));
    }
    return PyPlanResult{problem, planner->plan(*problem, request)};
  });
}

Evaluation evaluate_nodes(const Problem& problem, const py::handle& nodes, bool certified,
                          double sampling_step_km) {
  EvaluateOptions o;
  o.certified = certified;
  o.sampling_step_km = sampling_step_km;
  o.keep_samples = true;
  const Trajectory t = nodes_from(nodes);
  py::gil_scoped_release release;
  return evaluate(problem, t, o);
}

py::array_t<double> samples_array(const Evaluation& e) {
  py::array_t<double> out({static_cast<py::ssize_t>(e.samples.size()), py::ssize_t{6}});
  auto a = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < e.samples.size(); ++i) {
    const ClearanceSample& s = e.samples[i];
    const double row[6] = {double(s.segment), double(s.sample), s.x_km, s.y_km, s.z_km,
                           s.ground_km};
    for (int c = 0; c < 6; ++c) a(i, c) = row[c];
  }
  return out;
}

py::array_t<double> clearance_array(const Evaluation& e) {
  py::array_t<double> out(static_cast<py::ssize_t>(e.samples.size()));
  auto a = out.mutable_unchecked<1>();
  for (std::size_t i = 0; i < e.samples.size(); ++i) {
    a(i) = e.samples[i].z_km - e.samples[i].ground_km;
  }
  return out;
}

void bind_evaluation(py::module_& m) {
  py::class_<Evaluation>(m, "Evaluation",
                         "The evaluator's verdict on a trajectory (docs/problem.md section 3).")
      .def_readonly("feasible", &Evaluation::feasible)
      .def_readonly("cost", &Evaluation::cost, "eq. 4; NaN when infeasible")
      .def_readonly("raw_cost", &Evaluation::raw_cost)
      .def_readonly("length_km", &Evaluation::length_km)
      .def_readonly("max_turn_deg", &Evaluation::max_turn_deg)
      .def_readonly("max_climb_deg", &Evaluation::max_climb_deg)
      .def_readonly("min_clearance_km", &Evaluation::min_clearance_km)
      .def_readonly("samples_checked", &Evaluation::samples_checked)
      .def_property_readonly("violations",
                             [](const Evaluation& e) {
                               std::vector<std::string> out;
                               for (const Violation& v : e.violations) out.push_back(v.message);
                               return out;
                             })
      .def_readonly("certified_checked", &Evaluation::certified_checked)
      .def_property_readonly("certified_verdict",
                             [](const Evaluation& e) { return to_string(e.certified_verdict); })
      .def_readonly("certified_min_margin_km", &Evaluation::certified_min_margin_km)
      .def_readonly("certified_rule", &Evaluation::certified_rule)
      .def_property_readonly("samples", &samples_array,
                             "Every clearance sample (evaluate() only): (K, 6) array of segment, "
                             "sample, x_km, y_km, z_km, ground_km.")
      .def_property_readonly("clearance_km", &clearance_array,
                             "z - ground at every clearance sample (evaluate() only).")
      .def("to_dict", [](const Evaluation& e) { return from_json(evaluation_to_json(e)); });
  m.def("evaluate", &evaluate_nodes, py::arg("problem"), py::arg("nodes"),
        py::arg("certified") = false, py::arg("sampling_step_km") = 0.0,
        "Evaluates an (N, 3) trajectory on the problem: cost, every constraint, and the "
        "clearance samples; certified=True adds the certified clearance check.");
}

}  // namespace

void bind_results(py::module_& m);

void bind_planning(py::module_& m) {
  bind_evaluation(m);
  bind_results(m);
  m.def("_plan", &plan, py::arg("target"), py::arg("algo"), py::arg("seed"), py::arg("threads"),
        py::arg("time_limit_s"), py::arg("max_memory_bytes"), py::arg("certified_edges"),
        py::arg("terrain"), py::arg("progress"), py::arg("options"));
  m.def(
      "planners",
      [] {
        py::list out;
        for (const PlannerEntry& e : planner_registry()) {
          py::list options;
          for (const OptionInfo& o : e.options) {
            options.append(py::dict(py::arg("name") = o.name,
                                    py::arg("default") = from_json(o.default_value),
                                    py::arg("rule") = o.rule, py::arg("help") = o.help));
          }
          out.append(py::dict(py::arg("name") = e.name, py::arg("summary") = e.summary,
                              py::arg("options") = options));
        }
        return out;
      },
      "Every registered planner: name, summary and options (name, default, rule, help).");
  m.def(
      "check_contract",
      [](const std::string& name) {
        py::gil_scoped_release release;
        return check_planner_contract(name);
      },
      py::arg("name"),
      "Runs the planner contract's checks (planners/contract.hpp) on a registered planner: "
      "the failures, one line each; empty when the contract is kept.");
}

}  // namespace uavplan::python
