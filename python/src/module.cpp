// targetkit._core: the compiled part of the Python module (docs/python.md). Scenarios go
// through the io layer's own entry points (io::ScenarioDocument, io::load_scenario,
// io::solve_scenario: the parse and the result.json of `targetkit run`); the building blocks
// are the library's functions, bound as they are. python/targetkit/__init__.py wraps this.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <chrono>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/ephemeris/factory.hpp"
#include "targetkit/io/kind_outputs.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/result_writer.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/optimal/multiburn.hpp"
#include "targetkit/propagation/chosen_model.hpp"
#include "targetkit/propagation/cr3bp_families.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/lambert.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/sim/guidance.hpp"

namespace py = pybind11;
using namespace targetkit;

namespace {

// The exception types (created once, kept for the life of the interpreter).
PyObject* g_input_error = nullptr;
PyObject* g_numerical_error = nullptr;
PyObject* g_error = nullptr;

// NOLINTNEXTLINE(performance-unnecessary-value-param): pybind11's translator signature
void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    auto cls = py::reinterpret_borrow<py::object>(g_input_error);
    py::object inst = cls(e.what());
    inst.attr("file") = e.file().empty() ? py::object(py::none()) : py::object(py::str(e.file()));
    inst.attr("line") = e.line() > 0 ? py::object(py::int_(e.line())) : py::object(py::none());
    inst.attr("key") = e.key().empty() ? py::object(py::none()) : py::object(py::str(e.key()));
    PyErr_SetObject(g_input_error, inst.ptr());
  } catch (const NumericalError& e) {
    PyErr_SetString(g_numerical_error, e.what());
  } catch (const Error& e) {
    PyErr_SetString(g_error, e.what());
  }
}

/// A scenario loaded and validated by io::load_scenario (what `targetkit check` accepts).
struct Scenario {
  io::LoadedScenario loaded;
  std::string path;  ///< as result.json's scenario.path records it
  std::vector<std::string> overrides;
  bool solved = false;
};

/// A sweep runs its points through `targetkit run`; from Python, loop over them.
io::ScenarioDocument no_sweep(io::ScenarioDocument doc) {
  const auto root = doc.root();
  if (root.has("sweep")) {
    root.fail("sweep",
              "a scenario with a sweep: block runs through `targetkit run`; from Python, solve "
              "each point with load(..., overrides={...}) (docs/python.md)");
  }
  return doc;
}

std::unique_ptr<Scenario> load_file(const std::string& path,
                                    const std::vector<std::string>& overrides) {
  return std::make_unique<Scenario>(
      Scenario{io::load_scenario(no_sweep(io::ScenarioDocument::load(path, overrides))), path,
               overrides, false});
}

std::unique_ptr<Scenario> load_text(const std::string& text, const std::string& name,
                                    const std::vector<std::string>& overrides) {
  return std::make_unique<Scenario>(
      Scenario{io::load_scenario(no_sweep(io::ScenarioDocument::parse(text, name, overrides))),
               name, overrides, false});
}

/// A trajectory table's rows as a 2-D float64 array (rows x columns).
py::array_t<double> table_rows(const TrajectoryTable& t) {
  const auto n = static_cast<py::ssize_t>(t.rows.size());
  const auto m = static_cast<py::ssize_t>(t.columns.size());
  py::array_t<double> rows({n, m});
  auto w = rows.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const auto& r = t.rows[static_cast<std::size_t>(i)];
    if (static_cast<py::ssize_t>(r.size()) != m) {
      throw Error("trajectory row " + std::to_string(i) + " has " + std::to_string(r.size()) +
                  " values for " + std::to_string(m) + " columns");
    }
    for (py::ssize_t j = 0; j < m; ++j) w(i, j) = r[static_cast<std::size_t>(j)];
  }
  return rows;
}

/// Solves (GIL released) and returns (result.json text, trajectory columns, trajectory rows as
/// a 2-D float64 array, warnings).
py::tuple solve(Scenario& s) {
  if (s.solved) throw InputError("this scenario was solved already: load it again to re-solve");
  s.solved = true;
  std::optional<io::SolvedScenario> solved;
  {
    py::gil_scoped_release release;
    solved.emplace(io::solve_scenario(s.loaded, s.path, s.overrides, io::RunContext{}));
  }
  return py::make_tuple(solved->doc.dump(), solved->out.result.trajectory.columns,
                        table_rows(solved->out.result.trajectory), solved->warnings);
}

/// Three numbers from a float64 numpy array or any sequence, without building an array first
/// (the guidance call's arguments: a per-call cost, docs/performance.md "Python module").
Vec3 vec3_of(py::handle h, const char* name) {
  Vec3 v;
  if (py::isinstance<py::array_t<double>>(h)) {
    const auto a = py::reinterpret_borrow<py::array_t<double>>(h);
    if (a.ndim() != 1 || a.shape(0) != 3) {
      throw InputError(std::string(name) + ": expected 3 numbers, found an array of shape " +
                       std::string(py::str(py::tuple(a.attr("shape")))));
    }
    const auto* base = reinterpret_cast<const char*>(a.data());
    for (int i = 0; i < 3; ++i) v(i) = *reinterpret_cast<const double*>(base + i * a.strides(0));
    return v;
  }
  auto seq = py::reinterpret_steal<py::object>(PySequence_Fast(h.ptr(), ""));
  if (!seq || PySequence_Fast_GET_SIZE(seq.ptr()) != 3) {
    PyErr_Clear();
    throw InputError(std::string(name) + ": expected 3 numbers, found " + std::string(py::repr(h)));
  }
  for (Py_ssize_t i = 0; i < 3; ++i) {
    v(i) = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(seq.ptr(), i));
    if (v(i) == -1.0 && PyErr_Occurred()) throw py::error_already_set();
  }
  return v;
}

propagation::FixedQuantity fixed_of(const std::string& name) {
  if (name == "x0") return propagation::FixedQuantity::X0;
  if (name == "z0") return propagation::FixedQuantity::Z0;
  if (name == "jacobi") return propagation::FixedQuantity::Jacobi;
  if (name == "period") return propagation::FixedQuantity::Period;
  throw InputError("fixed: expected one of x0, z0, jacobi, period, found '" + name + "'");
}

propagation::LibrationPoint point_of(int l) {
  if (l == 1) return propagation::LibrationPoint::L1;
  if (l == 2) return propagation::LibrationPoint::L2;
  throw InputError("point: expected 1 (L1) or 2 (L2), found " + std::to_string(l));
}

py::dict orbit_dict(const propagation::PeriodicOrbit& o) {
  py::dict d;
  d["x0"] = Eigen::Matrix<double, 6, 1>(o.x0);
  d["period"] = o.period;
  d["jacobi"] = o.jacobi;
  d["stability_index"] = o.stability_index;
  d["monodromy"] = Eigen::Matrix<double, 6, 6>(o.monodromy);
  d["iterations"] = o.iterations;
  d["residual"] = o.residual;
  return d;
}

propagation::CorrectorOptions corrector(double tolerance, int max_iterations) {
  propagation::CorrectorOptions c;
  c.tolerance = tolerance;
  c.max_iterations = max_iterations;
  return c;
}

/// The keys of a dict argument, read once each; finish() names any key nobody read.
class DictArg {
 public:
  DictArg(py::handle h, std::string name) : name_(std::move(name)) {
    if (!py::isinstance<py::dict>(h)) {
      throw InputError(name_ + ": expected a dict, found " + std::string(py::repr(h)));
    }
    d_ = py::reinterpret_borrow<py::dict>(h);
  }
  [[nodiscard]] bool has(const char* key) const { return d_.contains(key); }
  /// Sets `value` from the key when present (the caller's default stays otherwise).
  template <class T>
  void get(const char* key, T& value) {
    if (!d_.contains(key)) return;
    used_.insert(key);
    try {
      value = d_[key].template cast<T>();
    } catch (const py::cast_error&) {
      throw InputError(name_ + "." + key + ": cannot read " + std::string(py::repr(d_[key])));
    }
  }
  template <class T>
  T required(const char* key) {
    if (!d_.contains(key)) throw InputError(name_ + ": missing key '" + key + "'");
    T value{};
    get(key, value);
    return value;
  }
  void finish(const std::vector<std::string>& known) const {
    for (const auto& item : d_) {
      const auto k = py::str(item.first).cast<std::string>();
      if (!used_.count(k)) {
        std::string list;
        for (const auto& n : known) {
          if (!list.empty()) list += ", ";
          list += n;
        }
        std::string msg = name_;
        msg.append(": unknown key '").append(k).append("'; expected one of ").append(list);
        throw InputError(msg);
      }
    }
  }

 private:
  py::dict d_;
  std::string name_;
  std::set<std::string> used_;
};

/// A multiburn state: 6 numbers [m, m/s], or a dict of the spherical form in degrees (radius_m,
/// speed_mps required; right ascension, declination and flight-path angle 0 and azimuth 90, east,
/// when left out), converted by core's spherical_to_cartesian.
Vec6 multiburn_state_of(py::handle h, const char* name) {
  if (py::isinstance<py::dict>(h)) {
    DictArg a(h, name);
    using constants::kDegToRad;
    SphericalState s;
    s.radius_m = a.required<double>("radius_m");
    s.speed_mps = a.required<double>("speed_mps");
    double ra = 0.0, dec = 0.0, fpa = 0.0, az = 90.0;
    a.get("right_ascension_deg", ra);
    a.get("declination_deg", dec);
    a.get("flight_path_angle_deg", fpa);
    a.get("azimuth_deg", az);
    a.finish({"radius_m", "speed_mps", "right_ascension_deg", "declination_deg",
              "flight_path_angle_deg", "azimuth_deg"});
    s.right_ascension_rad = ra * kDegToRad;
    s.declination_rad = dec * kDegToRad;
    s.flight_path_angle_rad = fpa * kDegToRad;
    s.azimuth_rad = az * kDegToRad;
    return spherical_to_cartesian(s);
  }
  Vec6 x;
  try {
    x = h.cast<Vec6>();
  } catch (const py::cast_error&) {
    throw InputError(std::string(name) +
                     ": expected 6 numbers [m, m/s] or a dict of radius_m, "
                     "speed_mps, right_ascension_deg, declination_deg, flight_path_angle_deg, "
                     "azimuth_deg; found " +
                     std::string(py::repr(h)));
  }
  return x;
}

/// The multiburn problem and options from the Python arguments (defaults: the library's
/// MultiburnProblem, BurnEstimate, ThrustContinuation and MultiburnOptions).
// multiburn()'s Python keyword arguments, in their order:
// NOLINTBEGIN(bugprone-easily-swappable-parameters)
std::pair<optimal::MultiburnProblem, optimal::MultiburnOptions> multiburn_of(
    py::handle initial_state, py::handle final_state, double thrust_N, double isp_s, double mass_kg,
    const py::list& burns, std::optional<double> gm, std::optional<double> body_radius_m,
    std::optional<double> g0, std::optional<std::vector<std::string>> stages,
    std::optional<double> final_time_estimate_s, const std::vector<int>& nonnegative_arcs,
    std::optional<Vec6> initial_costate, const std::vector<double>& initial_switch_times_s,
    py::handle thrust_continuation, py::handle options, const std::string& name) {
  // NOLINTEND(bugprone-easily-swappable-parameters)
  optimal::MultiburnProblem p;
  optimal::MultiburnOptions o;
  p.name = name;
  if (gm) p.mu = *gm;
  if (body_radius_m) p.body_radius_m = *body_radius_m;
  if (g0) p.g0 = *g0;
  p.initial_state = multiburn_state_of(initial_state, "initial_state");
  p.final_state = multiburn_state_of(final_state, "final_state");
  p.thrust_N = thrust_N;
  p.isp_s = isp_s;
  p.mass_kg = mass_kg;
  for (std::size_t i = 0; i < burns.size(); ++i) {
    DictArg a(burns[i], "burns[" + std::to_string(i) + "]");
    optimal::BurnEstimate b;
    b.ignition_s = a.required<double>("ignition_estimate_s");
    b.cutoff_s = a.required<double>("cutoff_estimate_s");
    std::string direction = optimal::to_string(b.direction);
    a.get("direction", direction);
    b.direction = optimal::burn_direction_from_string(direction);
    a.get("vector", b.vector);
    a.finish({"ignition_estimate_s", "cutoff_estimate_s", "direction", "vector"});
    p.burns.push_back(b);
  }
  if (stages) {
    p.stages.clear();
    for (const auto& st : *stages) p.stages.push_back(optimal::stage_from_string(st));
  }
  p.final_time_estimate_s = final_time_estimate_s;
  p.nonnegative_arcs = nonnegative_arcs;
  p.initial_costate = std::move(initial_costate);
  p.initial_switch_times_s = initial_switch_times_s;
  if (!thrust_continuation.is_none()) {
    DictArg a(thrust_continuation, "thrust_continuation");
    optimal::ThrustContinuation c;
    c.start_thrust_N = a.required<double>("start_thrust_N");
    a.get("step_ratio", c.step_ratio);
    a.get("min_step_ratio", c.min_step_ratio);
    a.get("max_steps", c.max_steps);
    std::string stage = optimal::to_string(c.stage);
    a.get("stage", stage);
    c.stage = optimal::stage_from_string(stage);
    a.finish({"start_thrust_N", "step_ratio", "min_step_ratio", "max_steps", "stage"});
    p.thrust_continuation = c;
  }
  if (!options.is_none()) {
    DictArg a(options, "options");
    a.get("max_iterations", o.max_iterations);
    a.get("tolerance", o.tolerance);
    a.get("gamma0", o.gamma0);
    a.get("max_time_step", o.max_time_step);
    a.get("max_costate_step", o.max_costate_step);
    a.get("geodesic_acceleration", o.geodesic_acceleration);
    a.get("constrain_burns_and_interior_coasts", o.constrain_burns_and_interior_coasts);
    a.get("direction_tolerance_rad", o.direction_tolerance_rad);
    a.get("estimation_max_iterations", o.estimation_max_iterations);
    a.get("penalty_k", o.penalty_k);
    a.get("penalty_j", o.penalty_j);
    a.get("omega_segments", o.omega_segments);
    a.get("omega_fallback_segments", o.omega_fallback_segments);
    a.get("integration_tolerance", o.integration_tolerance);
    a.get("samples_per_arc", o.samples_per_arc);
    a.finish({"max_iterations", "tolerance", "gamma0", "max_time_step", "max_costate_step",
              "geodesic_acceleration", "constrain_burns_and_interior_coasts",
              "direction_tolerance_rad", "estimation_max_iterations", "penalty_k", "penalty_j",
              "omega_segments", "omega_fallback_segments", "integration_tolerance",
              "samples_per_arc"});
  }
  return {p, o};
}

/// The model of propagate() from its arguments.
propagation::ModelChoice model_of(const std::string& model, const std::string& central_body,
                                  bool j2, const std::vector<std::string>& third_bodies,
                                  const std::string& ephemeris, std::optional<double> mu,
                                  const std::optional<std::string>& system) {
  propagation::ModelChoice m;
  m.type = propagation::model_type_from_string(model);
  if (m.type == propagation::ModelType::Cr3bp) {
    if (mu.has_value() == system.has_value()) {
      throw InputError("model 'cr3bp': give exactly one of mu and system");
    }
    m.cr3bp_mu = mu ? *mu : dynamics::cr3bp_system(*system).mu;
    if (j2 || !third_bodies.empty()) {
      throw InputError("model 'cr3bp': j2 and third_bodies belong to two_body / ephemeris");
    }
    return m;
  }
  if (mu || system) throw InputError("mu and system belong to the cr3bp model");
  m.central = parse_body(central_body);
  m.j2 = j2;
  for (const auto& b : third_bodies) m.third_bodies.push_back(parse_body(b));
  if (m.type == propagation::ModelType::Ephemeris) m.ephemeris = make_ephemeris(ephemeris);
  return m;
}
}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "Targetkit's compiled core (use the package targetkit, docs/python.md).";
  m.attr("__version__") = TARGETKIT_VERSION;

  g_error = PyErr_NewExceptionWithDoc("targetkit.Error", "Base of the errors Targetkit raises.",
                                      PyExc_RuntimeError, nullptr);
  {
    py::tuple bases = py::make_tuple(py::handle(g_error), py::handle(PyExc_ValueError));
    g_input_error = PyErr_NewExceptionWithDoc(
        "targetkit.InputError",
        "Bad input, with the command line's message; attributes file, line, key (None when "
        "unknown).",
        bases.ptr(), nullptr);
  }
  g_numerical_error = PyErr_NewExceptionWithDoc(
      "targetkit.NumericalError",
      "A numerical method could not do what was asked (the command line's exit code 1).", g_error,
      nullptr);
  m.attr("Error") = py::handle(g_error);
  m.attr("InputError") = py::handle(g_input_error);
  m.attr("NumericalError") = py::handle(g_numerical_error);
  py::register_exception_translator(&translate);

  // ---- scenarios ---------------------------------------------------------------------------
  py::class_<Scenario>(m, "Scenario", "A scenario loaded and validated (io::load_scenario).")
      .def_property_readonly("name", [](const Scenario& s) { return s.loaded.name; })
      .def_property_readonly("kind", [](const Scenario& s) { return s.loaded.kind; })
      .def_property_readonly("file", [](const Scenario& s) { return s.loaded.doc.file(); })
      .def_property_readonly("warnings", [](const Scenario& s) { return s.loaded.warnings; })
      .def("solve", &solve,
           "Solves once (the GIL released): (result.json text, trajectory columns, trajectory "
           "rows, warnings).");
  m.def("load_file", &load_file, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Loads and validates a scenario file with --set overrides 'dotted.key=value'.");
  m.def("load_text", &load_text, py::arg("text"), py::arg("name"),
        py::arg("overrides") = std::vector<std::string>{},
        "Loads and validates scenario text (YAML or JSON); `name` stands for the file in "
        "messages.");

  // ---- two-body -----------------------------------------------------------------------------
  m.def(
      "kepler_propagate",
      [](double gm, const Vec6& x0, double dt) -> Eigen::Matrix<double, 6, 1> {
        return propagation::kepler_propagate(gm, x0, dt);
      },
      py::arg("gm"), py::arg("x0"), py::arg("dt"),
      R"(Two-body (Kepler) propagation in universal variables.

gm: gravitational parameter [m^3/s^2]; x0: initial state [x, y, z, vx, vy, vz] [m, m/s] in any
inertial frame centred on the body; dt: time of flight [s], either sign.
Returns the state at t0 + dt [m, m/s] in the frame of x0 (numpy array of 6).
Raises InputError (bad input) or NumericalError (no convergence).)");
  m.def(
      "kepler_propagate_with_stm",
      [](double gm, const Vec6& x0, double dt) {
        const auto r = propagation::kepler_propagate_with_stm(gm, x0, dt);
        return py::make_tuple(Eigen::Matrix<double, 6, 1>(r.x), Eigen::Matrix<double, 6, 6>(r.stm));
      },
      py::arg("gm"), py::arg("x0"), py::arg("dt"),
      R"(As kepler_propagate, plus the analytic state transition matrix.

Returns (x, stm): x the state at t0 + dt [m, m/s], stm the 6x6 Jacobian d x(t0 + dt) / d x0
(SI units, frame of x0).)");
  m.def(
      "lambert",
      [](const Vec3& r1, const Vec3& r2, double tof, double gm, bool prograde,
         int max_revolutions) {
        const auto sols = propagation::solve_lambert(r1, r2, tof, gm, prograde, max_revolutions);
        py::list out;
        for (const auto& s : sols) {
          py::dict d;
          d["v1"] = Eigen::Matrix<double, 3, 1>(s.v1);
          d["v2"] = Eigen::Matrix<double, 3, 1>(s.v2);
          d["revolutions"] = s.revolutions;
          d["low_path"] = s.low_path;
          out.append(d);
        }
        return out;
      },
      py::arg("r1"), py::arg("r2"), py::arg("tof"), py::arg("gm"), py::arg("prograde") = true,
      py::arg("max_revolutions") = 0,
      R"(Every Lambert arc from r1 to r2 in time tof (Izzo 2015), with up to max_revolutions
complete revolutions.

r1, r2: positions [m] in an inertial frame centred on the attracting body; tof: time of flight
[s] > 0; gm [m^3/s^2]; prograde: the transfer's angular momentum along +z.
Returns a list of dicts {v1, v2 [m/s] (frame of r1), revolutions, low_path}: M = 0 first, then
for each M = 1..max the two arcs (low_path True: the lower-energy one); families whose minimum
time of flight exceeds tof are absent.)");

  // ---- CR3BP periodic orbits ------------------------------------------------------------------
  m.def(
      "cr3bp_system",
      [](const std::string& name) {
        const auto s = dynamics::cr3bp_system(name);
        py::dict d;
        d["name"] = std::string(s.name);
        d["mu"] = s.mu;
        d["length_m"] = s.length_m;
        d["time_s"] = s.time_s;
        d["velocity_mps"] = s.velocity_mps();
        return d;
      },
      py::arg("name"),
      "A named CR3BP system ('earth-moon'): mu, characteristic length L* [m], time T* [s], "
      "velocity L*/T* [m/s].");
  m.def(
      "correct_periodic_orbit",
      [](double mu, const Vec6& x0, double period, const std::string& fixed,
         std::optional<double> value, bool planar, double tolerance, int max_iterations) {
        const auto f = fixed_of(fixed);
        const double v = value                                     ? *value
                         : f == propagation::FixedQuantity::X0     ? x0(0)
                         : f == propagation::FixedQuantity::Z0     ? x0(2)
                         : f == propagation::FixedQuantity::Period ? period
                                                                   : 0.0;
        if (!value && f == propagation::FixedQuantity::Jacobi) {
          throw InputError("value: fixed='jacobi' needs the Jacobi constant as value");
        }
        propagation::PeriodicOrbit o;
        {
          py::gil_scoped_release release;
          o = propagation::correct_symmetric_orbit(mu, {x0, period}, f, v, planar,
                                                   corrector(tolerance, max_iterations));
        }
        return orbit_dict(o);
      },
      py::arg("mu"), py::arg("x0"), py::arg("period"), py::arg("fixed") = "x0",
      py::arg("value") = py::none(), py::arg("planar") = false, py::arg("tolerance") = 1e-11,
      py::arg("max_iterations") = 40,
      R"(Corrects a guess to a symmetric periodic orbit of the CR3BP (differential correction on
the x-z plane crossing; the GIL is released).

Nondimensional rotating frame, barycentric, x from P1 to P2 (lengths in L*, times in T*).
mu: mass ratio m2/(m1+m2); x0: [x, 0, z, 0, vy, 0] (y, vx, vz ignored); period: full period T;
fixed: 'x0', 'z0', 'jacobi' or 'period', held at value (default: the guess's own); planar:
z = vz = 0. Returns a dict {x0, period, jacobi, stability_index, monodromy (6x6), iterations,
residual}. Raises NumericalError when Newton does not converge.)");
  m.def(
      "halo_orbit",
      [](double mu, int point, const std::string& branch, const std::string& fixed, double value,
         int occurrence) {
        if (branch != "northern" && branch != "southern") {
          throw InputError("branch: expected 'northern' or 'southern', found '" + branch + "'");
        }
        propagation::PeriodicOrbit o;
        const auto p = point_of(point);
        const auto f = fixed_of(fixed);
        {
          py::gil_scoped_release release;
          o = propagation::correct_halo(mu, p,
                                        branch == "northern" ? propagation::HaloBranch::Northern
                                                             : propagation::HaloBranch::Southern,
                                        f, value, std::nullopt, {}, occurrence);
        }
        return orbit_dict(o);
      },
      py::arg("mu"), py::arg("point"), py::arg("branch"), py::arg("fixed"), py::arg("value"),
      py::arg("occurrence") = 1,
      R"(A halo orbit about L1 or L2 (point 1 or 2) on the 'northern' (z > 0 at the crossings) or
'southern' branch, found from the Lyapunov bifurcation by continuation to the member whose
fixed quantity ('x0', 'z0', 'jacobi', 'period') equals value (nondimensional; occurrence: which
passage along the family). Same dict as correct_periodic_orbit. GIL released.)");
  m.def(
      "lyapunov_orbit",
      [](double mu, int point, const std::string& fixed, double value, int occurrence) {
        propagation::PeriodicOrbit o;
        const auto p = point_of(point);
        const auto f = fixed_of(fixed);
        {
          py::gil_scoped_release release;
          o = propagation::correct_lyapunov(mu, p, f, value, std::nullopt, {}, occurrence);
        }
        return orbit_dict(o);
      },
      py::arg("mu"), py::arg("point"), py::arg("fixed"), py::arg("value"),
      py::arg("occurrence") = 1,
      "A planar Lyapunov orbit about L1 or L2 (point 1 or 2) with 'x0', 'jacobi' or 'period' "
      "equal to value (nondimensional). Same dict as correct_periodic_orbit. GIL released.");
  m.def(
      "dro_orbit",
      [](double mu, const std::string& fixed, double value, int occurrence) {
        propagation::PeriodicOrbit o;
        const auto f = fixed_of(fixed);
        {
          py::gil_scoped_release release;
          o = propagation::correct_dro(mu, f, value, std::nullopt, {}, occurrence);
        }
        return orbit_dict(o);
      },
      py::arg("mu"), py::arg("fixed"), py::arg("value"), py::arg("occurrence") = 1,
      "A planar distant retrograde orbit about P2 with 'x0' (> 1 - mu), 'jacobi' or 'period' "
      "equal to value (nondimensional). Same dict as correct_periodic_orbit. GIL released.");

  // ---- propagation in a chosen model -----------------------------------------------------------
  m.def(
      "propagate",
      [](const Vec6& x0, double duration, const std::string& model, const std::string& central_body,
         bool j2, const std::vector<std::string>& third_bodies, const std::string& ephemeris,
         const std::string& epoch, std::optional<double> mu,
         const std::optional<std::string>& system, bool stm, std::optional<int> samples,
         std::optional<std::vector<double>> times, std::optional<double> rel_tol,
         std::optional<double> abs_tol) {
        const propagation::ModelChoice mc =
            model_of(model, central_body, j2, third_bodies, ephemeris, mu, system);
        if (samples && times) throw InputError("propagate: give samples or times, not both");
        if (samples && *samples < 1) {
          throw InputError("samples: expected at least 1, got " + std::to_string(*samples));
        }
        // Model time: TDB seconds since J2000 for the ephemeris model, else from 0.
        const double t0 =
            mc.type == propagation::ModelType::Ephemeris ? parse_epoch(epoch).tdb_seconds() : 0.0;
        std::vector<double> rel;
        if (times) {
          rel = *times;
        } else {
          const int n = samples.value_or(1);
          rel.push_back(0.0);
          for (int i = 1; i <= n; ++i) rel.push_back(duration * static_cast<double>(i) / n);
        }
        std::vector<double> at;
        at.reserve(rel.size());
        for (const double t : rel) at.push_back(t0 + t);
        propagation::IntegratorOptions io;
        if (rel_tol) io.rel_tol = *rel_tol;
        if (abs_tol) io.abs_tol = *abs_tol;
        propagation::ChosenModelPropagation r;
        {
          py::gil_scoped_release release;
          r = propagation::propagate_chosen_model(mc, t0, x0, t0 + duration, at, io, stm);
        }
        const auto n = static_cast<py::ssize_t>(r.x.size());
        py::array_t<double> xs({n, py::ssize_t{6}});
        auto w = xs.mutable_unchecked<2>();
        for (py::ssize_t i = 0; i < n; ++i)
          for (py::ssize_t j = 0; j < 6; ++j) w(i, j) = r.x[static_cast<std::size_t>(i)](j);
        py::dict d;
        d["t"] = py::array_t<double>(static_cast<py::ssize_t>(rel.size()), rel.data());
        d["x"] = xs;
        if (stm) {
          py::array_t<double> phis({n, py::ssize_t{6}, py::ssize_t{6}});
          auto p = phis.mutable_unchecked<3>();
          for (py::ssize_t i = 0; i < n; ++i)
            for (py::ssize_t j = 0; j < 6; ++j)
              for (py::ssize_t k = 0; k < 6; ++k)
                p(i, j, k) = r.stm[static_cast<std::size_t>(i)](j, k);
          d["stm"] = phis;
          d["final_stm"] = Eigen::Matrix<double, 6, 6>(r.final_stm);
        } else {
          d["stm"] = py::none();
          d["final_stm"] = py::none();
        }
        d["final_state"] = Eigen::Matrix<double, 6, 1>(r.final_state);
        d["model"] = propagation::to_string(mc.type);
        d["steps"] = r.stats.steps;
        d["rejected_steps"] = r.stats.rejected;
        d["evaluations"] = r.stats.evaluations;
        return d;
      },
      py::arg("x0"), py::arg("duration"), py::arg("model") = "two_body",
      py::arg("central_body") = "earth", py::arg("j2") = false,
      py::arg("third_bodies") = std::vector<std::string>{}, py::arg("ephemeris") = "analytic",
      py::arg("epoch") = "2000-01-01T12:00:00 TDB", py::arg("mu") = py::none(),
      py::arg("system") = py::none(), py::arg("stm") = false, py::arg("samples") = py::none(),
      py::arg("times") = py::none(), py::arg("rel_tol") = py::none(),
      py::arg("abs_tol") = py::none(),
      R"(Propagates a state in a chosen force model (DOP853, one propagation; states between steps
from its 7th-order dense output; the GIL is released). The models of the scenario kind
`propagate` (docs/scenarios.md):

model='two_body': point mass of central_body ('earth' or 'moon', DE440 GM), with j2=True its J2
  about the ICRF z axis. x0 [x, y, z, vx, vy, vz] [m, m/s] in inertial axes centred on the body,
  duration [s].
model='ephemeris': Sun-Earth-Moon point masses: central_body 'earth' or 'moon' plus third_bodies
  (a list of the other bodies' names) from ephemeris ('analytic', the embedded default, or
  'spk:PATH' of a JPL SPK kernel), optional j2; x0 [m, m/s] in ICRF centred on the central body
  at epoch (ISO-8601 with its scale, e.g. '2024-04-04T15:30:00 TDT'), duration [s].
model='cr3bp': circular restricted three-body problem of system ('earth-moon') or of mass ratio
  mu; x0 and duration nondimensional (L*, T*), barycentric rotating frame, x from P1 to P2.

samples: n uniform intervals (n + 1 states, the ends included); times: the sample times from the
start instead (model units, ordered, within [0, duration]); neither: the two ends. stm=True also
integrates the state transition matrix. rel_tol, abs_tol: the integrator's tolerances (default:
the library's IntegratorOptions, 1e-12 and 1e-12 in the model's units).
Returns a dict {t (from the start), x (n x 6), stm (n x 6 x 6 or None), final_state,
final_stm (6 x 6 or None), model, steps, rejected_steps, evaluations}.
Raises InputError for bad input, NumericalError when the integrator fails.)");

  // ---- OPBURN ------------------------------------------------------------------------------
  m.def(
      "multiburn",
      [](py::handle initial_state, py::handle final_state, double thrust_N, double isp_s,
         double mass_kg, const py::list& burns, std::optional<double> gm,
         std::optional<double> body_radius_m, std::optional<double> g0,
         std::optional<std::vector<std::string>> stages,
         std::optional<double> final_time_estimate_s, const std::vector<int>& nonnegative_arcs,
         std::optional<Vec6> initial_costate, const std::vector<double>& initial_switch_times_s,
         py::handle thrust_continuation, py::handle options, const std::string& name,
         const std::string& epoch) {
        const auto [p, o] = multiburn_of(
            initial_state, final_state, thrust_N, isp_s, mass_kg, burns, gm, body_radius_m, g0,
            std::move(stages), final_time_estimate_s, nonnegative_arcs, std::move(initial_costate),
            initial_switch_times_s, thrust_continuation, options, name);
        const Epoch e = parse_epoch(epoch);
        std::optional<io::RunOutput> out;
        double wall = 0.0;
        {
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          out.emplace(io::multiburn_output(p, optimal::solve_multiburn(p, o), e));
          flag_unmet_constraints(out->result);  // as io::solve_scenario
          wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        }
        const io::ResultMeta meta{name, "", "multiburn_optimization", e, wall, {}, ""};
        nlohmann::json doc = io::result_to_json(out->result, meta, out->block);
        doc["scenario"] = {{"name", name}, {"epoch", doc["scenario"]["epoch"]}};
        std::vector<std::string> warnings;
        for (const auto& w : doc["warnings"]) warnings.push_back(w.get<std::string>());
        return py::make_tuple(doc.dump(), out->result.trajectory.columns,
                              table_rows(out->result.trajectory), warnings);
      },
      py::arg("initial_state"), py::arg("final_state"), py::arg("thrust_N"), py::arg("isp_s"),
      py::arg("mass_kg"), py::arg("burns"), py::arg("gm") = py::none(),
      py::arg("body_radius_m") = py::none(), py::arg("g0") = py::none(),
      py::arg("stages") = py::none(), py::arg("final_time_estimate_s") = py::none(),
      py::arg("nonnegative_arcs") = std::vector<int>{}, py::arg("initial_costate") = py::none(),
      py::arg("initial_switch_times_s") = std::vector<double>{},
      py::arg("thrust_continuation") = py::none(), py::arg("options") = py::none(),
      py::arg("name") = "multiburn", py::arg("epoch") = "2000-01-01T12:00:00 TDB",
      "OPBURN's chain (optimal::solve_multiburn); targetkit.multiburn documents it. Returns "
      "(result.json text, trajectory columns, trajectory rows, warnings).");

  // ---- powered-descent guidance ---------------------------------------------------------------
  py::class_<descent::DescentSolution>(
      m, "GuidanceSolution",
      "One powered-descent guidance solution (Rea & Bishop), guidance frame: topocentric, X "
      "east, Y north, Z up [m, m/s, s].")
      .def_property_readonly(
          "ok", [](const descent::DescentSolution& s) { return s.ok(); }, "a solution was found")
      .def_property_readonly(
          "status",
          [](const descent::DescentSolution& s) { return std::string(to_string(s.status)); })
      .def_property_readonly(
          "reason",
          [](const descent::DescentSolution& s) { return std::string(to_string(s.reason)); },
          "why it is infeasible ('none' when ok)")
      .def_property_readonly(
          "structure",
          [](const descent::DescentSolution& s) { return std::string(to_string(s.structure)); })
      .def_readonly("time_of_flight", &descent::DescentSolution::time_of_flight,
                    "time to go tau_o [s]")
      .def_readonly("performance_index", &descent::DescentSolution::performance_index,
                    "J = integral of a_T dt [m/s]")
      .def_property_readonly(
          "c_v",
          [](const descent::DescentSolution& s) { return Eigen::Matrix<double, 3, 1>(s.c_v); },
          "primer C_V (guidance frame)")
      .def_property_readonly(
          "c_r",
          [](const descent::DescentSolution& s) { return Eigen::Matrix<double, 3, 1>(s.c_r); },
          "primer C_R [1/s] (guidance frame)")
      .def_readonly("certified_minimum", &descent::DescentSolution::certified_minimum)
      .def_readonly("warm_started", &descent::DescentSolution::warm_started)
      .def_readonly("dual_iterations", &descent::DescentSolution::dual_iterations)
      .def_readonly("passes_below_surface", &descent::DescentSolution::passes_below_surface)
      .def(
          "thrust_accel",
          [](const descent::DescentSolution& s, double t) {
            return Eigen::Matrix<double, 3, 1>(s.thrust_accel(t));
          },
          py::arg("t"),
          "commanded thrust acceleration a_T u [m/s^2] t [s] after the call (clamped to the arc)")
      .def(
          "state_at",
          [](const descent::DescentSolution& s, double t) {
            const auto x = s.state_at(t);
            return py::make_tuple(Eigen::Matrix<double, 3, 1>(x.position),
                                  Eigen::Matrix<double, 3, 1>(x.velocity));
          },
          py::arg("t"), "(position [m], velocity [m/s]) t [s] after the call, closed form");
  m.def(
      "topocentric_state",
      [](double range_north_m, double range_east_m, double altitude_m, double speed_mps,
         double flight_path_deg, double azimuth_deg) {
        constexpr double kDeg = 3.14159265358979323846 / 180.0;
        const Vec6 x =
            descent::topocentric_state(range_north_m, range_east_m, altitude_m, speed_mps,
                                       flight_path_deg * kDeg, azimuth_deg * kDeg);
        return py::make_tuple(Eigen::Matrix<double, 3, 1>(x.head<3>()),
                              Eigen::Matrix<double, 3, 1>(x.tail<3>()));
      },
      py::arg("range_north_m"), py::arg("range_east_m"), py::arg("altitude_m"),
      py::arg("speed_mps"), py::arg("flight_path_deg"), py::arg("azimuth_deg"),
      R"(Guidance-frame state from Rea & Bishop's Table 1 quantities: range north and east of the
target [m], altitude [m], speed [m/s], flight-path angle [deg] (positive up), azimuth [deg]
(from north toward east). Returns (position [m], velocity [m/s]), X east, Y north, Z up.)");
  m.def(
      "descent_guidance",
      // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): the Python keyword arguments
      [](py::handle position, py::handle velocity, py::handle target_position,
         py::handle target_velocity, py::handle gravity, double thrust_accel,
         std::optional<double> min_thrust_accel, const descent::DescentSolution* previous,
         double since_previous) {
        // The closed-loop simulation's own guidance laws (sim/guidance.hpp), called as the
        // simulation calls them.
        static const sim::GuidanceLaw kConstant =
            sim::constant_acceleration_guidance(descent::guidance_default_options(), true);
        static const sim::GuidanceLaw kBounded = sim::bounded_acceleration_guidance();
        descent::DescentProblem p;
        p.position = vec3_of(position, "position");
        p.velocity = vec3_of(velocity, "velocity");
        p.target_position = vec3_of(target_position, "target_position");
        p.target_velocity = vec3_of(target_velocity, "target_velocity");
        p.gravity = vec3_of(gravity, "gravity");
        p.accel = {min_thrust_accel.value_or(thrust_accel), thrust_accel};
        const sim::GuidanceContext ctx{previous, since_previous};
        py::gil_scoped_release release;
        return min_thrust_accel ? kBounded(p, ctx) : kConstant(p, ctx);
      },
      py::arg("position"), py::arg("velocity"), py::arg("target_position"),
      py::arg("target_velocity"), py::arg("gravity"), py::arg("thrust_accel"),
      py::arg("min_thrust_accel") = py::none(), py::arg("previous") = py::none(),
      py::arg("since_previous") = 0.0,
      R"(One powered-descent guidance call (Rea & Bishop section XII): the fuel-optimal arc from
the state to the target at constant thrust acceleration (or bounded, min_thrust_accel <= a_T <=
thrust_accel, section IX). The GIL is released during the solve.

Guidance frame: topocentric at the target, X east, Y north, Z up. position [m], velocity [m/s],
target_position [m], target_velocity [m/s], gravity: the uniform gravity vector to use [m/s^2]
(e.g. (0, 0, -g_o + V_h^2/R), eq 109); thrust_accel: a_T (a_Tmax) [m/s^2].
previous, since_previous [s]: warm start from an earlier call's solution that long ago (constant
law only; its answer is kept only when certified, the same as a cold call).
Returns a GuidanceSolution (check .ok; .thrust_accel(t) is the command t seconds after the
call). Raises InputError for non-finite input or a_T <= 0.)");

  // For bench/python_guidance_overhead.py: the same call from C++, `n` times, mean seconds.
  m.def(
      "_time_guidance_cpp",
      [](const Vec3& position, const Vec3& velocity, const Vec3& target_position,
         const Vec3& target_velocity, const Vec3& gravity, double thrust_accel, int n) {
        py::gil_scoped_release release;
        const descent::GuidanceTarget target{target_position, target_velocity};
        const descent::ThrustAccelBounds bounds{thrust_accel, thrust_accel};
        double sink = 0.0;
        const auto t0 = std::chrono::steady_clock::now();
        for (int i = 0; i < n; ++i) {
          const auto s = descent::descent_guidance(position, velocity, target, gravity, bounds);
          sink += s.time_of_flight;
        }
        const double dt =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        volatile double keep = sink;
        (void)keep;
        return dt / n;
      },
      py::arg("position"), py::arg("velocity"), py::arg("target_position"),
      py::arg("target_velocity"), py::arg("gravity"), py::arg("thrust_accel"), py::arg("n"));
}
