// OPBURN driver: validation, the stage chain costate estimate -> omega -> inverse square, the
// modified Newton/gradient iteration with the penalty of the appendix (NASA TN D-7882
// eqs A1-A13), and the solution report.
#include "targetkit/optimal/multiburn.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "multiburn_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/gravity.hpp"
#include "targetkit/optimal/coast_arc.hpp"
#include "targetkit/optimal/primer_thrust_model.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace targetkit::optimal {

std::string to_string(BurnDirection d) {
  switch (d) {
    case BurnDirection::Posigrade:
      return "posigrade";
    case BurnDirection::Retrograde:
      return "retrograde";
    case BurnDirection::OrbitNormal:
      return "orbit_normal";
    case BurnDirection::AntiNormal:
      return "anti_normal";
    case BurnDirection::Vector:
      return "vector";
  }
  return "posigrade";
}

BurnDirection burn_direction_from_string(const std::string& text) {
  for (auto d : {BurnDirection::Posigrade, BurnDirection::Retrograde, BurnDirection::OrbitNormal,
                 BurnDirection::AntiNormal, BurnDirection::Vector}) {
    if (to_string(d) == text) return d;
  }
  throw InputError(fmt::format(
      "burn direction must be one of posigrade, retrograde, orbit_normal, anti_normal, vector; "
      "got '{}'",
      text));
}

std::string to_string(Stage s) {
  switch (s) {
    case Stage::CostateEstimate:
      return "costate_estimate";
    case Stage::Omega:
      return "omega";
    case Stage::InverseSquare:
      return "inverse_square";
  }
  return "omega";
}

Stage stage_from_string(const std::string& text) {
  for (auto s : {Stage::CostateEstimate, Stage::Omega, Stage::InverseSquare}) {
    if (to_string(s) == text) return s;
  }
  throw InputError(
      fmt::format("stage must be one of costate_estimate, omega, inverse_square; got '{}'", text));
}

double impulsive_hohmann_plane_change(double mu, double r1, double r2, double di_deg,
                                      double* first_split_deg) {
  if (!(mu > 0.0) || !(r1 > 0.0) || !(r2 > 0.0)) {
    throw InputError(fmt::format(
        "impulsive_hohmann_plane_change: mu, r1, r2 must be > 0, got {}, {}, {}", mu, r1, r2));
  }
  const double a = 0.5 * (r1 + r2);
  const double vc1 = std::sqrt(mu / r1), vc2 = std::sqrt(mu / r2);
  const double vp = std::sqrt(mu * (2.0 / r1 - 1.0 / a));  // vis-viva
  const double va = std::sqrt(mu * (2.0 / r2 - 1.0 / a));
  const double d2r = constants::kPi / 180.0;
  auto total = [&](double s) {
    const double dv1 = std::sqrt(vc1 * vc1 + vp * vp - 2.0 * vc1 * vp * std::cos(s * d2r));
    const double dv2 =
        std::sqrt(va * va + vc2 * vc2 - 2.0 * va * vc2 * std::cos((di_deg - s) * d2r));
    return dv1 + dv2;
  };
  // Golden-section search for the split (the total is convex in it).
  double lo = 0.0, hi = di_deg;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int i = 0; i < 200; ++i) {
    const double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    if (total(x1) < total(x2)) {
      hi = x2;
    } else {
      lo = x1;
    }
  }
  const double s = 0.5 * (lo + hi);
  if (first_split_deg) *first_split_deg = s;
  return total(s);
}

double estimated_propellant_kg(const MultiburnProblem& p) {
  double burn_time = 0.0;
  for (const auto& b : p.burns) burn_time += b.cutoff_s - b.ignition_s;
  const double thrust = p.thrust_continuation ? p.thrust_continuation->start_thrust_N : p.thrust_N;
  return thrust / (p.isp_s * p.g0) * burn_time;
}

namespace {

using detail::ArcModel;
using detail::Evaluation;
using detail::ModelOptions;
using detail::Setup;

void validate(const MultiburnProblem& p, const MultiburnOptions& o) {
  auto fail = [](const std::string& m) { throw InputError("multiburn problem: " + m); };
  if (!(p.mu > 0.0) || !std::isfinite(p.mu)) fail(fmt::format("mu must be > 0, got {}", p.mu));
  if (!(p.thrust_N > 0.0) || !std::isfinite(p.thrust_N)) {
    fail(fmt::format("thrust_N must be > 0, got {}", p.thrust_N));
  }
  if (!(p.isp_s > 0.0) || !std::isfinite(p.isp_s)) {
    fail(fmt::format("isp_s must be > 0, got {}", p.isp_s));
  }
  if (!(p.mass_kg > 0.0) || !std::isfinite(p.mass_kg)) {
    fail(fmt::format("mass_kg must be > 0, got {}", p.mass_kg));
  }
  if (!p.initial_state.allFinite() || !(p.initial_state.head<3>().norm() > 0.0)) {
    fail("initial_state must be finite with a nonzero radius");
  }
  if (!p.final_state.allFinite() || !(p.final_state.head<3>().norm() > 0.0)) {
    fail("final_state must be finite with a nonzero radius");
  }
  const int n = static_cast<int>(p.burns.size());
  if (n < 1 || n > 12) fail(fmt::format("number of burns must be in [1, 12], got {}", n));
  double prev = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const auto& b = p.burns[i];
    if (!std::isfinite(b.ignition_s) || !std::isfinite(b.cutoff_s)) {
      fail(fmt::format("burns[{}] times must be finite", i));
    }
    if (!(b.cutoff_s > b.ignition_s)) {
      fail(fmt::format("burns[{}].cutoff_estimate_s must be > ignition_estimate_s = {}, got {}", i,
                       b.ignition_s, b.cutoff_s));
    }
    if (b.ignition_s < prev) {
      fail(fmt::format("burns[{}].ignition_estimate_s must be >= the previous cutoff {}, got {}", i,
                       prev, b.ignition_s));
    }
    if (b.direction == BurnDirection::Vector && !(b.vector.norm() > 0.0)) {
      fail(fmt::format("burns[{}].vector must be nonzero", i));
    }
    prev = b.cutoff_s;
  }
  if (const double used = estimated_propellant_kg(p); used >= p.mass_kg) {
    fail(fmt::format("the estimated burns use {:.1f} kg of propellant, must be < mass_kg = {:.6g}",
                     used, p.mass_kg));
  }
  for (int a : p.nonnegative_arcs) {
    if (a < 0 || a > 2 * n) {
      fail(fmt::format("nonnegative_arcs entries must be in [0, {}], got {}", 2 * n, a));
    }
  }
  if (p.stages.empty()) fail("stages must not be empty");
  if (p.initial_costate && !p.initial_switch_times_s.empty() &&
      static_cast<int>(p.initial_switch_times_s.size()) != 2 * n + 1) {
    fail(fmt::format("initial_switch_times_s must have {} entries, got {}", 2 * n + 1,
                     p.initial_switch_times_s.size()));
  }
  if (o.max_iterations < 1) fail("options.max_iterations must be >= 1");
  if (!(o.tolerance > 0.0)) fail("options.tolerance must be > 0");
  if (o.penalty_k < 1 || o.penalty_k % 2 == 0) {
    fail(fmt::format("options.penalty_k must be a positive odd integer, got {}", o.penalty_k));
  }
  if (o.samples_per_arc < 2 || o.samples_per_arc % 2) {
    fail(fmt::format("options.samples_per_arc must be even and >= 2, got {}", o.samples_per_arc));
  }
  if (o.omega_segments < 1 || o.omega_segments > 100) {
    fail(fmt::format("options.omega_segments must be in [1, 100], got {}", o.omega_segments));
  }
  if (o.omega_fallback_segments < 0 || o.omega_fallback_segments > 100) {
    fail(fmt::format("options.omega_fallback_segments must be in [0, 100], got {}",
                     o.omega_fallback_segments));
  }
}

// Penalty of eq A1 for one arc duration a [s]: value, first and second derivative in a.
struct PenaltyTerm {
  double v = 0.0, d1 = 0.0, d2 = 0.0;
};
PenaltyTerm penalty_term(double d, int k, double a) {
  PenaltyTerm t;
  if (d <= 0.0) return t;
  const double q = 1.0 + a;
  if (q > 0.0) {
    const double u = k * std::log(q);
    if (u > 700.0) return t;  // exp(1 - q^k) underflows: no penalty
    const double pw = std::exp(u);
    t.v = d * std::exp(1.0 - pw);
    if (t.v == 0.0) return t;  // also avoids 0 * inf in the derivatives
    const double kpq = k * pw / q;
    t.d1 = -t.v * kpq;
    t.d2 = t.v * (kpq * kpq - k * (k - 1.0) * pw / (q * q));
  } else {
    const double u = k * std::log(-q + 1e-300);
    if (u > 700.0) {
      t.v = std::numeric_limits<double>::infinity();
      return t;
    }
    const double pw = -std::exp(u);  // k odd
    t.v = d * std::exp(1.0 - pw);
    if (!std::isfinite(t.v)) return t;
    const double kpq = k * pw / q;
    t.d1 = -t.v * kpq;
    t.d2 = t.v * (kpq * kpq - k * (k - 1.0) * pw / (q * q));
  }
  return t;
}

// Row of the optimality condition relaxed when arc `arc` sits on its constraint (the W_y
// modification of the appendix): initial/final coast and burns -> equal-h of the adjacent burn,
// interior coast -> its primer continuity.
int relaxed_row(int n, int arc) {
  if (arc == 0) return 8 + (n - 1);
  if (arc == 2 * n) return 8 + (n - 1) + (n - 1);
  if (arc % 2 == 0) return 8 + (arc / 2 - 1);
  return 8 + (n - 1) + (arc + 1) / 2 - 1;
}

struct LmOutcome {
  VecX alpha;
  SolveResult solve;
  double max_error = 0.0;
};

LmOutcome run_lm(const Setup& s, const ModelOptions& m, VecX alpha, const MultiburnOptions& o,
                 const std::string& stage_name) {
  auto eval = [&](const VecX& a, bool partials) { return detail::evaluate(s, m, a, partials); };
  const int N = s.unknowns();
  LmOutcome out;
  out.solve.status = SolveStatus::NotConverged;
  VecX W = VecX::Ones(N);
  int j = o.penalty_j;
  double d = 0.0;
  auto duration_s = [&](const VecX& a, int arc) {
    const double t1 = a[6 + arc];
    const double t0 = arc >= 1 ? a[6 + arc - 1] : 0.0;
    return (t1 - t0) * s.tu;
  };
  auto penalty = [&](const VecX& a, double dd, VecX* grad, MatX* hess) {
    double total = 0.0;
    for (int arc : s.constrained_arcs) {
      const auto t = penalty_term(dd, o.penalty_k, duration_s(a, arc));
      total += t.v;
      if (grad) {
        (*grad)[6 + arc] += s.tu * t.d1;
        if (arc >= 1) (*grad)[6 + arc - 1] -= s.tu * t.d1;
      }
      if (hess) {
        const double h2 = s.tu * s.tu * t.d2;
        (*hess)(6 + arc, 6 + arc) += h2;
        if (arc >= 1) {
          (*hess)(6 + arc - 1, 6 + arc - 1) += h2;
          (*hess)(6 + arc, 6 + arc - 1) -= h2;
          (*hess)(6 + arc - 1, 6 + arc) -= h2;
        }
      }
    }
    return total;
  };
  auto cost = [&](const VecX& f, const VecX& a) {
    return 0.5 * f.dot(W.cwiseProduct(f)) + penalty(a, d, nullptr, nullptr);
  };
  auto update_weights = [&](const VecX& a) {
    W.setOnes();
    for (int arc : s.constrained_arcs) {
      if (duration_s(a, arc) < 1.0) W[relaxed_row(s.n, arc)] = 0.0;
    }
  };
  auto weighted_max = [&](const VecX& f) {
    double e = 0.0;
    for (int i = 0; i < N; ++i) {
      if (W[i] > 0.0) e = std::max(e, std::abs(f[i]));
    }
    return e;
  };

  Evaluation ev;
  try {
    ev = eval(alpha, true);
  } catch (const Error& e) {
    out.alpha = alpha;
    out.solve.message =
        fmt::format("{}: the starting trajectory cannot be computed: {}", stage_name, e.what());
    return out;
  }
  update_weights(alpha);
  d = std::pow(10.0, j) * 0.5 * ev.f.dot(W.cwiseProduct(ev.f));
  double gamma = o.gamma0;
  double nu = 2.0;  // growth factor of gamma after a rejected step
  double last_step = 0.0;
  // Diagnostics of the last accepted step: the factor it was shortened by, which bound set it
  // (0 none, 1 switch-time bound, 2 costate bound, 3 fraction to the boundary), its gain ratio
  // and the number of rejected tries before it.
  double last_scale = 1.0, last_rho = 0.0;
  int last_limit = 0, last_rejections = 0;
  bool last_accelerated = false;  // the step carried the geodesic acceleration
  double last_ratio = 0.0;        // 2 |a| / |v| of its acceleration (0: none computed)
  int it = 0;
  for (;; ++it) {
    update_weights(alpha);
    const double err = weighted_max(ev.f);
    const double cur = cost(ev.f, alpha);
    IterationRecord rec;
    rec.iteration = it;
    rec.constraint_norm = err;
    rec.step_norm = last_step;
    rec.note = stage_name;
    rec.values = {{"cost", cur},
                  {"gamma", gamma},
                  {"penalty_d", d},
                  {"step_scale", last_scale},
                  {"step_limit", last_limit},
                  {"gain_ratio", last_rho},
                  {"rejected_tries", last_rejections},
                  {"accelerated", last_accelerated ? 1.0 : 0.0},
                  {"acceleration_ratio", last_ratio}};
    out.solve.history.push_back(rec);
    if (err < o.tolerance) {
      // Constraint check (eq A13: raise j if a constrained arc is still negative).
      bool violated = false;
      for (int arc : s.constrained_arcs) violated |= duration_s(alpha, arc) < -1e-3;
      if (!violated || j >= 10) {
        out.solve.status = violated ? SolveStatus::Infeasible : SolveStatus::Converged;
        out.solve.message =
            fmt::format("{}: converged, max |f| = {:.3e}", stage_name, err);  // count: history
        break;
      }
      ++j;
    }
    if (it >= o.max_iterations) {
      out.solve.message = fmt::format("{}: not converged after {} iterations, max |f| = {:.3e}",
                                      stage_name, it, err);
      break;
    }
    const MatX FW = ev.F.transpose() * W.asDiagonal();
    // Penalty gradient and Hessian (eq A1), kept apart for the model decrease below.
    VecX gp = VecX::Zero(N);
    MatX Hp = MatX::Zero(N, N);
    penalty(alpha, d, &gp, &Hp);
    const MatX A = FW * ev.F + Hp;
    const VecX g = FW * ev.f + gp;
    // Step bound: at most max_time_step on any switch time, max_costate_step on lambda; the
    // factor the step is shortened by and which bound set it.
    auto bound = [&](const VecX& step) {
      double scale = 1.0;
      int limit = 0;
      const double tmax = step.tail(N - 6).cwiseAbs().maxCoeff();
      if (tmax > o.max_time_step) {
        scale = o.max_time_step / tmax;
        limit = 1;
      }
      const double lmax = step.head<6>().norm();
      if (lmax > o.max_costate_step && o.max_costate_step / lmax < scale) {
        scale = o.max_costate_step / lmax;
        limit = 2;
      }
      // Fraction to the boundary: the penalty of eq A1 is a wall about a millisecond thick, flat
      // on both sides of it, so a step that jumps over it is not pushed back. A step that would
      // make a nonnegative constrained arc negative is shortened to halve that arc instead.
      for (int arc : s.constrained_arcs) {
        const double a_now = duration_s(alpha, arc);
        if (a_now < 0.0) continue;
        const double da = (step[6 + arc] - (arc >= 1 ? step[6 + arc - 1] : 0.0)) * s.tu;
        if (a_now + scale * da < 0.0 && 0.5 * a_now / std::abs(da) < scale) {
          scale = 0.5 * a_now / std::abs(da);
          limit = 3;
        }
      }
      return std::pair<double, int>(scale, limit);
    };
    // Residual model of a step: the linear one, plus half the directional second derivative
    // along it for an accelerated step; the decrease of J' it predicts for the gain ratio.
    const double j_now = 0.5 * ev.f.dot(W.cwiseProduct(ev.f));
    auto predicted_decrease = [&](const VecX& step, const VecX* second) {
      VecX r = ev.f + ev.F * step;
      if (second) r += 0.5 * *second;
      return j_now - 0.5 * r.dot(W.cwiseProduct(r)) - gp.dot(step) - 0.5 * step.dot(Hp * step);
    };
    struct Candidate {
      VecX step;
      double cost = std::numeric_limits<double>::infinity();
      double predicted = 0.0;
      double scale = 1.0;
      int limit = 0;
      bool accelerated = false;
      double ratio = 0.0;  ///< 2 |a| / |v| of the acceleration tried with this step
    };
    auto try_point = [&](Candidate& cand) {
      try {
        const VecX trial = alpha + cand.step;
        const Evaluation et = eval(trial, false);
        const double c = cost(et.f, trial);
        if (std::isfinite(c)) cand.cost = c;
        return et.f;
      } catch (const Error&) {
        return VecX();
      }
    };
    bool accepted = false;
    for (int tries = 0; tries < 16 && !accepted; ++tries) {
      MatX M = A;
      M.diagonal().array() += gamma;  // gamma W_x, W_x = I (eq A12)
      const auto ldlt = M.ldlt();
      Candidate plain;
      plain.step = -ldlt.solve(g);
      std::tie(plain.scale, plain.limit) = bound(plain.step);
      plain.step *= plain.scale;
      if (!plain.step.allFinite()) {
        gamma *= nu;
        nu *= 2.0;
        continue;
      }
      plain.predicted = predicted_decrease(plain.step, nullptr);
      const VecX f_plain = try_point(plain);
      Candidate* chosen = &plain;
      Candidate accel;
      // A very successful plain step (gain ratio >= 0.9, the usual trust-region threshold) shows
      // the second-order term to be negligible; it is taken without trying the acceleration.
      const bool very_successful =
          plain.cost < cur && plain.predicted > 0.0 && cur - plain.cost >= 0.9 * plain.predicted;
      if (o.geodesic_acceleration && !very_successful && f_plain.size() == N &&
          plain.step.norm() > 0.0) {
        // Geodesic acceleration (M. K. Transtrum, J. P. Sethna, arXiv:1201.5885, 2012): the
        // step v of eq A12 is the first-order term of the path alpha + v t + a t^2 / 2 along
        // which the residual stays on its linear model; a = -(A + gamma I)^-1 F^T W_y f_vv with
        // the directional second derivative f_vv = v^T f'' v. It is estimated from the trial
        // point that is evaluated anyway, f_vv = 2 (f(alpha + v) - f - F v); the corrected step
        // v + a/2 costs one more evaluation without partials. Where J' has a long curved valley
        // (a nearly free direction such as the split of one impulse between two burns) the plain
        // step leaves the valley floor quadratically, the gain ratio keeps gamma far above the
        // small eigenvalues of F^T W_y F and the iteration creeps; v + a/2 follows the floor.
        // It is tried when a is small against v (2 |a| <= 0.75 |v|, their criterion) and taken
        // when it lowers J' more than v does.
        const VecX fvv = 2.0 * (f_plain - ev.f - ev.F * plain.step);
        const VecX a = -ldlt.solve(FW * fvv);
        if (a.allFinite()) plain.ratio = 2.0 * a.norm() / plain.step.norm();
        accel.ratio = plain.ratio;
        if (a.allFinite() && plain.ratio <= 0.75) {
          accel.step = plain.step + 0.5 * a;
          double s2 = 1.0;
          std::tie(s2, accel.limit) = bound(accel.step);
          accel.step *= s2;
          accel.scale = plain.scale * s2;
          if (accel.limit == 0) accel.limit = plain.limit;
          accel.accelerated = true;
          const VecX second = s2 * s2 * fvv;
          accel.predicted = predicted_decrease(accel.step, &second);
          try_point(accel);
          if (accel.cost < plain.cost) chosen = &accel;
        }
      }
      if (chosen->cost < cur) {
        accepted = true;
        last_step = chosen->step.norm();
        alpha += chosen->step;
        // gamma follows the gain ratio rho of actual to predicted decrease (Nielsen's rule):
        // gamma * max(1/3, 1 - (2 rho - 1)^3), so a step that did what the quadratic model said
        // divides gamma by 3 and a poorly predicted one raises it (up to twice).
        const double rho = chosen->predicted > 0.0 ? (cur - chosen->cost) / chosen->predicted : 0.0;
        last_scale = chosen->scale;
        last_limit = chosen->limit;
        last_rho = rho;
        last_rejections = tries;
        last_accelerated = chosen->accelerated;
        last_ratio = chosen->ratio;
        const double q = 2.0 * rho - 1.0;
        gamma = std::max(gamma * std::max(1.0 / 3.0, 1.0 - q * q * q), 1e-12);
        nu = 2.0;
        d = std::pow(10.0, j) * cur;  // d = 10^j C, C = J' of the previous iteration
        try {
          ev = eval(alpha, true);
        } catch (const Error&) {
          gamma *= nu;
          nu *= 2.0;
        }
      } else {
        gamma *= nu;
        nu *= 2.0;
      }
    }
    if (!accepted) {
      out.solve.message = fmt::format(
          "{}: the iteration stalled after {} iterations (no decrease of J' with gamma up to "
          "{:.1e}), max |f| = {:.3e}",
          stage_name, it, gamma, err);
      break;
    }
  }
  out.solve.iterations = it;
  out.alpha = alpha;
  out.max_error = weighted_max(ev.f);
  return out;
}

double inclination_deg(const Vec6& x) {
  const Vec3 h = x.head<3>().cross(x.tail<3>());
  return std::acos(std::clamp(h.z() / h.norm(), -1.0, 1.0)) * 180.0 / constants::kPi;
}

// Burns and intermediate orbits of the trajectory at alpha (SI report).
void report(const Setup& s, const MultiburnProblem& p, const Evaluation& ev,
            std::vector<BurnReport>& burns, std::vector<OrbitReport>& orbits, double& total) {
  burns.clear();
  orbits.clear();
  total = 0.0;
  const double c_si = p.isp_s * p.g0;
  for (int i = 1; i <= s.n; ++i) {
    const ArcState& a = ev.z[2 * i - 1];
    const ArcState& b = ev.z[2 * i];
    BurnReport r;
    r.ignition_s = ev.t[2 * i - 1] * s.tu;
    r.cutoff_s = ev.t[2 * i] * s.tu;
    r.duration_s = r.cutoff_s - r.ignition_s;
    r.propellant_kg = (a[12] - b[12]) * p.mass_kg;
    r.dv_mps = c_si * std::log(a[12] / b[12]);
    r.inclination_change_deg = inclination_deg(b.head<6>()) - inclination_deg(a.head<6>());
    r.start_direction = a.segment<3>(6).normalized();
    total += r.dv_mps;
    burns.push_back(r);
  }
  for (int i = 1; i < s.n; ++i) {
    const Vec6 x = ev.z[2 * i].head<6>();
    const double rn = x.head<3>().norm(), v2 = x.tail<3>().squaredNorm();
    const double a = 1.0 / (2.0 / rn - v2);
    const Vec3 evec = (v2 - 1.0 / rn) * x.head<3>() - x.head<3>().dot(x.tail<3>()) * x.tail<3>();
    const double e = evec.norm();
    OrbitReport o;
    o.perigee_altitude_km = (a * (1.0 - e) * s.du - p.body_radius_m) / 1000.0;
    o.apogee_altitude_km = (a * (1.0 + e) * s.du - p.body_radius_m) / 1000.0;
    o.inclination_deg = inclination_deg(x);
    orbits.push_back(o);
  }
}

std::vector<TrajectorySample> sample(const Setup& s, const ModelOptions& m,
                                     const MultiburnProblem& p, const Evaluation& ev, int per_arc) {
  const int n = s.n;
  struct Raw {
    double t;
    ArcState z;
    bool burn;
    int arc;
    Vec3 g;  // gravity of the arc model at the point
  };
  std::vector<Raw> raw;
  for (int k = 0; k <= 2 * n; ++k) {
    const double tau = ev.t[k + 1] - ev.t[k];
    const bool burn = k % 2 == 1;
    if (!burn && tau < 0.0) continue;  // a negative coast is not flown: time only increases
    const ArcState& z0 = ev.z[k];
    if (burn && m.model == ArcModel::Omega) {
      const int segs = std::max(1, m.omega_segments);
      const bool corrected = segs > 1;
      const double ts = tau / segs;
      ArcState zs = z0;
      const int per_seg = std::max(2, per_arc / segs);
      for (int q = 0; q < segs; ++q) {
        for (int jj = (q == 0 ? 0 : 1); jj <= per_seg; ++jj) {
          const double dt = ts * jj / per_seg;
          const ArcState z = jj == 0 ? zs : detail::omega_segment(s, zs, dt, corrected).z;
          // Field of the arc model at the sample: inverse square on corrected segments,
          // -w^2 R with w from the segment start otherwise.
          const Vec3 R = z.head<3>();
          const double w = corrected ? 0.0 : schuler_frequency(1.0, zs.head<3>());
          const Vec3 g = corrected ? Vec3(-R / std::pow(R.norm(), 3)) : Vec3(-w * w * R);
          raw.push_back({ev.t[k] + q * ts + dt, z, true, k, g});
        }
        zs = detail::omega_segment(s, zs, ts, corrected).z;
      }
      continue;
    }
    if (burn) {
      const PrimerThrustModel model(1.0, s.thrust, s.c);
      propagation::IntegratorOptions io;
      io.rel_tol = io.abs_tol = m.integration_tolerance;
      ArcState z = z0;
      for (int jj = 0; jj <= per_arc; ++jj) {
        if (jj > 0) z = propagation::propagate(model, 0.0, z, tau / per_arc, io, false).x;
        raw.push_back({ev.t[k] + tau * jj / per_arc, z, true, k,
                       dynamics::point_mass_acceleration(1.0, z.head<3>())});
      }
      continue;
    }
    for (int jj = 0; jj <= per_arc; ++jj) {
      const double dt = tau * jj / per_arc;
      const ArcState z = jj == 0 ? z0 : kepler_coast_arc(1.0, z0, dt, false).z;
      raw.push_back(
          {ev.t[k] + dt, z, false, k, dynamics::point_mass_acceleration(1.0, z.head<3>())});
    }
  }
  // Mass multiplier lambda_m(t) = int_t^tf T p/m^2 dt over the burns, lambda0 from the
  // modified switching function at the last cutoff (eq 43). The samples of one burn are equally
  // spaced; each interval is integrated with the cubic through its four nearest samples (error
  // O(h^4); a trapezoid left ~5e-5 of S at the switches of the 600 s GEO burns), the trapezoid
  // when a burn has fewer than four samples.
  auto integrand = [&](const Raw& r) {
    return s.thrust * r.z.segment<3>(6).norm() / (r.z[12] * r.z[12]);
  };
  std::vector<double> inc(raw.size(), 0.0);  // integral over [t_i, t_i+1]
  for (std::size_t i0 = 0; i0 < raw.size();) {
    std::size_t i1 = i0;
    while (i1 + 1 < raw.size() && raw[i1 + 1].burn && raw[i0].burn &&
           raw[i1 + 1].arc == raw[i0].arc) {
      ++i1;
    }
    if (raw[i0].burn && i1 > i0) {
      const std::size_t nint = i1 - i0;  // intervals
      std::vector<double> f(nint + 1);
      for (std::size_t q = 0; q <= nint; ++q) f[q] = integrand(raw[i0 + q]);
      const double h = (raw[i1].t - raw[i0].t) / static_cast<double>(nint);
      for (std::size_t q = 0; q < nint; ++q) {
        double v;
        if (nint < 3) {
          v = 0.5 * h * (f[q] + f[q + 1]);
        } else if (q == 0) {
          v = h / 24.0 * (9.0 * f[0] + 19.0 * f[1] - 5.0 * f[2] + f[3]);
        } else if (q == nint - 1) {
          v = h / 24.0 * (9.0 * f[nint] + 19.0 * f[nint - 1] - 5.0 * f[nint - 2] + f[nint - 3]);
        } else {
          v = h / 24.0 * (-f[q - 1] + 13.0 * f[q] + 13.0 * f[q + 1] - f[q + 2]);
        }
        inc[i0 + q] = v;
      }
    }
    i0 = i1 + 1;
  }
  std::vector<double> lm(raw.size(), 0.0);
  for (int i = static_cast<int>(raw.size()) - 2; i >= 0; --i) lm[i] = lm[i + 1] + inc[i];
  const ArcState& zl = ev.z[2 * n];
  const Vec3 gc = -zl.head<3>() / std::pow(zl.head<3>().norm(), 3);
  const double lambda0 = s.c * zl.segment<3>(6).norm() / zl[12] +
                         (s.c / s.thrust) * zl.segment<3>(6).dot(ev.g_burn_end[n - 1] - gc);
  std::vector<TrajectorySample> out;
  out.reserve(raw.size());
  const double vu = s.du / s.tu;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Raw& r = raw[i];
    TrajectorySample ts;
    ts.t_s = r.t * s.tu;
    ts.x << r.z.head<3>() * s.du, r.z.segment<3>(3) * vu;
    ts.mass_kg = r.z[12] * p.mass_kg;
    const double pm = r.z.segment<3>(6).norm();
    ts.primer_magnitude = pm;
    const double S = s.c * pm / r.z[12] + lm[i] - lambda0;
    ts.switching_function = S / lambda0;
    const double h = r.z.segment<3>(6).dot(r.g) - r.z.segment<3>(9).dot(r.z.segment<3>(3));
    ts.hamiltonian = h + (r.burn ? (s.thrust / s.c) * S : 0.0);
    ts.thrusting = r.burn;
    out.push_back(ts);
  }
  return out;
}

// "initial coast", "burn 2", "coast 1" (after burn 1), "final coast".
std::string arc_name(int k, int n) {
  if (k == 0) return "initial coast";
  if (k == 2 * n) return "final coast";
  return fmt::format("{} {}", k % 2 ? "burn" : "coast", (k + 1) / 2);
}

StageReport make_stage_report(Stage st, const Setup& s, const MultiburnProblem& p,
                              const Evaluation& ev, const VecX& alpha) {
  StageReport r;
  r.stage = st;
  for (double t : ev.t) r.switch_times_s.push_back(t * s.tu);
  // The paper's costate units: length = body radius, time = sqrt(radius^3/mu); Pdot scales by
  // the ratio of the time units. Solutions are normalized |lambda| = 1 (eq 31); the estimate is
  // shown as Figure 1 builds it, |P(t1)| = 1.
  Vec6 lam = alpha.head<6>();
  lam.tail<3>() *= std::pow(s.body_radius, 1.5);
  r.costate_canonical = alpha.head<6>();
  if (st == Stage::CostateEstimate) {
    r.costate = lam / ev.z[1].segment<3>(6).norm();
  } else {
    r.costate = lam.normalized();
  }
  report(s, p, ev, r.burns, r.intermediate_orbits, r.total_dv_mps);
  r.max_boundary_error = ev.f.cwiseAbs().maxCoeff();
  return r;
}

}  // namespace

static MultiburnResult solve_chain(const MultiburnProblem& problem,
                                   const MultiburnOptions& options) {
  validate(problem, options);
  Setup s = detail::make_setup(problem);
  detail::add_default_constraints(s, options.constrain_burns_and_interior_coasts);
  const int n = s.n;
  MultiburnResult result;
  result.length_unit_m = s.du;
  result.time_unit_s = s.tu;

  VecX alpha;
  std::string start_note;
  if (problem.initial_costate) {
    alpha = VecX::Zero(s.unknowns());
    Vec6 lam = *problem.initial_costate;
    lam.tail<3>() /= std::pow(s.body_radius, 1.5);
    alpha.head<6>() = lam.normalized();
    if (!problem.initial_switch_times_s.empty()) {
      for (int k = 0; k < 2 * n + 1; ++k) alpha[6 + k] = problem.initial_switch_times_s[k] / s.tu;
    } else {
      const auto est = detail::estimate_costate(s, options);
      alpha.tail(2 * n + 1) = est.alpha.tail(2 * n + 1);
    }
    if (problem.final_time_estimate_s) alpha[6 + 2 * n] = *problem.final_time_estimate_s / s.tu;
  }
  ModelOptions last_model;
  Evaluation last_ev;
  bool have_ev = false;
  Stage last_stage = problem.stages.front();
  SolveStatus overall = SolveStatus::Converged;
  std::string overall_message;
  int total_iterations = 0;
  bool started_from_estimate = false;  // alpha is the costate estimate, no stage run yet
  VecX omega_alpha;  // a converged single-segment omega solution, for the segmented fallback
  double alternative_coast = 0.0;  // final coast of a restart from the estimate (canonical)

  auto ensure_estimate = [&]() -> detail::EstimateResult {
    auto est = detail::estimate_costate(s, options);
    if (problem.final_time_estimate_s) est.alpha[6 + 2 * n] = *problem.final_time_estimate_s / s.tu;
    return est;
  };

  for (Stage st : problem.stages) {
    ModelOptions m;
    m.omega_segments = options.omega_segments;
    m.integration_tolerance = options.integration_tolerance;
    m.model = st == Stage::InverseSquare ? ArcModel::InverseSquare : ArcModel::Omega;
    SolveResult solve;
    if (st == Stage::CostateEstimate) {
      const auto est = ensure_estimate();
      alpha = est.alpha;
      alternative_coast = est.final_coast_alternative;
      started_from_estimate = true;
      solve.iterations = est.iterations;
      solve.status = est.directions_met ? SolveStatus::Converged : SolveStatus::NotConverged;
      solve.message = fmt::format(
          "costate_estimate: {} iterations, worst primer direction error {:.3f} rad (tolerance "
          "{:.2f})",
          est.iterations, est.worst_angle_rad, options.direction_tolerance_rad);
      IterationRecord rec;
      rec.iteration = est.iterations;
      rec.note = "costate_estimate";
      rec.values = {{"worst_direction_error_rad", est.worst_angle_rad}};
      solve.history.push_back(rec);
    } else {
      const bool from_estimate = alpha.size() == 0 || started_from_estimate;
      if (alpha.size() == 0) {
        const auto est = ensure_estimate();
        alpha = est.alpha;
        alternative_coast = est.final_coast_alternative;
      }
      auto lm = run_lm(s, m, alpha, options, to_string(st));
      if (lm.solve.status != SolveStatus::Converged && from_estimate &&
          !problem.final_time_estimate_s) {
        // The estimate gives two final coasts: timed on the target orbit from where the
        // estimated trajectory ends, and zero (the last burn ending at the final point); it
        // starts from the one its post-burn energy favours (estimate_costate). A stage that
        // fails from one is restarted once from the other.
        VecX retry = alpha;
        retry[6 + 2 * n] = retry[6 + 2 * n - 1] + alternative_coast;
        const std::string label = fmt::format("final coast {:.1f} s", alternative_coast * s.tu);
        auto second = run_lm(s, m, retry, options, to_string(st) + " (" + label + ")");
        std::vector<IterationRecord> hist = lm.solve.history;
        hist.insert(hist.end(), second.solve.history.begin(), second.solve.history.end());
        const int its = lm.solve.iterations + second.solve.iterations;
        if (second.solve.status == SolveStatus::Converged) {
          second.solve.message +=
              fmt::format(" (restarted with a {} after: {})", label, lm.solve.message);
          lm = std::move(second);
        } else {
          lm.solve.message += fmt::format("; restarted with a {}: {}", label, second.solve.message);
        }
        lm.solve.history = std::move(hist);
        lm.solve.iterations = its;
      }
      if (lm.solve.status != SolveStatus::Converged && st == Stage::InverseSquare &&
          omega_alpha.size() > 0 && options.omega_fallback_segments > 1) {
        // Segmented omega fallback: the single-segment omega solution was no starting iterate
        // (long burns at low thrust); the omega program with segmented burns, which converges to
        // the inverse-square arcs (omega_segment), is solved from it and seeds a second try.
        ModelOptions ms = m;
        ms.model = ArcModel::Omega;
        ms.omega_segments = options.omega_fallback_segments;
        const std::string tag = fmt::format("omega ({} segments)", ms.omega_segments);
        auto seg = run_lm(s, ms, omega_alpha, options, tag);
        std::vector<IterationRecord> hist = lm.solve.history;
        hist.insert(hist.end(), seg.solve.history.begin(), seg.solve.history.end());
        int its = lm.solve.iterations + seg.solve.iterations;
        std::string note = fmt::format("; segmented fallback: {}", seg.solve.message);
        if (seg.solve.status == SolveStatus::Converged) {
          auto again =
              run_lm(s, m, seg.alpha, options, to_string(st) + " (from the " + tag + " solution)");
          hist.insert(hist.end(), again.solve.history.begin(), again.solve.history.end());
          its += again.solve.iterations;
          if (again.solve.status == SolveStatus::Converged) {
            again.solve.message += fmt::format(
                " (started from the {} solution after the single-segment start failed: {})", tag,
                lm.solve.message);
            lm = std::move(again);
            note.clear();
          } else {
            note += fmt::format("; then {}", again.solve.message);
          }
        }
        lm.solve.message += note;
        lm.solve.history = std::move(hist);
        lm.solve.iterations = its;
      }
      if (st == Stage::Omega && m.omega_segments == 1 &&
          lm.solve.status == SolveStatus::Converged) {
        omega_alpha = lm.alpha;
      }
      started_from_estimate = false;
      alpha = lm.alpha;
      solve = lm.solve;
    }
    Evaluation ev;
    try {
      ev = detail::evaluate(s, m, alpha, false);
    } catch (const Error& e) {
      solve.status = SolveStatus::NotConverged;
      solve.message += fmt::format(" (trajectory not computable: {})", e.what());
      StageReport r;
      r.stage = st;
      r.solve = solve;
      result.stages.push_back(r);
      overall = SolveStatus::NotConverged;
      overall_message = solve.message;
      continue;
    }
    StageReport r = make_stage_report(st, s, problem, ev, alpha);
    r.solve = solve;
    r.solve.maneuvers.clear();
    total_iterations += solve.iterations;
    for (auto& h : solve.history) result.solve.history.push_back(h);
    if (solve.status != SolveStatus::Converged) overall = solve.status;
    overall_message = solve.message;
    result.stages.push_back(r);
    last_model = m;
    last_ev = ev;
    have_ev = true;
    last_stage = st;
  }
  (void)last_stage;
  result.solve.iterations = total_iterations;
  if (!have_ev) {
    result.solve.status = SolveStatus::NotConverged;
    result.solve.message = overall_message;
    return result;
  }
  // The final stage decides the status of the chain.
  result.solve.status = result.stages.back().solve.status;
  if (result.stages.back().stage == Stage::CostateEstimate) result.solve.status = overall;
  result.solve.message = result.stages.back().solve.message;
  const StageReport& fin = result.stages.back();
  result.switch_times_s = fin.switch_times_s;
  result.costate = fin.costate;
  result.burns = fin.burns;
  result.intermediate_orbits = fin.intermediate_orbits;
  result.total_dv_mps = fin.total_dv_mps;
  try {
    result.samples = sample(s, last_model, problem, last_ev, options.samples_per_arc);
  } catch (const Error&) {
    result.samples.clear();
  }
  // Coasts the optimum runs backwards, and the lowest point of the arcs actually flown.
  result.min_radius_m = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2 * n; ++k) {
    const double tau = last_ev.t[k + 1] - last_ev.t[k];
    if (k % 2 == 0 && tau < 0.0) {
      result.negative_coasts.push_back({k, arc_name(k, n), tau * s.tu});
      continue;
    }
    if (k % 2 == 0) {
      double r = std::numeric_limits<double>::infinity();
      try {
        r = propagation::kepler_min_radius(1.0, last_ev.z[k].head<6>(), tau) * s.du;
      } catch (const Error&) {
        // Kepler's equation failed on this arc (extreme hyperbola): the arc has no minimum.
      }
      if (r < result.min_radius_m) {
        result.min_radius_m = r;
        result.min_radius_arc = arc_name(k, n);
      }
    }
  }
  for (const auto& smp : result.samples) {
    if (!smp.thrusting) continue;
    if (const double r = smp.x.head<3>().norm(); r < result.min_radius_m) {
      result.min_radius_m = r;
      // The burn holding the sample: the last ignition at or before it.
      int burn = 1;
      for (int i = 1; i <= n; ++i) {
        if (smp.t_s >= last_ev.t[2 * i - 1] * s.tu) burn = i;
      }
      result.min_radius_arc = arc_name(2 * burn - 1, n);
    }
  }
  for (const auto& c : result.negative_coasts) {
    result.solve.message += fmt::format(
        "; the optimum has a negative {} ({:.1f} s, left out of the trajectory samples): {}",
        c.name, c.duration_s,
        c.arc == 0       ? "the first burn starts before the initial state's epoch, on its orbit"
        : c.arc == 2 * n ? "the target state lies that long before the last cutoff, on the orbit "
                           "after it"
                         : "the burns on either side of it overlap in time");
  }
  // Generic maneuvers and the final-state constraints.
  for (std::size_t i = 0; i < result.burns.size(); ++i) {
    const auto& b = result.burns[i];
    ManeuverRecord mr;
    mr.name = fmt::format("burn {}", i + 1);
    mr.start_s = b.ignition_s;
    mr.duration_s = b.duration_s;
    mr.dv_mps = b.dv_mps;
    mr.dv_vector = b.dv_mps * b.start_direction;
    mr.propellant_kg = b.propellant_kg;
    result.solve.maneuvers.push_back(mr);
  }
  const ArcState& zf = last_ev.z[2 * n + 1];
  const double vu = s.du / s.tu;
  const double pos_err = (zf.head<3>() - s.xf.head<3>()).norm() * s.du;
  const double vel_err = (zf.segment<3>(3) - s.xf.tail<3>()).norm() * vu;
  result.solve.constraints.push_back({"final_position_error_m", pos_err, 0.0, 1.0, pos_err < 1.0});
  result.solve.constraints.push_back(
      {"final_velocity_error_mps", vel_err, 0.0, 1e-3, vel_err < 1e-3});
  if (std::isfinite(result.min_radius_m)) {
    // The flown trajectory stays above the surface (the body radius).
    result.solve.constraints.push_back(
        {"minimum_radius_m", result.min_radius_m, problem.body_radius_m, 0.0,
         result.min_radius_m >= problem.body_radius_m, "lower_bound"});
  }
  TrajectoryTable tab;
  tab.columns = {"t_s",
                 "x_m",
                 "y_m",
                 "z_m",
                 "vx_mps",
                 "vy_mps",
                 "vz_mps",
                 "altitude_km",
                 "mass_kg",
                 "primer_magnitude",
                 "switching_function",
                 "thrusting"};
  for (const auto& smp : result.samples) {
    tab.rows.push_back({smp.t_s, smp.x[0], smp.x[1], smp.x[2], smp.x[3], smp.x[4], smp.x[5],
                        (smp.x.head<3>().norm() - problem.body_radius_m) / 1000.0, smp.mass_kg,
                        smp.primer_magnitude, smp.switching_function, smp.thrusting ? 1.0 : 0.0});
  }
  result.solve.trajectory = std::move(tab);
  return result;
}

MultiburnResult solve_multiburn(const MultiburnProblem& problem, const MultiburnOptions& options) {
  if (!problem.thrust_continuation) return solve_chain(problem, options);
  const ThrustContinuation& tc = *problem.thrust_continuation;
  const double target = problem.thrust_N;
  if (!(tc.start_thrust_N > 0.0) || !std::isfinite(tc.start_thrust_N)) {
    throw InputError(
        fmt::format("multiburn problem: thrust_continuation.start_thrust_N must be > 0, got {}",
                    tc.start_thrust_N));
  }
  if (!(tc.step_ratio > 0.0 && tc.step_ratio < 1.0)) {
    throw InputError(
        fmt::format("multiburn problem: thrust_continuation.step_ratio must be in (0, 1), got {}",
                    tc.step_ratio));
  }
  if (!(tc.min_step_ratio > tc.step_ratio && tc.min_step_ratio < 1.0)) {
    throw InputError(fmt::format(
        "multiburn problem: thrust_continuation.min_step_ratio must be in (step_ratio = {}, 1), "
        "got {}",
        tc.step_ratio, tc.min_step_ratio));
  }
  if (tc.stage == Stage::CostateEstimate) {
    throw InputError(
        "multiburn problem: thrust_continuation.stage must be omega or inverse_square, got "
        "costate_estimate");
  }
  const double weight = problem.mass_kg * problem.g0;
  MultiburnProblem cur = problem;
  cur.thrust_continuation.reset();
  cur.thrust_N = tc.start_thrust_N;
  validate(cur, options);  // the burn estimates are the planner's for the start thrust
  MultiburnResult best = solve_chain(cur, options);
  std::vector<ContinuationStep> steps;
  std::vector<IterationRecord> history = best.solve.history;
  int iterations = best.solve.iterations;
  steps.push_back({cur.thrust_N, cur.thrust_N / weight, best.solve.status, best.solve.iterations,
                   best.total_dv_mps});
  auto finish = [&](MultiburnResult r, SolveStatus status, const std::string& message) {
    r.continuation = steps;
    r.solve.history = history;
    r.solve.iterations = iterations;
    r.solve.status = status;
    r.solve.message = message;
    return r;
  };
  if (best.solve.status != SolveStatus::Converged) {
    return finish(best, best.solve.status,
                  fmt::format("thrust continuation: the first solve at {} N failed: {}",
                              cur.thrust_N, best.solve.message));
  }
  const int n = static_cast<int>(problem.burns.size());
  double log_step = -std::log(tc.step_ratio);
  double thrust = cur.thrust_N;
  for (int k = 0; k < tc.max_steps && thrust != target; ++k) {
    const double dir = target > thrust ? 1.0 : -1.0;
    double next = thrust * std::exp(dir * log_step);
    if ((dir > 0.0 && next > target) || (dir < 0.0 && next < target)) next = target;
    // Seed: the last solution with each burn scaled about its midpoint by thrust / next.
    MultiburnProblem q = cur;
    q.thrust_N = next;
    q.stages = {tc.stage};
    q.initial_costate = best.costate;
    q.final_time_estimate_s.reset();
    std::vector<double> ts(best.switch_times_s.begin() + 1, best.switch_times_s.end());
    const double final_coast = ts[2 * n] - ts[2 * n - 1];
    for (int i = 0; i < n; ++i) {
      const double mid = 0.5 * (ts[2 * i] + ts[2 * i + 1]);
      const double half = 0.5 * (ts[2 * i + 1] - ts[2 * i]) * thrust / next;
      ts[2 * i] = mid - half;
      ts[2 * i + 1] = mid + half;
      q.burns[i].ignition_s = ts[2 * i];
      q.burns[i].cutoff_s = ts[2 * i + 1];
    }
    ts[2 * n] = ts[2 * n - 1] + final_coast;
    q.initial_switch_times_s = ts;
    MultiburnResult r;
    try {
      r = solve_chain(q, options);
    } catch (const InputError& e) {
      // The scaled burns may no longer fit the vehicle (more propellant than mass).
      r.solve.status = SolveStatus::Infeasible;
      r.solve.message = e.what();
    }
    steps.push_back({next, next / weight, r.solve.status, r.solve.iterations, r.total_dv_mps});
    if (options.progress) {
      options.progress(
          fmt::format("thrust continuation: T = {:.0f} N (T/W {:.4f}): {}, {} "
                      "iterations, sum dV {:.2f} m/s",
                      next, next / weight,
                      r.solve.status == SolveStatus::Converged ? "converged" : "not converged",
                      r.solve.iterations, r.total_dv_mps));
    }
    for (auto h : r.solve.history) {
      h.note = fmt::format("{} T = {:.0f} N", h.note, next);
      history.push_back(h);
    }
    iterations += r.solve.iterations;
    if (r.solve.status == SolveStatus::Converged) {
      best = std::move(r);
      cur = q;
      thrust = next;
      log_step = std::min(-std::log(tc.step_ratio), 1.5 * log_step);
    } else {
      log_step *= 0.5;
      if (log_step < -std::log(tc.min_step_ratio)) {
        return finish(best, SolveStatus::NotConverged,
                      fmt::format("thrust continuation stopped at {:.1f} N (T/W {:.4f}); the step "
                                  "to {:.1f} N failed: {}",
                                  thrust, thrust / weight, next, r.solve.message));
      }
    }
  }
  if (thrust != target) {
    return finish(best, SolveStatus::NotConverged,
                  fmt::format("thrust continuation: {} steps used, stopped at {:.1f} N",
                              tc.max_steps, thrust));
  }
  return finish(
      best, SolveStatus::Converged,
      fmt::format("thrust continuation from {:.1f} N to {:.1f} N (T/W {:.4f}) in {} "
                  "solves: {}",
                  tc.start_thrust_N, target, target / weight, steps.size(), best.solve.message));
}

}  // namespace targetkit::optimal
