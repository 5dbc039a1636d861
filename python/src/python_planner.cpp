// Planners written in Python, registered in the library's registry by name: from then on
// make_planner, `plan(algo=...)`, the runner and the contract checks build them like a built-in
// one, and Planner::plan (the C++ template method) times, re-checks and reports their results.
// The Python object lives behind a shared_ptr whose deleter takes the GIL, so the registry may
// copy and drop it on any thread; every call into Python takes the GIL.
#include <algorithm>

#include "bindings.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/planners/registry.hpp"

namespace uavplan::python {

namespace {

using Held = std::shared_ptr<py::object>;

Held hold(py::object o) {
  return Held(new py::object(std::move(o)), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
}

PlanStatus status_from(const std::string& s) {
  for (PlanStatus st : {PlanStatus::solved, PlanStatus::infeasible, PlanStatus::budget_exhausted}) {
    if (s == to_string(st)) return st;
  }
  throw InputError("solve().status", s, "must be solved, infeasible or budget_exhausted");
}

// What solve() returned (a dict) as the planner's step.
PlanStep result_from(const py::handle& out) {
  if (!py::isinstance<py::dict>(out)) {
    throw InputError("solve()", text(out.get_type()),
                     "must return a dict (status, message, nodes, ...)");
  }
  const py::dict d = py::reinterpret_borrow<py::dict>(out);
  PlanStep r;
  r.status = status_from(d.contains("status") ? text(d["status"]) : std::string("?"));
  if (d.contains("message")) r.message = text(d["message"]);
  if (d.contains("nodes") && !d["nodes"].is_none()) {
    const py::object nodes = d["nodes"];
    if (py::len(nodes) > 0) r.nodes = nodes_from(nodes);
  }
  if (d.contains("evaluations")) r.evaluations = d["evaluations"].cast<long>();
  if (d.contains("history")) r.history = d["history"].cast<std::vector<double>>();
  if (d.contains("details")) r.details = to_json(d["details"]);
  return r;
}

class PyPlanner final : public Planner {
 public:
  explicit PyPlanner(Held instance) : instance_(std::move(instance)) {
    const py::object& o = *instance_;
    name_ = text(o.attr("name"));
    options_ = to_json(o.attr("options_json")());
    needs_.lattice_tables = py::bool_(o.attr("needs_lattice_tables"));
    needs_.seed = true;
  }
  std::string name() const override { return name_; }
  nlohmann::json options_json() const override { return options_; }
  PlannerNeeds needs() const override { return needs_; }

 protected:
  PlanStep solve(const Problem& problem, const PlanRequest& request,
                 const Deadline& deadline) const override {
    py::gil_scoped_acquire gil;
    // Views valid for the call only (the library owns all three).
    const py::object p = py::cast(&problem, py::return_value_policy::reference);
    const py::object r = py::cast(&request, py::return_value_policy::reference);
    const py::object t = py::cast(&deadline, py::return_value_policy::reference);
    return result_from(instance_->attr("solve")(p, r, t));
  }

 private:
  Held instance_;
  std::string name_;
  nlohmann::json options_;
  PlannerNeeds needs_;
};

std::vector<std::string>& python_names() {
  static std::vector<std::string> names;
  return names;
}

void register_python_planner(const py::object& cls, const std::string& name,
                             const std::string& summary, const py::dict& option_defaults) {
  std::vector<OptionInfo> options;
  for (const auto& [key, value] : option_defaults) {
    options.push_back({text(key), to_json(value), "", ""});
  }
  const Held factory = hold(cls);
  register_planner(
      {name, summary, options, [factory](const nlohmann::json& j) -> std::unique_ptr<Planner> {
         py::gil_scoped_acquire gil;
         const py::dict kwargs(from_json(j));
         return std::make_unique<PyPlanner>(hold((*factory)(**kwargs)));
       }});
  python_names().push_back(name);
}

// Before the interpreter goes: the registry is a C++ static that outlives it.
void unregister_all() {
  for (const std::string& n : python_names()) unregister_planner(n);
  python_names().clear();
}

}  // namespace

void bind_python_planners(py::module_& m) {
  py::class_<PlanRequest>(m, "PlanRequest", "What a plan call asks (a view, valid during solve).")
      .def_readonly("seed", &PlanRequest::seed)
      .def_readonly("threads", &PlanRequest::threads)
      .def_readonly("time_limit_s", &PlanRequest::time_limit_s)
      .def(
          "progress",
          [](const PlanRequest& r, double fraction, const std::string& what) {
            if (r.progress) r.progress(fraction, what);
          },
          py::arg("fraction"), py::arg("what"), "Reports progress in [0, 1] to the caller.");
  py::class_<Deadline>(m, "Deadline", "The plan's time limit and cancel token (a view).")
      .def("passed", &Deadline::passed,
           "True when the time limit passed or the caller cancelled: return budget_exhausted.")
      .def("cancelled", &Deadline::cancelled)
      .def("elapsed_s", &Deadline::elapsed_s)
      .def_property_readonly("limit_s", &Deadline::limit_s);
  m.def("_register_planner", &register_python_planner, py::arg("cls"), py::arg("name"),
        py::arg("summary"), py::arg("option_defaults"));
  m.def(
      "unregister_planner",
      [](const std::string& name) {
        auto& names = python_names();
        names.erase(std::remove(names.begin(), names.end(), name), names.end());
        return unregister_planner(name);
      },
      py::arg("name"), "Removes a registered planner (built-in ones stay); True if it was there.");
  py::module_::import("atexit").attr("register")(py::cpp_function(&unregister_all));
}

}  // namespace uavplan::python
