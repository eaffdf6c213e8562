// Direct-shooting reference solution of the multiburn problem (see the header).
#include "targetkit/optimal/reference/direct_multiburn.hpp"

#include <fmt/format.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/gravity.hpp"
#include "targetkit/propagation/integrator.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/variational.hpp"

namespace targetkit::optimal::reference {
namespace {

constexpr int kFinalRows = 6;

/// Problem constants in canonical units (length |R0|, time sqrt(|R0|^3/mu), mu = 1).
struct Canonical {
  double length = 1.0, time = 1.0, speed = 1.0;
  Vec6 x0 = Vec6::Zero(), xf = Vec6::Zero();
  double thrust = 0.0;  ///< [kg * length / time^2]
  double mdot = 0.0;    ///< [kg / time]
  double mass = 0.0;    ///< [kg]
  double c = 0.0;       ///< exhaust velocity [m/s]
  int burns = 0;
  int degree = 0;
  int steps = 0;
};

Canonical canonical(const MultiburnProblem& p, const DirectMultiburnOptions& o) {
  Canonical k;
  k.length = p.initial_state.head<3>().norm();
  k.time = std::sqrt(k.length * k.length * k.length / p.mu);
  k.speed = k.length / k.time;
  k.x0 << p.initial_state.head<3>() / k.length, p.initial_state.tail<3>() / k.speed;
  k.xf << p.final_state.head<3>() / k.length, p.final_state.tail<3>() / k.speed;
  k.c = p.isp_s * p.g0;
  k.thrust = p.thrust_N / (k.length / (k.time * k.time));
  k.mdot = p.thrust_N / k.c * k.time;
  k.mass = p.mass_kg;
  k.burns = static_cast<int>(p.burns.size());
  k.degree = o.steering_degree;
  k.steps = o.steps_per_burn;
  return k;
}

/// Chebyshev series sum a_k T_k(tau), tau in [-1, 1].
double chebyshev(const double* a, int degree, double tau) {
  double t0 = 1.0, t1 = tau, sum = a[0];
  if (degree >= 1) sum += a[1] * tau;
  for (int k = 2; k <= degree; ++k) {
    const double t2 = 2.0 * tau * t1 - t0;
    sum += a[k] * t2;
    t0 = t1;
    t1 = t2;
  }
  return sum;
}

/// Unit thrust direction from the steering angles in the local frame of x.
Vec3 steering_direction(const Vec6& x, double alpha, double beta) {
  const Vec3 r = x.head<3>();
  const Vec3 h = r.cross(x.tail<3>());
  const Vec3 er = r.normalized();
  const Vec3 en = h.normalized();
  const Vec3 et = en.cross(er);
  return std::cos(beta) * (std::cos(alpha) * et + std::sin(alpha) * er) + std::sin(beta) * en;
}

/// One burn in normalized time s in [0, 1]: dX/ds = d f(X, t_s + s d), thrust T/m(s) along the
/// steering direction, m(s) = m_start - mdot d s. Smooth through d = 0.
struct BurnArc {
  using State = Vec6;
  double duration = 0.0;
  double m_start = 0.0;
  double mdot = 0.0;
  double thrust = 0.0;
  const double* alpha = nullptr;
  const double* beta = nullptr;
  int degree = 0;

  [[nodiscard]] State derivative(double s, const State& x) const {
    const double tau = 2.0 * s - 1.0;
    const Vec3 u =
        steering_direction(x, chebyshev(alpha, degree, tau), chebyshev(beta, degree, tau));
    const double m = m_start - mdot * duration * s;
    State dx;
    dx.head<3>() = x.tail<3>();
    dx.tail<3>() = dynamics::point_mass_acceleration(1.0, x.head<3>()) + (thrust / m) * u;
    return duration * dx;
  }
};

/// Integrates one burn with exactly `steps` equal DOP853 steps (loose tolerances, so no step is
/// rejected and every step is capped at 1/steps).
Vec6 integrate_burn(const BurnArc& arc, const Vec6& x, int steps) {
  propagation::IntegratorOptions io;
  io.rel_tol = 1e6;
  io.abs_tol = 1e6;
  io.initial_step = 1.0 / steps;
  io.max_step = 1.0 / steps;
  io.max_steps = 4L * steps + 16;
  const propagation::StateSystem<BurnArc> sys{&arc};
  propagation::Dop853<propagation::StateSystem<BurnArc>> stepper(sys, io);
  Vec6 y = x;
  stepper.integrate(0.0, y, 1.0);
  return y;
}

/// Trajectory pieces at a variable vector: the state at every switch and the burn masses.
struct Flight {
  Vec6 final_state = Vec6::Zero();
  std::vector<double> m_start, m_end;
};

Flight fly(const Canonical& k, const double* x) {
  Flight f;
  const int n = k.burns;
  const int nc = k.degree + 1;
  Vec6 state = propagation::kepler_propagate(1.0, k.x0, x[0]);
  double m = k.mass;
  for (int i = 0; i < n; ++i) {
    BurnArc arc;
    arc.duration = x[2 * i + 1] - x[2 * i];
    arc.m_start = m;
    arc.mdot = k.mdot;
    arc.thrust = k.thrust;
    arc.alpha = x + (2 * n + 1) + 2 * nc * i;
    arc.beta = arc.alpha + nc;
    arc.degree = k.degree;
    state = integrate_burn(arc, state, k.steps);
    f.m_start.push_back(m);
    m -= k.mdot * arc.duration;
    f.m_end.push_back(m);
    const double coast = x[2 * i + 2] - x[2 * i + 1];
    state = propagation::kepler_propagate(1.0, state, coast);
  }
  f.final_state = state;
  return f;
}

int variable_count(const Canonical& k) { return 2 * k.burns + 1 + 2 * k.burns * (k.degree + 1); }

class DirectNlp : public Ipopt::TNLP {
 public:
  DirectNlp(const Canonical& k, const DirectMultiburnOptions& o, std::vector<double> x0,
            DirectMultiburnResult& out)
      : k_(k), o_(o), x0_(std::move(x0)), out_(out), n_(variable_count(k)) {}

  // Constraints: 6 final-state rows, then one row per burn and interior coast duration.
  [[nodiscard]] int linear_rows() const { return 2 * k_.burns - 1; }

  // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): Ipopt::TNLP's signature
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = n_;
    m = kFinalRows + linear_rows();
    nnz_jac = kFinalRows * n_ + 2 * linear_rows();
    nnz_h = 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    for (int j = 0; j < n_; ++j) {
      xl[j] = -1e19;
      xu[j] = 1e19;
    }
    for (const auto& [index, t] : o_.fixed_switch_times) {
      xl[index - 1] = xu[index - 1] = t / k_.time;
    }
    for (int r = 0; r < kFinalRows; ++r) gl[r] = gu[r] = 0.0;
    for (int r = 0; r < linear_rows(); ++r) {
      gl[kFinalRows + r] = 0.0;
      gu[kFinalRows + r] = 1e19;
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) std::copy(x0_.begin(), x0_.end(), x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = 0.0;
    for (int i = 0; i < k_.burns; ++i) f += x[2 * i + 1] - x[2 * i];
    return true;
  }
  bool eval_grad_f(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number* g) override {
    std::fill(g, g + n_, 0.0);
    for (int i = 0; i < k_.burns; ++i) {
      g[2 * i + 1] = 1.0;
      g[2 * i] = -1.0;
    }
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    Vec6 r;
    try {
      r = fly(k_, x).final_state - k_.xf;
    } catch (const Error& e) {  // e.g. a Kepler arc that does not converge: reject the point
      out_.message = e.what();
      return false;
    }
    for (int i = 0; i < kFinalRows; ++i) g[i] = r(i);
    for (int i = 0; i < linear_rows(); ++i) g[kFinalRows + i] = x[i + 1] - x[i];
    return std::isfinite(r.sum());
  }
  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* vals) override {
    if (vals == nullptr) {
      int e = 0;
      for (int r = 0; r < kFinalRows; ++r) {
        for (int j = 0; j < n_; ++j, ++e) {
          rows[e] = r;
          cols[e] = j;
        }
      }
      for (int i = 0; i < linear_rows(); ++i) {
        rows[e] = kFinalRows + i;
        cols[e++] = i;
        rows[e] = kFinalRows + i;
        cols[e++] = i + 1;
      }
      return true;
    }
    // Fourth-order central differences: (-f(+2h) + 8 f(+h) - 8 f(-h) + f(-2h)) / 12h.
    std::vector<double> xp(x, x + n_);
    int e = 0;
    std::vector<Vec6> col(n_);
    try {
      for (int j = 0; j < n_; ++j) {
        const double h = o_.fd_step * std::max(1.0, std::abs(x[j]));
        auto at = [&](double dx) {
          xp[j] = x[j] + dx;
          Vec6 v = fly(k_, xp.data()).final_state;
          xp[j] = x[j];
          return v;
        };
        col[j] = (-at(2 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2 * h)) / (12.0 * h);
      }
    } catch (const Error& e) {
      out_.message = e.what();
      return false;
    }
    for (int r = 0; r < kFinalRows; ++r) {
      for (int j = 0; j < n_; ++j) vals[e++] = col[j](r);
    }
    for (int i = 0; i < linear_rows(); ++i) {
      vals[e++] = -1.0;
      vals[e++] = 1.0;
    }
    return std::isfinite(vals[0]);
  }
  void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index, const Ipopt::Number* x,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                         const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    out_.ipopt_status = static_cast<int>(status);
    out_.converged = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
    out_.switch_times_s.assign(1, 0.0);
    for (int i = 0; i <= 2 * k_.burns; ++i) out_.switch_times_s.push_back(x[i] * k_.time);
    out_.steering.assign(x + 2 * k_.burns + 1, x + n_);
    const Flight f = fly(k_, x);
    out_.burn_dv_mps.clear();
    out_.total_dv_mps = 0.0;
    for (int i = 0; i < k_.burns; ++i) {
      out_.burn_dv_mps.push_back(k_.c * std::log(f.m_start[i] / f.m_end[i]));
      out_.total_dv_mps += out_.burn_dv_mps.back();
    }
    out_.propellant_kg = k_.mass - f.m_end.back();
    const Vec6 r = f.final_state - k_.xf;
    out_.final_position_error_m = r.head<3>().norm() * k_.length;
    out_.final_velocity_error_mps = r.tail<3>().norm() * k_.speed;
  }

 private:
  const Canonical& k_;
  const DirectMultiburnOptions& o_;
  std::vector<double> x0_;
  DirectMultiburnResult& out_;
  int n_;
};

void check(const MultiburnProblem& p, const DirectMultiburnStart& s,
           const DirectMultiburnOptions& o) {
  const int n = static_cast<int>(p.burns.size());
  if (n < 1) throw InputError("direct multiburn: the problem has no burns");
  if (o.steering_degree < 0 || o.steering_degree > 30) {
    throw InputError(fmt::format("direct multiburn: steering_degree must be in [0, 30], got {}",
                                 o.steering_degree));
  }
  if (o.steps_per_burn < 4) {
    throw InputError(
        fmt::format("direct multiburn: steps_per_burn must be >= 4, got {}", o.steps_per_burn));
  }
  if (!(o.fd_step > 0.0 && o.fd_step < 0.1)) {
    throw InputError(
        fmt::format("direct multiburn: fd_step must be in (0, 0.1), got {}", o.fd_step));
  }
  if (static_cast<int>(s.switch_times_s.size()) != 2 * n + 1) {
    throw InputError(
        fmt::format("direct multiburn: the start needs {} switch times t1 ... t2n+1, got {}",
                    2 * n + 1, s.switch_times_s.size()));
  }
  const std::size_t nsteer = 2 * n * (o.steering_degree + 1);
  if (s.steering.size() != nsteer && static_cast<int>(s.ignition_directions.size()) != n) {
    throw InputError(fmt::format(
        "direct multiburn: the start needs {} ignition directions or {} steering coefficients", n,
        nsteer));
  }
  for (const auto& [index, t] : o.fixed_switch_times) {
    if (index < 1 || index > 2 * n || !std::isfinite(t)) {
      throw InputError(fmt::format(
          "direct multiburn: fixed switch time index must be in [1, {}] with a finite time, "
          "got ({}, {})",
          2 * n, index, t));
    }
  }
  if (!(p.thrust_N > 0.0 && p.isp_s > 0.0 && p.mass_kg > 0.0 && p.mu > 0.0)) {
    throw InputError("direct multiburn: thrust, Isp, mass and mu must be positive");
  }
}

/// Variable vector of a start; ignition directions become constant local-frame angles.
std::vector<double> initial_variables(const Canonical& k, const DirectMultiburnStart& s,
                                      const DirectMultiburnOptions& o) {
  std::vector<double> x(variable_count(k), 0.0);
  for (int i = 0; i <= 2 * k.burns; ++i) x[i] = s.switch_times_s[i] / k.time;
  for (const auto& [index, t] : o.fixed_switch_times) x[index - 1] = t / k.time;
  const int nc = k.degree + 1;
  const int base = 2 * k.burns + 1;
  if (s.steering.size() == 2 * static_cast<std::size_t>(k.burns) * static_cast<std::size_t>(nc)) {
    std::copy(s.steering.begin(), s.steering.end(), x.begin() + base);
    return x;
  }
  for (int i = 0; i < k.burns; ++i) {
    // State at ignition with the burns before already set.
    Canonical upto = k;
    upto.burns = i;
    std::vector<double> xi(x.begin(), x.begin() + 2 * i + 1);
    xi.insert(xi.end(), x.begin() + base, x.begin() + base + 2 * nc * i);
    const Vec6 state = fly(upto, xi.data()).final_state;
    // fly() ends at xi[2i] = t_{2i+1} (ignition of burn i) through the coast before it.
    const Vec3 r = state.head<3>();
    const Vec3 en = r.cross(state.tail<3>()).normalized();
    const Vec3 er = r.normalized();
    const Vec3 et = en.cross(er);
    const Vec3 u = s.ignition_directions[i].normalized();
    x[base + 2 * nc * i] = std::atan2(u.dot(er), u.dot(et));
    x[base + 2 * nc * i + nc] = std::asin(std::clamp(u.dot(en), -1.0, 1.0));
  }
  return x;
}

}  // namespace

DirectMultiburnStart start_from(const MultiburnResult& solution) {
  DirectMultiburnStart s;
  s.switch_times_s.assign(solution.switch_times_s.begin() + 1, solution.switch_times_s.end());
  for (const BurnReport& b : solution.burns) s.ignition_directions.push_back(b.start_direction);
  return s;
}

Vec6 direct_final_residual(const MultiburnProblem& problem, const DirectMultiburnOptions& options,
                           const std::vector<double>& x) {
  const Canonical k = canonical(problem, options);
  if (static_cast<int>(x.size()) != variable_count(k)) {
    throw InputError(fmt::format("direct multiburn: expected {} variables, got {}",
                                 variable_count(k), x.size()));
  }
  return fly(k, x.data()).final_state - k.xf;
}

namespace {

DirectMultiburnResult solve_once(const MultiburnProblem& problem, const DirectMultiburnStart& start,
                                 const DirectMultiburnOptions& options) {
  const Canonical k = canonical(problem, options);
  DirectMultiburnResult out;
  Ipopt::SmartPtr<Ipopt::TNLP> nlp =
      new DirectNlp(k, options, initial_variables(k, start, options), out);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetNumericValue("acceptable_tol", 1e3 * options.tol);
  app->Options()->SetNumericValue("acceptable_constr_viol_tol", 1e-11);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetNumericValue("tol", options.tol);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-12);
  app->Options()->SetIntegerValue("max_iter", options.max_iter);
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetIntegerValue("limited_memory_max_history", 50);
  // No options file: an ipopt.opt in the working directory would silently change the solve.
  if (app->Initialize("") != Ipopt::Solve_Succeeded) return out;
  const Ipopt::ApplicationReturnStatus st = app->OptimizeTNLP(nlp);
  out.iterations = Ipopt::IsValid(app->Statistics()) ? app->Statistics()->IterationCount() : 0;
  out.converged =
      out.converged && (st == Ipopt::Solve_Succeeded || st == Ipopt::Solved_To_Acceptable_Level);
  return out;
}

/// Steering coefficients of degree `from` padded with zeros to degree `to`.
std::vector<double> raise_degree(const std::vector<double>& c, int burns, int from, int to) {
  std::vector<double> out(2 * burns * (to + 1), 0.0);
  for (int series = 0; series < 2 * burns; ++series) {
    for (int k = 0; k <= from; ++k) out[series * (to + 1) + k] = c[series * (from + 1) + k];
  }
  return out;
}

}  // namespace

DirectMultiburnResult solve_direct(const MultiburnProblem& problem,
                                   const DirectMultiburnStart& start,
                                   const DirectMultiburnOptions& options) {
  check(problem, start, options);
  const int burns = static_cast<int>(problem.burns.size());
  const std::size_t full = 2 * burns * (options.steering_degree + 1);
  if (start.steering.size() == full || options.steering_degree == 0) {
    return solve_once(problem, start, options);
  }
  // Steering-degree continuation from constant angles: degree 0, 1, 2, 4, ... up to K, each
  // solve started from the last converged one. A start with constant local-frame angles is far
  // from the optimal steering of a long burn, and the full problem started there can wander
  // along the nearly free directions of a multi-burn transfer.
  DirectMultiburnStart s = start;
  s.steering.clear();
  DirectMultiburnOptions o = options;
  int total_iterations = 0;
  for (int degree = 0;;) {
    o.steering_degree = degree;
    DirectMultiburnResult r = solve_once(problem, s, o);
    total_iterations += r.iterations;
    if (degree == options.steering_degree) {
      r.iterations = total_iterations;
      return r;
    }
    const int next = std::min(options.steering_degree, degree == 0 ? 1 : 2 * degree);
    if (r.converged) {
      s.switch_times_s.assign(r.switch_times_s.begin() + 1, r.switch_times_s.end());
      s.steering = raise_degree(r.steering, burns, degree, next);
    } else if (!s.steering.empty()) {
      s.steering = raise_degree(s.steering, burns, degree, next);
    }
    degree = next;
  }
}

DirectMultiburnResult walk_switch_time(const MultiburnProblem& problem, DirectMultiburnStart start,
                                       int k, double target_s, double max_step_s,
                                       const DirectMultiburnOptions& options) {
  check(problem, start, options);
  const int n = static_cast<int>(problem.burns.size());
  if (k < 1 || k > 2 * n || !std::isfinite(target_s)) {
    throw InputError(fmt::format(
        "direct multiburn: walk_switch_time needs 1 <= k <= {} and a finite target, got ({}, {})",
        2 * n, k, target_s));
  }
  if (!(max_step_s > 0.0)) {
    throw InputError(fmt::format("direct multiburn: max_step_s must be > 0 s, got {}", max_step_s));
  }
  DirectMultiburnOptions o = options;
  o.fixed_switch_times.emplace_back(k, 0.0);
  const double from = start.switch_times_s[k - 1];
  const int steps =
      std::max(1, static_cast<int>(std::ceil(std::abs(target_s - from) / max_step_s)));
  DirectMultiburnResult r;
  int total_iterations = 0;
  for (int i = 1; i <= steps; ++i) {
    const double t = from + (target_s - from) * i / steps;
    const double shift = t - start.switch_times_s[k - 1];
    start.switch_times_s[k - 1] = t;
    start.switch_times_s[k] += shift;
    o.fixed_switch_times.back().second = t;
    r = solve_direct(problem, start, o);
    total_iterations += r.iterations;
    if (!r.converged) break;
    start.switch_times_s.assign(r.switch_times_s.begin() + 1, r.switch_times_s.end());
    start.steering = r.steering;
  }
  r.iterations = total_iterations;
  return r;
}

}  // namespace targetkit::optimal::reference
