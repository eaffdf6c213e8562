// Constant thrust acceleration (Rea & Bishop section X): the solution shared by every solver
// (finish_solution), the vertical case, the minimum-time certificate and the Eaton iteration,
// and the case dispatch of solve_constant_acceleration (the section X evaluation and search in
// constant_accel_section_x.cpp, per-component switches in constant_accel_switches.cpp).
#include "targetkit/descent/constant_accel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "constant_accel_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/minimum_time.hpp"
#include "targetkit/descent/polynomial.hpp"
#include "targetkit/descent/thrust_plane.hpp"

namespace targetkit::descent {

void finish_solution(DescentSolution& s, const DescentProblem& p, int surface_samples) {
  const DescentSample fin = s.state_at(s.time_of_flight);
  Vec3 dr = fin.position - p.target_position, dv = fin.velocity - p.target_velocity;
  for (int i = 0; i < 3; ++i) {
    if (!p.sigma.position[i]) dr[i] = 0.0;  // free components are not misses (eq 6)
    if (!p.sigma.velocity[i]) dv[i] = 0.0;
  }
  s.position_miss = dr.norm();
  s.velocity_miss = dv.norm();
  double zmin = std::min(p.position.z(), fin.position.z());
  for (int i = 1; i < surface_samples; ++i) {
    const double t = s.time_of_flight * i / surface_samples;
    zmin = std::min(zmin, s.state_at(t).position.z());
  }
  s.min_z = zmin;
  s.passes_below_surface = zmin < p.surface_z;
}

namespace detail {

DescentSolution base_solution(const DescentProblem& p) {
  DescentSolution s;
  s.initial_position = p.position;
  s.initial_velocity = p.velocity;
  s.gravity = p.gravity;
  return s;
}

DescentSolution build_from_primer(const DescentProblem& p, double a, const PrimerNewtonResult& pn,
                                  const ConstantAccelOptions& opt) {
  DescentSolution s = base_solution(p);
  const double cvn = pn.c_v.norm();
  double scale = 1.0;
  if (cvn > 0.0) {
    const double inv = 1.0 - (pn.c_r.dot(p.target_velocity) + p.gravity.dot(pn.c_v)) / (a * cvn);
    scale = (inv > 1e-12 && std::isfinite(inv)) ? 1.0 / (inv * cvn) : 1.0 / cvn;
  } else if (pn.c_r.norm() > 0.0) {
    scale = 1.0 / pn.c_r.norm();
  }
  s.c_v = scale * pn.c_v;
  s.c_r = scale * pn.c_r;
  s.time_of_flight = pn.tau;
  s.phase_count = 1;
  s.phases[0] = {a, pn.tau, 0.0};
  s.performance_index = a * pn.tau;
  s.structure = ThrustStructure::Constant;
  s.status = DescentStatus::Ok;
  const TildeVectors tv = tilde_vectors(p.position, p.velocity, p.target_position,
                                        p.target_velocity, p.gravity, pn.tau);
  const ThrustPlaneFrame fr = thrust_plane_frame(tv.v_tilde, tv.r_tilde);
  s.theta_cv = std::atan2(s.c_v.dot(fr.y), s.c_v.dot(fr.x));
  s.theta_cr = std::atan2(s.c_r.dot(fr.y), s.c_r.dot(fr.x));
  s.rho = s.c_v.norm() > 0.0 ? s.c_r.norm() / s.c_v.norm() : 0.0;
  finish_solution(s, p, 0);
  const double ptol = opt.position_tol + 1e-9 * tv.r_tilde.norm();
  if (!(pn.tau > 0.0) || !(s.position_miss <= ptol && s.velocity_miss <= opt.velocity_tol)) {
    s.status = DescentStatus::Infeasible;
  }
  return s;
}

}  // namespace detail

namespace {

using detail::base_solution;
using detail::build_from_primer;
using detail::Ctx;
using detail::scan;
using detail::solve_general_switches;

/// Everything along gravity: one-dimensional minimum time with |a_T| = a, at most one flip of
/// the thrust direction (the primer C_V + C_R tau passes through zero once).
DescentSolution solve_vertical(const DescentProblem& p, double a, const Vec3& e) {
  DescentSolution best = base_solution(p);
  const double z0 = p.position.dot(e), zf = p.target_position.dot(e);
  const double w0 = p.velocity.dot(e), wf = p.target_velocity.dot(e);
  const double gam = p.gravity.dot(e);
  double best_t = 1e300;
  for (int k = 0; k < 2; ++k) {
    const double sg = k == 0 ? 1.0 : -1.0;
    const double al1 = sg * a + gam, al2 = -sg * a + gam;
    if (std::abs(al1) < 1e-12 || std::abs(al2) < 1e-12) continue;
    // phase energies: w_s^2 - w0^2 = 2 al1 (z_s - z0), wf^2 - w_s^2 = 2 al2 (zf - z_s)
    const double zs = (wf * wf - w0 * w0 - 2.0 * al2 * zf + 2.0 * al1 * z0) / (2.0 * (al1 - al2));
    const double ws2 = w0 * w0 + 2.0 * al1 * (zs - z0);
    if (ws2 < -1e-9 * (w0 * w0 + wf * wf + 1.0)) continue;
    for (int m = 0; m < 2; ++m) {
      const double ws = (m == 0 ? 1.0 : -1.0) * std::sqrt(std::max(0.0, ws2));
      const double t1 = (ws - w0) / al1, t2 = (wf - ws) / al2;
      const double tol = 1e-9 * (std::abs(t1) + std::abs(t2) + 1.0);
      if (t1 < -tol || t2 < -tol) continue;
      const double T = std::max(0.0, t1) + std::max(0.0, t2);
      if (T < best_t) {
        best_t = T;
        best.time_of_flight = T;
        const double tt1 = std::max(0.0, t1), tt2 = std::max(0.0, t2);
        if (tt1 <= 1e-12 * (T + 1.0)) {
          best.c_v = sg * e;  // single phase, direction -sg e
          best.c_r.setZero();
        } else if (tt2 <= 1e-12 * (T + 1.0)) {
          best.c_v = -sg * e;  // single phase, direction +sg e
          best.c_r.setZero();
        } else {
          best.c_v = sg * e * (tt2 / T);  // zero of the primer at time-to-go t2
          best.c_r = -sg * e / T;
        }
      }
    }
  }
  if (best_t == 1e300) {
    best.status = DescentStatus::Infeasible;
    best.reason = InfeasibleReason::PositionUnreachable;
    return best;
  }
  best.status = DescentStatus::Ok;
  best.structure = ThrustStructure::Vertical;
  best.phase_count = 1;
  best.phases[0] = {a, best.time_of_flight, 0.0};
  best.performance_index = a * best.time_of_flight;
  return best;
}

/// The minimum-time certificate of a verified solution: phi > 0 for its own direction
/// -(C_V, C_R) on [from, tau_o) (minimum_time.hpp), to 1e-9 relative.
bool certify_solution(const DescentProblem& p, double a, const DescentSolution& s, double from,
                      const Vec3& u_lb) {
  if (from >= s.time_of_flight) return from <= s.time_of_flight * (1.0 + 1e-9);
  const double t =
      certify_unreachable(p, a, -s.c_v, -s.c_r,
                          {.t0 = from, .t_end = s.time_of_flight, .max_steps = 200}, nullptr, u_lb);
  return t >= s.time_of_flight * (1.0 - 1e-9);
}

/// Eaton / Neustadt iteration from tau_lb: at t, the best separating direction (reachability
/// margin); the target is then proven unreachable up to the first zero of its phi, the next
/// t. Converges to the first reachable time from below (quadratically near it).
struct EatonResult {
  bool converged = false;
  bool unreachable = false;  ///< proven unreachable on [tau_lb, t_max)
  double t = 0.0;            ///< every tau in [tau_lb, t) proven unreachable
  Vec3 lambda_v = Vec3::Zero(), lambda_r = Vec3::Zero();
  int iterations = 0;
};
EatonResult eaton_iteration(const DescentProblem& p, double a, double tau_lb, const Vec3& u_lb,
                            double t_max, const ConstantAccelOptions& opt, int margin_iterations,
                            DescentSolution& early) {
  EatonResult out;
  double t = tau_lb;
  // start direction at tau_lb: (u_lb, 0) touches (phi = 0); tilting lambda_R against
  // u_lb / 2 - R~ / (a tau^2) makes phi > 0 to first order
  const TildeVectors tv =
      tilde_vectors(p.position, p.velocity, p.target_position, p.target_velocity, p.gravity, t);
  const Vec3 dir = 0.5 * u_lb - tv.r_tilde / (a * t * t);
  // candidates: lambda_R tilted against dir, and lambda_R along +-u_lb (position along the
  // arc direction); the one with the largest normalized phi starts the iteration
  Vec3 lv = u_lb, lr = Vec3::Zero();
  double best = -1e300;
  auto consider = [&](const Vec3& cv, const Vec3& y) {
    const double n = std::sqrt(cv.squaredNorm() + y.squaredNorm());
    const double phi = separation(p, a, cv / n, y / (n * t), t, u_lb).phi;
    if (phi > best) {
      best = phi;
      lv = cv / n;
      lr = y / (n * t);
    }
  };
  const double dn = dir.norm();
  if (dn > 0.0) {
    for (const double e : {0.1 * dn, 0.3 * dn, dn, 0.03, 0.1, 0.3, 1.0}) {
      consider(u_lb, -e * dir / dn);
    }
  }
  for (const double c : {1.0, 0.5, 0.0, -0.5}) {
    for (const double sg : {1.0, -1.0}) consider(c * u_lb, sg * u_lb);
  }
  for (int k = 0; k < 40; ++k) {
    const ReachabilityMargin m = reachability_margin(p, a, t, lv, lr, u_lb, margin_iterations);
    out.iterations += m.iterations;
    if (m.margin > 0.0) {
      lv = m.lambda_v;
      lr = m.lambda_r;
    }
    if (!(m.margin > 0.0)) {
      out.converged = true;  // no separating direction at t
      break;
    }
    const double tn = certify_unreachable(p, a, lv, lr, {.t0 = t, .t_end = t_max, .max_steps = 60},
                                          nullptr, u_lb);
#ifdef TK_MARGIN_DEBUG
    std::fprintf(stderr, "eaton k=%d t=%.12f margin %.3e it %d conv %d -> %.12f\n", k, t, m.margin,
                 m.iterations, m.converged, tn);
#endif
    if (tn >= t_max) {
      out.unreachable = true;
      t = tn;
      break;
    }
    if (tn <= t * (1.0 + 1e-11)) {
      out.converged = true;
      break;
    }
    if (tn - t < 1e-3 * t) {
      // close to the first reachable time: Newton on the primer from here; kept when the
      // certificate of its own direction closes the gap [tn, tau_o)
      const PrimerNewtonResult pn = primer_newton(p, a, -lv, -lr, tn, 12);
      if (pn.converged && pn.tau >= tn * (1.0 - 1e-7)) {
        DescentSolution c = build_from_primer(p, a, pn, opt);
        if (c.ok() &&
            (c.time_of_flight <= tn * (1.0 + 1e-7) || certify_solution(p, a, c, tn, u_lb))) {
          c.certified_minimum = true;
          early = c;
          out.converged = true;
          t = tn;
          break;
        }
      }
    }
    t = tn;
  }
  out.t = t;
  out.lambda_v = lv;
  out.lambda_r = lr;
  return out;
}

bool along(const Vec3& x, const Vec3& e, double scale) {
  return (x - x.dot(e) * e).norm() <= 1e-9 * scale;
}

}  // namespace

DescentSolution solve_constant_acceleration(const DescentProblem& p,
                                            const ConstantAccelOptions& opt) {
  validate(p, true);
  const double a = p.accel.max;
  DescentSolution s = base_solution(p);
  const Vec3 dv = p.target_velocity - p.velocity;
  const VelocityOnlySolution vo = velocity_only_constant(dv, p.gravity, a);  // eqs 84-94

  if (!p.sigma.all_velocity() || (!p.sigma.all_position() && !p.sigma.no_position())) {
    return solve_general_switches(p, opt);
  }
  if (p.sigma.no_position()) {
    if (!vo.feasible) {
      s.status = DescentStatus::Infeasible;
      s.reason = InfeasibleReason::VelocityUnreachable;
      return s;
    }
    s.status = DescentStatus::Ok;
    s.structure = ThrustStructure::ConstantDirection;
    s.time_of_flight = vo.tau;
    s.c_v = -vo.direction;  // u = -C_V/|C_V| (eq 86)
    s.c_r.setZero();
    s.phase_count = 1;
    s.phases[0] = {a, vo.tau, 0.0};
    s.performance_index = a * vo.tau;
    s.tau_lower_bound = s.tau_upper_bound = vo.tau;
    finish_solution(s, p, opt.surface_samples);
    return s;
  }

  // Vertical (one-dimensional) geometry: the thrust plane is undefined for every tau.
  const double gn = p.gravity.norm();
  const Vec3 dr = p.target_position - p.position;
  Vec3 e = Vec3::Zero();
  if (gn > 0.0) {
    e = -p.gravity / gn;
  } else if (dr.norm() > 0.0) {
    e = dr.normalized();
  } else if (p.velocity.norm() > 0.0) {
    e = p.velocity.normalized();
  } else if (p.target_velocity.norm() > 0.0) {
    e = p.target_velocity.normalized();
  }
  const double sc_r = std::max(1.0, dr.norm()),
               sc_v = std::max(1.0, std::max(p.velocity.norm(), p.target_velocity.norm()));
  if (e.norm() == 0.0 ||
      (along(dr, e, sc_r) && along(p.velocity, e, sc_v) && along(p.target_velocity, e, sc_v))) {
    if (e.norm() == 0.0) {  // nothing to do: already at the target state, no gravity
      s.status = DescentStatus::Ok;
      s.structure = ThrustStructure::Vertical;
      s.c_v = Vec3::UnitZ();
      s.phase_count = 1;
      s.phases[0] = {a, 0.0, 0.0};
      finish_solution(s, p, 0);
      return s;
    }
    DescentSolution v = solve_vertical(p, a, e);
    if (v.ok()) finish_solution(v, p, opt.surface_samples);
    return v;
  }

  if (!vo.feasible) {
    s.status = DescentStatus::Infeasible;
    s.reason = InfeasibleReason::VelocityUnreachable;
    return s;
  }
  const double tau_lb = std::max(vo.tau, 1e-9);
  {
    // Special case: the constant-direction arc of the lower bound (eq 88) already ends at the
    // target position (R~ = tau V~ / 2 at tau_lb): it is feasible at the lower bound, hence
    // optimal; the section X reduction degenerates there (rho = 0, sin theta_CV = 0).
    const TildeVectors tv = tilde_vectors(p.position, p.velocity, p.target_position,
                                          p.target_velocity, p.gravity, tau_lb);
    if ((tv.r_tilde - 0.5 * tau_lb * tv.v_tilde).norm() <= 0.1 * opt.position_tol) {
      s.status = DescentStatus::Ok;
      s.structure = ThrustStructure::ConstantDirection;
      s.time_of_flight = tau_lb;
      s.c_v = -vo.direction;
      s.c_r.setZero();
      s.phase_count = 1;
      s.phases[0] = {a, tau_lb, 0.0};
      s.performance_index = a * tau_lb;
      s.tau_lower_bound = s.tau_upper_bound = tau_lb;
      finish_solution(s, p, opt.surface_samples);
      return s;
    }
  }
  const TwoSegmentSolution ub = two_segment_upper_bound(p.position, p.velocity, p.target_position,
                                                        p.target_velocity, p.gravity, a, a, tau_lb,
                                                        1000.0 * tau_lb);  // eqs 95-108
  const double tau_ub = ub.found ? ub.tau * (1.0 + 1e-9) : 20.0 * tau_lb;
  // Warm start: Newton on the primer from the caller's guess, kept only when certified.
  if (opt.warm_start && opt.warm_time_of_flight > 0.0) {
    const PrimerNewtonResult pn =
        primer_newton(p, a, opt.warm_c_v, opt.warm_c_r, opt.warm_time_of_flight, 12);
    if (pn.converged && pn.tau >= tau_lb * (1.0 - 1e-12)) {
      DescentSolution w = build_from_primer(p, a, pn, opt);
      if (w.ok() && certify_solution(p, a, w, tau_lb, vo.direction)) {
        w.certified_minimum = true;
        w.warm_started = true;
        w.tau_lower_bound = tau_lb;
        w.tau_upper_bound = ub.found ? ub.tau : 0.0;
        finish_solution(w, p, opt.surface_samples);
        return w;
      }
    }
  }

  DescentSolution candidate = base_solution(p);
  int dual_iterations = 0;
  if (opt.method == ConstantAccelMethod::Certified) {
    // short margin solves first (any separating direction is a proof; the iteration only
    // needs them to be good), full ones if that does not end with a certified arc
    for (const int margin_iterations : {3, 10}) {
      DescentSolution early = base_solution(p);
      const EatonResult er = eaton_iteration(p, a, tau_lb, vo.direction, 1000.0 * tau_lb, opt,
                                             margin_iterations, early);
      dual_iterations += er.iterations;
      if (early.certified_minimum) {
        early.tau_lower_bound = tau_lb;
        early.tau_upper_bound = ub.found ? ub.tau : 0.0;
        early.dual_iterations = dual_iterations;
        finish_solution(early, p, opt.surface_samples);
        return early;
      }
      if (!er.converged) continue;
      const PrimerNewtonResult pn = primer_newton(p, a, -er.lambda_v, -er.lambda_r, er.t, 30);
      DescentSolution c = build_from_primer(p, a, pn, opt);
      if (!c.ok()) {
        // the support point of the last separating direction, when it meets the target
        PrimerNewtonResult direct;
        direct.converged = true;
        direct.c_v = -er.lambda_v;
        direct.c_r = -er.lambda_r;
        direct.tau = er.t;
        c = build_from_primer(p, a, direct, opt);
      }
      // certified: within 1e-7 of the proven lower bound er.t, or phi > 0 for the candidate's
      // own direction from er.t up to its time of flight
      const double tc = c.time_of_flight;
      if (c.ok() && tc >= er.t * (1.0 - 1e-7) &&
          (tc <= er.t * (1.0 + 1e-7) || certify_solution(p, a, c, er.t, vo.direction))) {
        c.certified_minimum = true;
        c.tau_lower_bound = tau_lb;
        c.tau_upper_bound = ub.found ? ub.tau : 0.0;
        c.dual_iterations = dual_iterations;
        finish_solution(c, p, opt.surface_samples);
        return c;
      }
      if (c.ok() && (!candidate.ok() || c.time_of_flight < candidate.time_of_flight)) {
        candidate = c;
      }
    }
  }

  Ctx ctx{p, a, opt};
  // Pass 1: coarse grid, branch ends resolved to 1/64 of a cell. Pass 2: branch ends
  // followed to 1e-12 relative (near-degenerate geometries put the root next to a branch
  // end close to tau_ub). Pass 3: fine grid.
  DescentSolution r = scan(ctx, tau_lb, tau_ub, std::max(2, opt.grid_points), 6);
  if (!r.ok()) r = scan(ctx, tau_lb, tau_ub, std::max(2, opt.grid_points), 44);
  if (!r.ok()) r = scan(ctx, tau_lb, tau_ub, std::max(2, opt.refine_grid_points), 44);
  if (!r.ok() && ub.found) {
    // beyond the two-segment bound (cannot hold in exact arithmetic; a safety net)
    r = scan(ctx, tau_ub, 4.0 * tau_ub, std::max(2, opt.refine_grid_points), 44);
  }
  if (r.ok()) r.certified_minimum = certify_solution(p, a, r, tau_lb, vo.direction);
  if (candidate.ok() && (!r.ok() || candidate.time_of_flight < r.time_of_flight)) {
    const int ev = ctx.evals;
    r = candidate;
    ctx.evals = ev;
  }
  r.dual_iterations = dual_iterations;
  r.tau_lower_bound = tau_lb;
  r.tau_upper_bound = ub.found ? ub.tau : 0.0;
  r.function_evaluations = ctx.evals;
  if (!r.ok()) {
    r.status = DescentStatus::Infeasible;
    r.reason = InfeasibleReason::PositionUnreachable;
    return r;
  }
  finish_solution(r, p, opt.surface_samples);
  return r;
}

}  // namespace targetkit::descent