// Constant thrust acceleration with per-component constraint switches (eq 6): primer Newton
// with the transversality conditions and the certificate on the constrained components.
#include <algorithm>
#include <array>
#include <cmath>

#include "constant_accel_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/minimum_time.hpp"
#include "targetkit/descent/polynomial.hpp"
#include "targetkit/descent/thrust_plane.hpp"

namespace targetkit::descent::detail {

/// Per-component switches of eq 6 (other than all / velocity only): Newton on the primer with
/// the transversality conditions (C_R,i = 0 for a free position component, C_V,i = 0 for a free
/// velocity component), started from the fully constrained solution and, failing that, from
/// the lower-bound arc of the constrained problem; verified on the constrained components; the
/// certificate of its own direction (whose free components are zero) is checked from 1e-3 tau.
DescentSolution solve_general_switches(const DescentProblem& p, const ConstantAccelOptions& opt) {
  const double a = p.accel.max;
  DescentProblem full = p;
  full.sigma = ConstraintSwitches{};
  ConstantAccelOptions o = opt;
  o.warm_start = false;
  DescentSolution best = base_solution(p);
  best.status = DescentStatus::Infeasible;
  best.reason = InfeasibleReason::PositionUnreachable;
  const DescentSolution f = solve_constant_acceleration(full, o);
  const VelocityOnlySolution vo =
      velocity_only_constant(p.target_velocity - p.velocity, p.gravity, a);
  struct Start {
    Vec3 cv, cr;
    double tau;
  };
  std::array<Start, 3> starts{};
  int ns = 0;
  if (f.ok()) starts[ns++] = {f.c_v, f.c_r, f.time_of_flight};
  if (vo.feasible) starts[ns++] = {-vo.direction, Vec3::Zero(), vo.tau};
  if (opt.warm_start && opt.warm_time_of_flight > 0.0) {
    starts[ns++] = {opt.warm_c_v, opt.warm_c_r, opt.warm_time_of_flight};
  }
  for (int k = 0; k < ns; ++k) {
    const PrimerNewtonResult pn =
        primer_newton(p, a, starts[k].cv, starts[k].cr, starts[k].tau, 40);
    if (!pn.converged) continue;
    DescentSolution c = build_from_primer(p, a, pn, opt);
    if (c.ok() && (!best.ok() || c.time_of_flight < best.time_of_flight)) best = c;
  }
  if (!best.ok()) return best;
  best.reason = InfeasibleReason::None;
  const double tc = best.time_of_flight;
  // lower bound from the constrained velocity components: |P (dV - g tau)| <= a tau, P the
  // projection on them (eqs 84-94 restricted); below it the target is unreachable
  double t0 = 1e-3 * tc;
  {
    Vec3 pdv = p.target_velocity - p.velocity, pg = p.gravity;
    for (int i = 0; i < 3; ++i) {
      if (!p.sigma.velocity[i]) pdv[i] = pg[i] = 0.0;
    }
    const double qa = pg.squaredNorm() - a * a, qb = -2.0 * pdv.dot(pg), qc = pdv.squaredNorm();
    const double disc = qb * qb - 4.0 * qa * qc;
    if (qc > 0.0 && qa < 0.0 && disc >= 0.0) {
      const double r = (-qb - std::sqrt(disc)) / (2.0 * qa);  // the positive root (qa < 0)
      if (r > t0 && r <= tc) t0 = r;
    }
  }
  best.tau_lower_bound = t0;
  // Eaton iteration over directions restricted to the constrained components; each step is
  // also tried with the answer's own direction, which closes the last interval
  Vec6 keep;
  for (int i = 0; i < 3; ++i) {
    keep[i] = p.sigma.velocity[i] ? 1.0 : 0.0;
    keep[3 + i] = p.sigma.position[i] ? 1.0 : 0.0;
  }
  double t = t0;
  Vec3 lv = Vec3::Zero(), lr = Vec3::Zero();
  for (int k = 0; k < 40 && !best.certified_minimum; ++k) {
    if (certify_unreachable(p, a, -best.c_v, -best.c_r, {.t0 = t, .t_end = tc, .max_steps = 400}) >=
        tc * (1.0 - 1e-9)) {
      best.certified_minimum = true;
      break;
    }
    const ReachabilityMargin m = reachability_margin(p, a, t, lv, lr, Vec3::Zero(), 10, keep);
    best.dual_iterations += m.iterations;
    if (!(m.margin > 0.0)) break;
    lv = m.lambda_v;
    lr = m.lambda_r;
    const double tn = certify_unreachable(p, a, lv, lr, {.t0 = t, .t_end = tc, .max_steps = 200});
    if (tn >= tc * (1.0 - 1e-9)) {
      best.certified_minimum = true;
      break;
    }
    if (tn <= t * (1.0 + 1e-11)) break;
    t = tn;
  }
  finish_solution(best, p, opt.surface_samples);
  return best;
}

}  // namespace targetkit::descent::detail
