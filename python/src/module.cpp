// lunarsite._lunarsite: the pybind11 layer under the Python package (python/lunarsite). It only
// delegates: scenarios are parsed and planned by the library, and results leave as the same
// documents the CLI writes (JSON, CSV, SVG, GeoJSON, GeoPackage), which the Python side reads.
// The GIL is released during every solve; Ctrl-C in the interpreter cancels it.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <memory>
#include <optional>
#include <string>

#include "lunarsite/dispersion.hpp"
#include "lunarsite/plan.hpp"
#include "lunarsite/reach.hpp"
#include "lunarsite/report.hpp"
#include "lunarsite/scenario.hpp"
#include "lunarsite/version.hpp"
#ifdef LUNARSITE_HAVE_TERRAIN
#include "lunarsite/terrain.hpp"
#endif

namespace py = pybind11;
using namespace lunarsite;

namespace {

// Polled by the solvers; true once the interpreter has a pending signal (Ctrl-C). Only the
// main thread sees signals; other threads return false.
bool python_interrupted() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) {
    PyErr_Clear();  // re-raised as KeyboardInterrupt once the solve has returned
    return true;
  }
  return false;
}

using Options = FrontEndOptions;

// The keyword options, checked as the CLI checks its flags: a wrong type is a TypeError naming
// the option (pybind11's cast error named none), a value out of range InvalidParameter. None is
// "not given"; candidates 0, which the library reads as "the scenario's", is refused.
Options options_from(const py::dict& d) {
  Options o;
  for (auto item : d) {
    const std::string k = py::cast<std::string>(item.first);
    const py::handle v = item.second;
    if (v.is_none()) continue;
    const std::string type = py::str(py::type::handle_of(v).attr("__name__"));
    auto real = [&]() {
      if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v)))
        throw py::type_error("option '" + k + "' must be a number, not " + type);
      return py::cast<double>(v);
    };
    auto whole = [&](long long lo, long long hi, const std::string& range) {
      if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
        throw py::type_error("option '" + k + "' must be an int, not " + type);
      int overflow = 0;
      const long long x = PyLong_AsLongLongAndOverflow(v.ptr(), &overflow);
      if (overflow != 0 || x < lo || x > hi) throw InvalidParameter(k, "must be " + range);
      return x;
    };
    if (k == "radius_km") o.radius_km = real();
    else if (k == "clearance_km") o.clearance_km = real();
    else if (k == "time_limit") o.time_limit = real();
    else if (k == "mesh_tolerance") o.mesh_tolerance = real();
    else if (k == "candidates")
      o.candidates = static_cast<int>(whole(1, kMaxCandidates, "between 1 and " + std::to_string(kMaxCandidates)));
    else if (k == "solve_reach") {
      if (!py::isinstance<py::bool_>(v)) throw py::type_error("option 'solve_reach' must be a bool, not " + type);
      o.solve_reach = py::cast<bool>(v);
    } else if (k == "threads")
      o.threads = static_cast<unsigned>(whole(0, 256, "between 0 (the machine's hardware threads) and 256"));
    else throw InvalidParameter(k, "is not an option of plan()");
  }
  return o;
}

// The mission the CLI would make from the same scenario and options (apps/site_decider.cpp).
struct Loaded {
  Mission mission;
  std::vector<std::string> origins;
};
// `source` is a file (is_path) or a scenario's text named `name`.
Loaded load(const std::string& source, bool is_path, const std::string& name, const Options& o) {
  ScenarioReadOptions read;
#ifdef LUNARSITE_HAVE_TERRAIN
  read = terrain::read_options();
#endif
  Loaded l;
  l.mission.scenario = is_path ? load_scenario(source, read) : parse_scenario(source, name, read);
#ifdef LUNARSITE_HAVE_TERRAIN
  // Without the GIL (a DEM can take minutes), and Ctrl-C stops it as it stops a solve.
  bool cancelled = false;
  {
    py::gil_scoped_release release;
    try {
      l.origins = terrain::load_terrain(l.mission.scenario, python_interrupted).origins;
    } catch (const Cancelled&) {
      cancelled = true;
    }
  }
  if (cancelled) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
#endif
  MissionOptions& m = l.mission.options;
  apply_front_end(o, m);
  m.cancel = python_interrupted;
  return l;
}

class PyPlan {
 public:
  PyPlan(Loaded l, PlanResult r) : loaded_(std::move(l)), result_(std::move(r)) {}
  std::string status() const { return to_string(result_.status); }
  std::string to_json(bool timings) const { return lunarsite::to_json(loaded_.mission, result_, {timings}); }
  std::string map_svg(bool show_graph) const { return lunarsite::map_svg(loaded_.mission, result_, {show_graph}); }
  std::string to_geojson() const { return lunarsite::to_geojson(loaded_.mission, result_); }
  // As the CLI's --trajectory-csv: a moving lander's divert, else the planar reach's trajectory.
  std::optional<std::string> trajectory_csv() const {
    if (result_.divert && !result_.divert->reach.trajectory.empty()) return lunarsite::divert_csv(*result_.divert);
    if (!result_.reach || result_.reach->trajectory.empty()) return std::nullopt;
    return lunarsite::trajectory_csv(*result_.reach);
  }
  py::bytes to_geopackage() const {
#ifdef LUNARSITE_HAVE_TERRAIN
    return py::bytes(terrain::to_geopackage(loaded_.mission, result_, loaded_.origins));
#else
    throw Error("to_geopackage: this build of lunarsite has no terrain component (GDAL and PROJ)");
#endif
  }
  const std::vector<std::string>& origins() const { return loaded_.origins; }

 private:
  Loaded loaded_;
  PlanResult result_;
};

std::shared_ptr<PyPlan> plan_py(const std::string& source, bool is_path, const std::string& name,
                                const py::dict& options) {
  const Options o = options_from(options);
  Loaded l = load(source, is_path, name, o);
  PlanResult r;
  {
    py::gil_scoped_release release;
    r = plan(l.mission);
  }
  if (r.status == PlanStatus::kCancelled) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return std::make_shared<PyPlan>(std::move(l), std::move(r));
}

class PyReach {
 public:
  explicit PyReach(ReachResult r) : r_(std::move(r)) {}
  const ReachResult& result() const { return r_; }
  std::string status() const { return to_string(r_.status); }
  std::optional<std::string> trajectory_csv() const {
    if (r_.trajectory.empty()) return std::nullopt;
    return lunarsite::trajectory_csv(r_);
  }

 private:
  ReachResult r_;
};

// The vehicle as the scenario's vehicle section (same keys, units and checks), parsed as one.
VehicleParams vehicle_from(const std::string& vehicle_json) {
  const std::string text =
      "{\"lander\": {\"position\": [0, 0]}, \"target\": [0, 0], \"reachable\": {\"candidates\": 1}, \"vehicle\": " +
      vehicle_json + "}";
  return parse_scenario(text, "<vehicle>").vehicle;
}

std::shared_ptr<PyReach> solve_reach_py(const std::string& vehicle_json, const std::shared_ptr<PyReach>& previous,
                                        const py::dict& options) {
  const Options o = options_from(options);
  const VehicleParams v = vehicle_from(vehicle_json);
  ReachOptions ro;
  if (o.mesh_tolerance) ro.solve.mesh.tolerance = *o.mesh_tolerance;
  if (o.time_limit) ro.solve.time_limit = *o.time_limit;
  ro.solve.ipopt.cancel = python_interrupted;
  ReachResult r;
  {
    py::gil_scoped_release release;
    r = previous ? solve_reach(v, ro, previous->result()) : solve_reach(v, ro);
  }
  if (r.status == ReachStatus::kCancelled) {
    PyErr_SetNone(PyExc_KeyboardInterrupt);
    throw py::error_already_set();
  }
  return std::make_shared<PyReach>(std::move(r));
}

py::tuple run_case_py(const std::string& source, bool is_path, const std::string& name, const std::string& spec_text,
                      const std::string& spec_name, long index, const py::dict& options) {
  const Options o = options_from(options);
  Loaded l = load(source, is_path, name, o);
  l.mission.options.cancel = nullptr;  // worker processes have no interpreter signals to poll
  const DispersionSpec spec = parse_dispersions(spec_text, spec_name);
  CaseResult c;
  {
    py::gil_scoped_release release;
    c = run_case(l.mission, spec, index);
  }
  return py::make_tuple(c.status, c.line);
}

py::dict draws_py(const std::string& spec_text, const std::string& spec_name, long index) {
  py::dict d;
  for (const auto& [name, x] : draw(parse_dispersions(spec_text, spec_name), index)) d[py::str(name)] = x;
  return d;
}

py::dict spec_info(const std::string& spec_text, const std::string& spec_name) {
  const DispersionSpec s = parse_dispersions(spec_text, spec_name);
  py::dict d;
  d["seed"] = s.seed;
  d["cases"] = s.cases;
  py::list vars;
  for (const auto& v : s.variables) vars.append(v.first);
  d["variables"] = vars;
  return d;
}

// The names of the texts the package writes from a dict (lunarsite/__init__.py, campaign.py) and
// from a vehicle dict (vehicle_from).
bool generated_text(const std::string& name) { return name == "<dict>" || name == "<vehicle>"; }

}  // namespace

PYBIND11_MODULE(_lunarsite, m) {
  m.doc() = "lunarsite's C++ core; use the lunarsite package, not this module";
  m.attr("__version__") = lunarsite::kVersion;
#ifdef LUNARSITE_HAVE_TERRAIN
  m.attr("has_terrain") = true;
#else
  m.attr("has_terrain") = false;
#endif
  // Library errors become the package's exception classes (lunarsite/errors.py), with the
  // same fields.
  py::register_exception_translator([](std::exception_ptr p) {
    if (!p) return;
    const py::module_ errors = py::module_::import("lunarsite.errors");
    auto raise = [&](const char* cls, py::object instance) {
      PyErr_SetObject(errors.attr(cls).ptr(), instance.ptr());
    };
    try {
      std::rethrow_exception(p);
    } catch (const ScenarioError& e) {
      // A dict (scenario, vehicle or spec) reaches the core as text the package wrote: its lines
      // and columns point into that text, which the caller never sees. The key names the place.
      const std::string pos = e.file() + ":" + std::to_string(e.line()) + ":" + std::to_string(e.column()) + ": ";
      std::string what = e.what();
      if (generated_text(e.file()) && what.rfind(pos, 0) == 0) {
        what = e.file() + ": " + what.substr(pos.size());
        raise("ScenarioError", errors.attr("ScenarioError")(what, e.file(), 0, 0, e.key()));
        return;
      }
      raise("ScenarioError", errors.attr("ScenarioError")(e.what(), e.file(), e.line(), e.column(), e.key()));
    } catch (const InvalidParameter& e) {
      raise("InvalidParameter", errors.attr("InvalidParameter")(e.what(), e.field()));
    } catch (const InvalidObstacle& e) {
      raise("InvalidObstacle", errors.attr("InvalidObstacle")(e.what(), e.index()));
    } catch (const LimitExceeded& e) {
      raise("LimitExceeded", errors.attr("LimitExceeded")(e.what()));
    } catch (const Cancelled& e) {
      raise("Cancelled", errors.attr("Cancelled")(e.what()));
    } catch (const Error& e) {
      raise("Error", errors.attr("Error")(e.what()));
    }
  });
  py::class_<PyPlan, std::shared_ptr<PyPlan>>(m, "Plan")
      .def_property_readonly("status", &PyPlan::status)
      .def("to_json", &PyPlan::to_json, py::arg("timings") = true)
      .def("map_svg", &PyPlan::map_svg, py::arg("show_graph") = false)
      .def("to_geojson", &PyPlan::to_geojson)
      .def("to_geopackage", &PyPlan::to_geopackage)
      .def("trajectory_csv", &PyPlan::trajectory_csv)
      .def_property_readonly("origins", &PyPlan::origins);
  py::class_<PyReach, std::shared_ptr<PyReach>>(m, "Reach")
      .def_property_readonly("status", &PyReach::status)
      .def_property_readonly("reason", [](const PyReach& r) { return r.result().reason; })
      .def_property_readonly("x_max_m", [](const PyReach& r) { return r.result().x_max; })
      .def_property_readonly("tf_s", [](const PyReach& r) { return r.result().tf; })
      .def_property_readonly("fuel_used_kg", [](const PyReach& r) { return r.result().fuel_used; })
      .def_property_readonly("iterations", [](const PyReach& r) { return r.result().iterations; })
      .def_property_readonly("intervals", [](const PyReach& r) { return r.result().intervals; })
      .def_property_readonly("error_estimate", [](const PyReach& r) { return r.result().error_estimate; })
      .def("trajectory_csv", &PyReach::trajectory_csv);
  m.def("plan", &plan_py, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("options"));
  m.def("solve_reach", &solve_reach_py, py::arg("vehicle_json"), py::arg("previous"), py::arg("options"));
  m.def("run_case", &run_case_py, py::arg("source"), py::arg("is_path"), py::arg("name"), py::arg("spec_text"),
        py::arg("spec_name"), py::arg("index"), py::arg("options"));
  m.def("spec_info", &spec_info, py::arg("spec_text"), py::arg("spec_name"));
  m.def("draws", &draws_py, py::arg("spec_text"), py::arg("spec_name"), py::arg("index"));
}
