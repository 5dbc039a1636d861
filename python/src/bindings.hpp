// Shared pieces of the Python module _uavplan (python/src/*.cpp): the value types the module
// passes between its files, JSON <-> Python conversion, and the one way a long call runs (the
// GIL released, Ctrl-C polled). The module binds only the library's public headers.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "uavplan/core/cancel.hpp"
#include "uavplan/model/problem.hpp"
#include "uavplan/planners/planner.hpp"
#include "uavplan/refine/refine.hpp"

namespace uavplan::python {

namespace py = pybind11;

// A plan's result with the problem it was planned on (refine, export and to_dict need it).
struct PyPlanResult {
  std::shared_ptr<const Problem> problem;
  PlanResult result;
};

// A refinement with the result it refined.
struct PyRefineResult {
  std::shared_ptr<const Problem> problem;
  PlanResult planned;
  RefineResult refined;
};

// JSON through Python's json module: exact for every value JSON can hold (floats round-trip).
nlohmann::json to_json(const py::handle& value);
py::object from_json(const nlohmann::json& value);

// str(value) as a C++ string.
inline std::string text(const py::handle& value) { return py::str(value).cast<std::string>(); }

// Trajectory <-> (N, 3) float64 array of x, y, z in km.
py::array_t<double> nodes_array(const Trajectory& nodes);
Trajectory nodes_from(const py::handle& array);

// Runs work() on the calling thread with the GIL released; Ctrl-C (SIGINT) during it trips
// `token` from a signal handler (the library honours the token within one bounded step), and
// KeyboardInterrupt is raised once work() returns. Exceptions of work() are rethrown here
// (translated by the module's exception map).
template <class R, class F>
R run_interruptible(const CancelToken& token, F&& work);

void bind_errors(py::module_& m);
void bind_model(py::module_& m);
void bind_planning(py::module_& m);
void bind_python_planners(py::module_& m);

}  // namespace uavplan::python

#include "interruptible.hpp"
