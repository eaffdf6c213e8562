#include "targetkit/descent/constant_accel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/minimum_time.hpp"
#include "targetkit/descent/polynomial.hpp"
#include "targetkit/descent/thrust_plane.hpp"

namespace targetkit::descent {

namespace {

using constants::kPi;

/// ln[(SS + rho tau + Phi)/(1 + Phi)] without cancellation when Phi or rho tau + Phi is
/// negative (both factors rationalized with 1 - Phi^2 = sin^2(theta_CV - theta_CR)).
double log_ratio_eq62(double ss, double rt, double phi, double sin_d) {
  const double one_m_phi2 = sin_d * sin_d;
  const double num_direct = rt + phi >= 0.0;
  if (phi >= 0.0) return std::log((ss + rt + phi) / (1.0 + phi));
  if (num_direct) return std::log(ss + rt + phi) - std::log(one_m_phi2 / (1.0 - phi));
  return std::log(1.0 - phi) - std::log(ss - rt - phi);
}

}  // namespace

SectionXEvaluation evaluate_section_x(const Vec3& r0, const Vec3& v0, const Vec3& rf,
                                      const Vec3& vf, const Vec3& g, double accel, double tau) {
  SectionXEvaluation out;
  const TildeVectors tv = tilde_vectors(r0, v0, rf, vf, g, tau);
  const ThrustPlaneFrame fr = thrust_plane_frame(tv.v_tilde, tv.r_tilde);
  if (fr.degenerate) {
    out.degenerate_plane = true;
    return out;
  }
  const double V = tv.v_tilde.norm(), R = tv.r_tilde.norm();
  const double sR = tv.r_tilde.dot(fr.y) / R, cR = tv.r_tilde.dot(fr.x) / R;
  const double thR = std::atan2(sR, cR);
  const double a = accel, t = tau, a2 = a * a;
  // eq 71
  const double A = 2.0 * R * V * cR - V * V * t, B = R * V * sR, C = a * R * t * sR;
  const double Dc = -2.0 * R * V * sR, Ec = R * V * cR, Fc = a * R * t * cR;
  // eq 76
  const double CS0 = a2 * t * t * V - V * V * V, CC0 = 2.0 * a2 * t * R * sR,
               C0 = 2.0 * a * R * V * sR, CS1 = 2.0 * a2 * t * R * sR, CC1 = -2.0 * a2 * t * R * cR,
               C1 = -2.0 * a * R * V * cR, CS2 = a2 * t * t * V - 2.0 * a2 * t * R * cR;
  // eq 78
  const double D30 = CS0 * Dc * Dc + CS1 * A * Dc + CS2 * A * A;
  const double D21 = CC0 * Dc * Dc + 2.0 * CS0 * Dc * Ec + CC1 * A * Dc + CS1 * (A * Ec + B * Dc) +
                     2.0 * CS2 * A * B;
  const double D12 =
      CS0 * Ec * Ec + 2.0 * CC0 * Dc * Ec + CS1 * B * Ec + CC1 * (A * Ec + B * Dc) + CS2 * B * B;
  const double D20 = C0 * Dc * Dc + 2.0 * CS0 * Dc * Fc + C1 * A * Dc + CS1 * (A * Fc + C * Dc) +
                     2.0 * CS2 * A * C;
  const double D11 = 2.0 * C0 * Dc * Ec + 2.0 * CC0 * Dc * Fc + 2.0 * CS0 * Ec * Fc +
                     C1 * (A * Ec + B * Dc) + CC1 * (A * Fc + C * Dc) + CS1 * (B * Fc + C * Ec) +
                     2.0 * CS2 * B * C;
  const double D10 =
      CS0 * Fc * Fc + 2.0 * C0 * Dc * Fc + C1 * (A * Fc + C * Dc) + CS1 * C * Fc + CS2 * C * C;
  out.d_coeffs = {D30,
                  D21,
                  D12,
                  D20,
                  D11,
                  D10,
                  CC0 * Ec * Ec + CC1 * B * Ec,
                  C0 * Ec * Ec + 2.0 * CC0 * Ec * Fc + C1 * B * Ec + CC1 * (B * Fc + C * Ec),
                  CC0 * Fc * Fc + 2.0 * C0 * Ec * Fc + C1 * (B * Fc + C * Ec) + CC1 * C * Fc,
                  C0 * Fc * Fc + C1 * C * Fc};
  // eq 82
  const double d3m1 = D30 - D12, d1p = D12 + D10;
  Polynomial<4> q;
  q.degree = 4;
  q.c[4] = d3m1 * d3m1 + D21 * D21;
  q.c[3] = 2.0 * d3m1 * D20 + 2.0 * D21 * D11;
  q.c[2] = 2.0 * d3m1 * d1p + D20 * D20 + D11 * D11 - D21 * D21;
  q.c[1] = 2.0 * d1p * D20 - 2.0 * D21 * D11;
  q.c[0] = d1p * d1p - D11 * D11;
  for (int i = 0; i < 5; ++i) out.quartic[i] = q.c[i];
  std::array<double, 4> roots{};
  const int nroots = real_roots_in_interval(q, -1.0, 1.0, roots, 1e-10);
  for (int i = 0; i < nroots; ++i) {
    const double s = roots[i];
    if (std::abs(s) < 1e-13) continue;  // sin(theta_CV) = 0 excluded (rho = 0, eq 79)
    const double c0 = std::sqrt(std::max(0.0, 1.0 - s * s));
    const double P = d3m1 * s * s + D20 * s + d1p;
    const double Q = D21 * s + D11;
    for (int k = 0; k < 2; ++k) {
      const double c = k == 0 ? c0 : -c0;
      if (k == 1 && c0 == 0.0) break;
      // eq 80, resolving the sign of cos(theta_CV)
      const double res80 = P + c * Q;
      const double scale80 = std::abs(D30 * s * s) + std::abs(D21 * s * c) + std::abs(D12 * c * c) +
                             std::abs(D20 * s) + std::abs(D11 * c) + std::abs(D10);
      if (!(std::abs(res80) <= 1e-6 * scale80)) continue;
      // eq 72 (tan theta_CR) and eq 69 (rho > 0 selects the sign of cos theta_CR, eq 83)
      const double num = A * s + B * c + C, den = Dc * s + Ec * c + Fc;
      double thcr = std::atan2(num, den);
      double sd = std::sin(thR - thcr);
      if (sd * s < 0.0) {
        thcr = wrap_pi(thcr + kPi);
        sd = -sd;
      }
      if (sd == 0.0) continue;
      const double rho = V * s / (R * sd);
      if (!(rho > 0.0) || !std::isfinite(rho)) continue;
      const double ccr = std::cos(thcr), scr = std::sin(thcr);
      // eq 61 before squaring: a SS = a - rho V cos(theta_CR) must be positive
      const double rhs61 = a - rho * V * ccr;
      if (!(rhs61 > 0.0)) continue;
      const double thcv = std::atan2(s, c);
      const double dth = thcv - thcr;
      const double phi = std::cos(dth), sin_d = std::sin(dth);
      const double rt = rho * t;
      const double ss = std::sqrt(std::max(0.0, 1.0 + 2.0 * rt * phi + rt * rt));
      const double lr = log_ratio_eq62(ss, rt, phi, sin_d);
      if (!std::isfinite(lr)) continue;
      if (out.count >= 8) break;
      SectionXCandidate& cd = out.candidates[out.count++];
      cd.theta_cv = thcv;
      cd.theta_cr = thcr;
      cd.rho = rho;
      cd.residual = lr * sin_d / rt - V * scr / (a * t);  // eq 62
    }
  }
  return out;
}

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

namespace {

struct Ctx {
  const DescentProblem& p;
  double a;
  const ConstantAccelOptions& opt;
  int evals = 0;
  SectionXEvaluation eval(double tau) {
    ++evals;
    return evaluate_section_x(p.position, p.velocity, p.target_position, p.target_velocity,
                              p.gravity, a, tau);
  }
};

DescentSolution base_solution(const DescentProblem& p) {
  DescentSolution s;
  s.initial_position = p.position;
  s.initial_velocity = p.velocity;
  s.gravity = p.gravity;
  return s;
}

/// Solution from a section X candidate at tau; status Ok only when the final state is met.
DescentSolution build_from_candidate(const Ctx& ctx, double tau, const SectionXCandidate& c) {
  const DescentProblem& p = ctx.p;
  DescentSolution s = base_solution(p);
  const TildeVectors tv =
      tilde_vectors(p.position, p.velocity, p.target_position, p.target_velocity, p.gravity, tau);
  const ThrustPlaneFrame fr = thrust_plane_frame(tv.v_tilde, tv.r_tilde);
  const Vec3 ucv = std::cos(c.theta_cv) * fr.x + std::sin(c.theta_cv) * fr.y;
  const Vec3 ucr = std::cos(c.theta_cr) * fr.x + std::sin(c.theta_cr) * fr.y;
  // C_V from the final Hamiltonian (eq 65); the steering does not depend on it.
  const double inv_cv = 1.0 - (c.rho * p.target_velocity.dot(ucr) + p.gravity.dot(ucv)) / ctx.a;
  const double cv = (inv_cv > 1e-12 && std::isfinite(inv_cv)) ? 1.0 / inv_cv : 1.0;
  s.c_v = cv * ucv;
  s.c_r = cv * c.rho * ucr;
  s.theta_cv = c.theta_cv;
  s.theta_cr = c.theta_cr;
  s.rho = c.rho;
  s.time_of_flight = tau;
  s.phase_count = 1;
  s.phases[0] = {ctx.a, tau, 0.0};
  s.performance_index = ctx.a * tau;
  s.structure = ThrustStructure::Constant;
  s.status = DescentStatus::Ok;
  finish_solution(s, p, 0);
  const double ptol = ctx.opt.position_tol + 1e-9 * tv.r_tilde.norm();
  if (!(s.position_miss <= ptol && s.velocity_miss <= ctx.opt.velocity_tol)) {
    s.status = DescentStatus::Infeasible;
  }
  return s;
}

double candidate_distance(const SectionXCandidate& x, const SectionXCandidate& y) {
  return std::abs(wrap_pi(x.theta_cv - y.theta_cv)) + std::abs(wrap_pi(x.theta_cr - y.theta_cr));
}

int nearest_candidate(const SectionXEvaluation& e, double theta_cv, double theta_cr) {
  int best = -1;
  double bd = 1e300;
  for (int i = 0; i < e.count; ++i) {
    const double d = std::abs(wrap_pi(e.candidates[i].theta_cv - theta_cv)) +
                     std::abs(wrap_pi(e.candidates[i].theta_cr - theta_cr));
    if (d < bd) {
      bd = d;
      best = i;
    }
  }
  return best;
}

/// Illinois regula falsi on one branch between (ta, ca) and (tb, cb), residuals of opposite
/// sign; the branch is followed by continuity of theta_CV.
bool refine_branch(Ctx& ctx, double ta, SectionXCandidate ca, double tb, SectionXCandidate cb,
                   double& tau_out, SectionXCandidate& c_out) {
  double fa = ca.residual, fb = cb.residual;
  int side = 0;
  const double width0 = tb - ta;
  auto dist = [](const SectionXCandidate& x, const SectionXCandidate& y) {
    return std::abs(wrap_pi(x.theta_cv - y.theta_cv)) + std::abs(wrap_pi(x.theta_cr - y.theta_cr));
  };
  for (int it = 0; it < 80; ++it) {
    // A branch that ends inside the bracket (quartic roots merging) shows as endpoints that
    // stay apart while the bracket shrinks: not a root of eq 62, abandon it.
    if ((tb - ta) < 1e-3 * width0 && dist(ca, cb) > 1e-2) return false;
    double t = (ta * fb - tb * fa) / (fb - fa);
    if (!(t > ta && t < tb)) t = 0.5 * (ta + tb);
    const double frac = (t - ta) / (tb - ta);
    const double pcv = ca.theta_cv + wrap_pi(cb.theta_cv - ca.theta_cv) * frac;
    const double pcr = ca.theta_cr + wrap_pi(cb.theta_cr - ca.theta_cr) * frac;
    const SectionXEvaluation e = ctx.eval(t);
    const int k = nearest_candidate(e, pcv, pcr);
    if (k < 0) return false;
    const SectionXCandidate c = e.candidates[k];
#ifdef TK_DESCENT_DEBUG
    std::fprintf(stderr, "  it %d t=%.12f r=%.3g [%.12f %.12f]\n", it, t, c.residual, ta, tb);
#endif
    if (std::abs(c.residual) <= 1e-13 || (tb - ta) <= 1e-13 * tb) {
      tau_out = t;
      c_out = c;
      return true;
    }
    if ((c.residual < 0.0) == (fa < 0.0)) {
      ta = t;
      fa = c.residual;
      ca = c;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      tb = t;
      fb = c.residual;
      cb = c;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
    if ((tb - ta) <= 1e-13 * tb) {
      tau_out = std::abs(fa) < std::abs(fb) ? ta : tb;
      c_out = std::abs(fa) < std::abs(fb) ? ca : cb;
      return true;
    }
  }
  tau_out = std::abs(fa) < std::abs(fb) ? ta : tb;
  c_out = std::abs(fa) < std::abs(fb) ? ca : cb;
  return true;
}

/// Sign changes of eq 62 between two evaluated points, branch by branch. Where the number of
/// candidates differs between the ends (branches are born or end inside the cell: quartic
/// roots merging or leaving [-1, 1], or failing eq 61/69), the cell is halved up to `depth`
/// times so that a root close to a branch end is still bracketed on its own branch.
void process_cell(Ctx& ctx, double ta, const SectionXEvaluation& ea, double tb,
                  const SectionXEvaluation& eb, int depth_end, int depth_ambiguous,
                  DescentSolution& best) {
  const bool count_change = ea.count != eb.count;
  bool ambiguous = false;
  for (int j = 0; j < ea.count && !count_change && !ambiguous; ++j) {
    // ambiguous continuation: the nearest candidate is not clearly nearer than the next one
    double d1 = 1e300, d2 = 1e300;
    for (int i = 0; i < eb.count; ++i) {
      const double d = candidate_distance(ea.candidates[j], eb.candidates[i]);
      if (d < d1) {
        d2 = d1;
        d1 = d;
      } else if (d < d2) {
        d2 = d;
      }
    }
    if (!(d1 < 0.5 * d2)) ambiguous = true;
  }
  if ((count_change && depth_end > 0 && (tb - ta) > 1e-12 * tb) ||
      (ambiguous && depth_ambiguous > 0)) {
    const double tm = 0.5 * (ta + tb);
    const SectionXEvaluation em = ctx.eval(tm);
    const int de = count_change ? depth_end - 1 : depth_end;
    const int da = ambiguous ? depth_ambiguous - 1 : depth_ambiguous;
    process_cell(ctx, ta, ea, tm, em, de, da, best);
    if (best.ok()) return;  // the smallest root is in the left half
    process_cell(ctx, tm, em, tb, eb, de, da, best);
    return;
  }
  for (int j = 0; j < ea.count; ++j) {
    const SectionXCandidate& ca = ea.candidates[j];
    const int k = nearest_candidate(eb, ca.theta_cv, ca.theta_cr);
    if (k < 0) continue;
    const SectionXCandidate& cb = eb.candidates[k];
    // mutual nearest neighbours only: a branch that ends is not continued by another one
    if (nearest_candidate(ea, cb.theta_cv, cb.theta_cr) != j) continue;
    if ((ca.residual < 0.0) == (cb.residual < 0.0) && ca.residual != 0.0) continue;
    double tr = 0.0;
    SectionXCandidate cr;
    if (ca.residual == 0.0) {
      tr = ta;
      cr = ca;
    } else if (!refine_branch(ctx, ta, ca, tb, cb, tr, cr)) {
      continue;
    }
    DescentSolution s = build_from_candidate(ctx, tr, cr);
#ifdef TK_DESCENT_DEBUG
    std::fprintf(stderr, "bracket [%.6f %.6f] -> %.9f cand(%.4f %.4f %.4g r=%.3g) miss %.3g %.3g\n",
                 ta, tb, tr, cr.theta_cv, cr.theta_cr, cr.rho, cr.residual, s.position_miss,
                 s.velocity_miss);
#endif
    if (s.ok() && (!best.ok() || s.time_of_flight < best.time_of_flight)) best = s;
  }
}

/// Scans [lo, hi] with n points; returns the smallest verified root (status Ok) or an
/// Infeasible solution.
DescentSolution scan(Ctx& ctx, double lo, double hi, int n, int depth_end) {
  DescentSolution best = base_solution(ctx.p);
  double tprev = lo;
  SectionXEvaluation eprev = ctx.eval(lo);
  for (int i = 1; i < n; ++i) {
    const double t = lo + (hi - lo) * i / (n - 1);
    const SectionXEvaluation e = ctx.eval(t);
    process_cell(ctx, tprev, eprev, t, e, depth_end, 6, best);
    if (best.ok()) return best;
    tprev = t;
    eprev = e;
  }
  return best;
}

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

/// Solution from a converged primer Newton result: C_V scaled by the final Hamiltonian
/// (eq 65, as build_from_candidate), thrust-plane angles at tau; status Ok only when the
/// closed-form final state meets the target.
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

/// The minimum-time certificate of a verified solution: phi > 0 for its own direction
/// -(C_V, C_R) on [from, tau_o) (minimum_time.hpp), to 1e-9 relative.
bool certify_solution(const DescentProblem& p, double a, const DescentSolution& s, double from,
                      const Vec3& u_lb) {
  if (from >= s.time_of_flight) return from <= s.time_of_flight * (1.0 + 1e-9);
  const double t =
      certify_unreachable(p, a, -s.c_v, -s.c_r, from, s.time_of_flight, 200, nullptr, u_lb);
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
    const double tn = certify_unreachable(p, a, lv, lr, t, t_max, 60, nullptr, u_lb);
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

}  // namespace

/// Per-component switches of eq 6 (other than all / velocity only): Newton on the primer with
/// the transversality conditions (C_R,i = 0 for a free position component, C_V,i = 0 for a free
/// velocity component), started from the fully constrained solution and, failing that, from
/// the lower-bound arc of the constrained problem; verified on the constrained components; the
/// certificate of its own direction (whose free components are zero) is checked from 1e-3 tau.
static DescentSolution solve_general_switches(const DescentProblem& p,
                                              const ConstantAccelOptions& opt) {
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
    if (certify_unreachable(p, a, -best.c_v, -best.c_r, t, tc, 400) >= tc * (1.0 - 1e-9)) {
      best.certified_minimum = true;
      break;
    }
    const ReachabilityMargin m = reachability_margin(p, a, t, lv, lr, Vec3::Zero(), 10, keep);
    best.dual_iterations += m.iterations;
    if (!(m.margin > 0.0)) break;
    lv = m.lambda_v;
    lr = m.lambda_r;
    const double tn = certify_unreachable(p, a, lv, lr, t, tc, 200);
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

namespace {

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
