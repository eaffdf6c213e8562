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
#include <string>
#include <utility>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/scenario.hpp"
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

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const InputError& e) {
    py::object cls = py::reinterpret_borrow<py::object>(g_input_error);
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
  const TrajectoryTable& t = solved->out.result.trajectory;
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
  return py::make_tuple(solved->doc.dump(), t.columns, rows, solved->warnings);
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
  py::object seq = py::reinterpret_steal<py::object>(PySequence_Fast(h.ptr(), ""));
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
      [](py::handle position, py::handle velocity, py::handle target_position,
         py::handle target_velocity, py::handle gravity, double thrust_accel,
         std::optional<double> min_thrust_accel, const descent::DescentSolution* previous,
         double since_previous) {
        // The closed-loop simulation's own guidance laws (sim/guidance.hpp), called as the
        // simulation calls them.
        static const sim::GuidanceLaw constant =
            sim::constant_acceleration_guidance(descent::guidance_default_options(), true);
        static const sim::GuidanceLaw bounded = sim::bounded_acceleration_guidance();
        descent::DescentProblem p;
        p.position = vec3_of(position, "position");
        p.velocity = vec3_of(velocity, "velocity");
        p.target_position = vec3_of(target_position, "target_position");
        p.target_velocity = vec3_of(target_velocity, "target_velocity");
        p.gravity = vec3_of(gravity, "gravity");
        p.accel = {min_thrust_accel.value_or(thrust_accel), thrust_accel};
        const sim::GuidanceContext ctx{previous, since_previous};
        py::gil_scoped_release release;
        return min_thrust_accel ? bounded(p, ctx) : constant(p, ctx);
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
