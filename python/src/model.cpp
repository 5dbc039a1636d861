// Scenarios, terrains, problems, the lattice (for planners written in Python), the evaluator,
// refinement and mission export, bound over the library's public API. Every judgement is the
// library's: the module converts values and calls, it does not compute a clearance or a cost.
#include <cmath>
#include <limits>

#include "bindings.hpp"
#include "uavplan/core/error.hpp"
#include "uavplan/io/mission_export.hpp"
#include "uavplan/io/result_json.hpp"
#include "uavplan/io/scenario_json.hpp"
#include "uavplan/model/certified.hpp"
#include "uavplan/model/diagnosis.hpp"
#include "uavplan/model/evaluator.hpp"
#include "uavplan/model/lattice.hpp"
#include "uavplan/terrain/raster_terrain.hpp"

namespace uavplan::python {

namespace {

py::tuple point(const Vec3& v) { return py::make_tuple(v.x, v.y, v.z); }

// A regular grid of heights in km, row 0 at y0_km (south), column 0 at x0_km: the built-in
// raster terrain, so the lattice, the evaluator and the certified check treat it as a DEM.
std::shared_ptr<Terrain> grid_terrain(const py::handle& heights, double x0_km, double y0_km,
                                      double cell_x_km, std::optional<double> cell_y_km) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(heights);
  if (!a || a.ndim() != 2 || a.shape(0) < 2 || a.shape(1) < 2) {
    throw InputError("heights_km", "",
                     "must be a 2-D array of at least 2 x 2 heights (rows, cols)");
  }
  const double cy = cell_y_km.value_or(cell_x_km);
  if (!(cell_x_km > 0 && std::isfinite(cell_x_km)) || !(cy > 0 && std::isfinite(cy))) {
    throw InputError("cell_km", format_number(cell_x_km) + ", " + format_number(cy),
                     "cell sizes must be positive and finite");
  }
  if (!std::isfinite(x0_km) || !std::isfinite(y0_km)) {
    throw InputError("x0_km, y0_km", format_number(x0_km) + ", " + format_number(y0_km),
                     "must be finite");
  }
  std::vector<double> z(a.data(), a.data() + a.size());
  for (std::size_t i = 0; i < z.size(); ++i) {
    if (!std::isfinite(z[i])) {
      throw InputError("heights_km", format_number(z[i]), "every height must be finite");
    }
  }
  return std::make_shared<RasterTerrain>(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)),
                                         x0_km, y0_km, cell_x_km, cy, std::move(z), "numpy grid");
}

// A terrain given as Python callables. The library calls height_km from its worker threads with
// the GIL released (Problem and plan release it), so each call takes the GIL; a Python exception
// becomes a C++ error carrying its text while the GIL is held (nothing Python crosses a thread
// without it). The declared bounds are the user's statement about the function, as for a C++
// Terrain (docs/library.md): slope_bound is required (certified clearance rests on it),
// curvature_bound tightens the certificate between samples, gradient lets refinement run.
class CallableTerrain final : public Terrain {
 public:
  CallableTerrain(py::object height, Extent extent, double slope_bound, double curvature_bound,
                  py::object gradient)
      : height_(hold(std::move(height))),
        gradient_(gradient.is_none() ? nullptr : hold(std::move(gradient))),
        extent_(extent),
        slope_bound_(slope_bound),
        curvature_bound_(curvature_bound) {}

  double height_km(double x_km, double y_km) const override {
    py::gil_scoped_acquire gil;
    try {
      const double z = (*height_)(x_km, y_km).cast<double>();
      if (!std::isfinite(z)) {
        throw InputError("height", format_number(z),
                         "the terrain function must return a finite height (km) at (" +
                             format_number(x_km) + ", " + format_number(y_km) + ")");
      }
      return z;
    } catch (py::error_already_set& e) {
      throw std::runtime_error(std::string("the terrain function raised: ") + e.what());
    } catch (const py::cast_error&) {
      throw InputError("height", "", "the terrain function must return a number (km)");
    }
  }
  Extent extent() const override { return extent_; }
  double slope_bound() const override { return slope_bound_; }
  double curvature_bound(double) const override { return curvature_bound_; }
  std::optional<Gradient> gradient(double x_km, double y_km) const override {
    if (!gradient_) return Terrain::gradient(x_km, y_km);
    py::gil_scoped_acquire gil;
    try {
      const auto g = (*gradient_)(x_km, y_km).cast<std::pair<double, double>>();
      if (!std::isfinite(g.first) || !std::isfinite(g.second)) return std::nullopt;
      return Gradient{g.first, g.second};
    } catch (py::error_already_set& e) {
      throw std::runtime_error(std::string("the gradient function raised: ") + e.what());
    }
  }
  std::string describe() const override { return "Python callable terrain"; }

 private:
  using Held = std::shared_ptr<py::object>;
  // Dropped with the GIL held, whichever thread drops the last reference.
  static Held hold(py::object o) {
    return Held(new py::object(std::move(o)), [](py::object* p) {
      py::gil_scoped_acquire gil;
      delete p;
    });
  }
  Held height_, gradient_;
  Extent extent_;
  double slope_bound_, curvature_bound_;
};

std::shared_ptr<Terrain> function_terrain(py::object height, py::tuple extent, double slope_bound,
                                          std::optional<double> curvature_bound,
                                          py::object gradient) {
  if (!PyCallable_Check(height.ptr())) {
    throw InputError("height", text(height.get_type()), "must be callable as height(x_km, y_km)");
  }
  if (!gradient.is_none() && !PyCallable_Check(gradient.ptr())) {
    throw InputError("gradient", text(gradient.get_type()),
                     "must be callable as gradient(x_km, y_km) -> (dz/dx, dz/dy), or None");
  }
  if (py::len(extent) != 4) {
    throw InputError("extent", std::to_string(py::len(extent)) + " values",
                     "must be (x_min_km, x_max_km, y_min_km, y_max_km)");
  }
  const Extent e{extent[0].cast<double>(), extent[1].cast<double>(), extent[2].cast<double>(),
                 extent[3].cast<double>()};
  if (!(std::isfinite(e.x_min_km) && std::isfinite(e.x_max_km) && std::isfinite(e.y_min_km) &&
        std::isfinite(e.y_max_km) && e.x_min_km < e.x_max_km && e.y_min_km < e.y_max_km)) {
    throw InputError("extent", "", "must be finite with x_min < x_max and y_min < y_max");
  }
  if (!(slope_bound >= 0.0 && std::isfinite(slope_bound))) {
    throw InputError("slope_bound", format_number(slope_bound),
                     "must be a finite Lipschitz bound >= 0 of height over the extent (km per km)");
  }
  const double h = curvature_bound.value_or(std::numeric_limits<double>::infinity());
  if (!(h >= 0.0)) {
    throw InputError("curvature_bound", format_number(h), "must be >= 0 (or None: unknown)");
  }
  return std::make_shared<CallableTerrain>(std::move(height), e, slope_bound, h,
                                           std::move(gradient));
}

std::shared_ptr<Problem> build_problem(const Scenario& scenario, std::shared_ptr<Terrain> terrain,
                                       int threads, bool certified_edges, bool lattice_tables,
                                       std::uint64_t max_memory_bytes) {
  ProblemOptions o;
  o.threads = threads;
  o.certified_edges = certified_edges;
  o.lattice_tables = lattice_tables;
  o.max_memory_bytes = max_memory_bytes;
  return run_interruptible<std::shared_ptr<Problem>>(o.cancel, [&] {
    return std::make_shared<Problem>(terrain ? Problem::build(scenario, terrain, o)
                                             : Problem::build(scenario, o));
  });
}

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(
      m, "Scenario",
      "A scenario (docs/problem.md section 2): every key of the scenario file as a value.")
      .def_static(
          "from_dict",
          [](const py::dict& d, const std::string& base_dir) {
            return scenario_from_json(to_json(d), base_dir);
          },
          py::arg("scenario"), py::arg("base_dir") = ".",
          "A scenario from a dict with the scenario file's keys (strict: unknown or missing keys "
          "raise InputError naming them). Relative raster paths resolve against base_dir.")
      .def_static("load", &load_scenario_file, py::arg("path"), "A scenario from a JSON file.")
      .def_static("preset", &scenario_preset, py::arg("name"), "A built-in preset (\"paper\").")
      .def(
          "to_dict",
          [](const Scenario& s) {
            return py::module_::import("json").attr("loads")(scenario_to_json(s).dump());
          },
          "The scenario as a dict with the scenario file's keys, in the file's order.")
      .def_property(
          "n", [](const Scenario& s) { return s.lattice.n; },
          [](Scenario& s, std::optional<int> n) { s.lattice.n = n; },
          "lattice.n: planes from S to T, both included (None: derived from h_x).")
      .def_property_readonly("is_geo", [](const Scenario& s) { return s.geo.has_value(); })
      .def("copy", [](const Scenario& s) { return s; })
      .def("__repr__", [](const Scenario& s) {
        return "<uavplan.Scenario n=" + (s.lattice.n ? std::to_string(*s.lattice.n) : "auto") +
               (s.geo ? " geo" : "") + ">";
      });
}

void bind_terrain(py::module_& m) {
  py::class_<Terrain, std::shared_ptr<Terrain>>(m, "Terrain", "A height field z(x, y) in km.")
      .def("height_km", &Terrain::height_km, py::arg("x_km"), py::arg("y_km"))
      .def_property_readonly("extent",
                             [](const Terrain& t) {
                               const Extent e = t.extent();
                               return py::make_tuple(e.x_min_km, e.x_max_km, e.y_min_km,
                                                     e.y_max_km);
                             })
      .def("slope_bound", &Terrain::slope_bound)
      .def("describe", &Terrain::describe);
  m.def("grid_terrain", &grid_terrain, py::arg("heights_km"), py::arg("x0_km") = 0.0,
        py::arg("y0_km") = 0.0, py::arg("cell_x_km") = 1.0, py::arg("cell_y_km") = py::none(),
        "A terrain from a 2-D numpy array of heights in km, shape (rows, cols): row 0 at "
        "y0_km (south), column 0 at x0_km, cells cell_x_km by cell_y_km (default: square). "
        "Bilinear between grid points, with the raster's declared slope bound and exact "
        "per-cell clearance, so certified clearance and refinement work over it. Its extent "
        "is the grid's bounds: S and T must lie inside.");
  m.def("function_terrain", &function_terrain, py::arg("height"), py::arg("extent"),
        py::arg("slope_bound"), py::arg("curvature_bound") = py::none(),
        py::arg("gradient") = py::none(),
        "A terrain given as a Python callable height(x_km, y_km) -> km over extent = (x_min_km, "
        "x_max_km, y_min_km, y_max_km), with the bounds you state about it: slope_bound (a "
        "Lipschitz constant of height over the extent, km per km; required, certified clearance "
        "rests on it), curvature_bound (|d2z/ds2| along any line, 1/km; tightens the "
        "certificate), gradient(x_km, y_km) -> (dz/dx, dz/dy) (lets refine() run). Called "
        "from the library's threads with the GIL taken per call: correct, but slower than "
        "grid_terrain; an exception in it stops the plan with its message.");
}

void bind_lattice(py::module_& m) {
  py::class_<Lattice>(m, "Lattice",
                      "The shared lattice of a Problem (docs/model.md section 4): nodes per "
                      "plane and, when built, the edge tables with the eq. 4 cost of every "
                      "feasible edge (inf otherwise). Valid while its Problem lives.")
      .def_property_readonly("planes", &Lattice::planes)
      .def_property_readonly("decisions", &Lattice::decisions)
      .def_property_readonly("l_y", &Lattice::l_y)
      .def_property_readonly("has_tables", &Lattice::has_tables)
      .def("plane_size", &Lattice::plane_size, py::arg("k"))
      .def("node", [](const Lattice& l, int k, int u) { return point(l.node(k, u)); })
      .def("row", &Lattice::row, py::arg("k"), py::arg("u"))
      .def("decision_di", &Lattice::decision_di, py::arg("d"))
      .def("edge_target", &Lattice::edge_target, py::arg("k"), py::arg("u"), py::arg("d"),
           "Node index in plane k + 1 that decision d leads to, or -1.")
      .def("edge_cost", &Lattice::edge_cost, py::arg("k"), py::arg("u"), py::arg("d"),
           "eq. 4 cost of the edge, inf when it is infeasible.")
      .def("turn_ok", &Lattice::turn_ok, py::arg("k"), py::arg("u"), py::arg("prev_row"),
           py::arg("next_row"), "Whether the turn at node u of plane k is within the limit.")
      .def(
          "edge_costs",
          [](const Lattice& l, int k) {
            py::array_t<double> out({l.plane_size(k), l.decisions()});
            auto a = out.mutable_unchecked<2>();
            for (int u = 0; u < l.plane_size(k); ++u)
              for (int d = 0; d < l.decisions(); ++d) a(u, d) = l.edge_cost(k, u, d);
            return out;
          },
          py::arg("k"), "edge_cost for every node and decision of plane k, (nodes, decisions).")
      .def(
          "edge_targets",
          [](const Lattice& l, int k) {
            py::array_t<int> out({l.plane_size(k), l.decisions()});
            auto a = out.mutable_unchecked<2>();
            for (int u = 0; u < l.plane_size(k); ++u)
              for (int d = 0; d < l.decisions(); ++d) a(u, d) = l.edge_target(k, u, d);
            return out;
          },
          py::arg("k"), "edge_target for every node and decision of plane k.");
}

void bind_problem(py::module_& m) {
  py::class_<Problem, std::shared_ptr<Problem>>(
      m, "Problem", "A scenario made concrete: terrain loaded, S and T placed, the lattice built.")
      .def(py::init(&build_problem), py::arg("scenario"), py::arg("terrain") = nullptr,
           py::arg("threads") = 1, py::arg("certified_edges") = false,
           py::arg("lattice_tables") = true, py::arg("max_memory_bytes") = 0,
           "Builds the problem (Problem::build) with the GIL released; Ctrl-C stops the "
           "lattice build. terrain: a Terrain (e.g. grid_terrain) replacing the scenario's.")
      .def_property_readonly("n", &Problem::n)
      .def_property_readonly("start", [](const Problem& p) { return point(p.start()); })
      .def_property_readonly("target", [](const Problem& p) { return point(p.target()); })
      .def_property_readonly("scenario", [](const Problem& p) { return p.scenario(); })
      .def_property_readonly(
          "terrain",
          [](const Problem& p) { return std::const_pointer_cast<Terrain>(p.terrain_ptr()); })
      .def_property_readonly("lattice", &Problem::lattice_geometry,
                             py::return_value_policy::reference_internal)
      .def_property_readonly("lattice_build_seconds", &Problem::lattice_build_seconds)
      .def_property_readonly("is_geo", [](const Problem& p) { return p.geo_frame() != nullptr; })
      .def("warnings", &Problem::warnings);
  m.def("diagnose_infeasible", &diagnose_infeasible, py::arg("problem"),
        "The model's reason why no trajectory exists (the DP's message), or that one does.");
}

}  // namespace

void bind_model(py::module_& m) {
  bind_scenario(m);
  bind_terrain(m);
  bind_lattice(m);
  bind_problem(m);
}

}  // namespace uavplan::python
