// Rea & Bishop section X at one time of flight (evaluate_section_x: the quartic for theta_CV,
// theta_CR, rho and the residual of eq 62) and the bracketed search in tau over its
// candidates (scan, refine_branch), used by solve_constant_acceleration.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "constant_accel_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/constant_accel.hpp"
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
  const bool num_direct = rt + phi >= 0.0;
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
  // theta_r: the angle of r-tilde in the thrust plane (sin_tr, cos_tr its sine and cosine).
  const double sin_tr = tv.r_tilde.dot(fr.y) / R, cos_tr = tv.r_tilde.dot(fr.x) / R;
  const double theta_r = std::atan2(sin_tr, cos_tr);
  const double a = accel, t = tau, a2 = a * a;
  // eq 71
  const double A = 2.0 * R * V * cos_tr - V * V * t, B = R * V * sin_tr, C = a * R * t * sin_tr;
  const double Dc = -2.0 * R * V * sin_tr, Ec = R * V * cos_tr, Fc = a * R * t * cos_tr;
  // eq 76
  const double CS0 = a2 * t * t * V - V * V * V, CC0 = 2.0 * a2 * t * R * sin_tr,
               C0 = 2.0 * a * R * V * sin_tr, CS1 = 2.0 * a2 * t * R * sin_tr,
               CC1 = -2.0 * a2 * t * R * cos_tr, C1 = -2.0 * a * R * V * cos_tr,
               CS2 = a2 * t * t * V - 2.0 * a2 * t * R * cos_tr;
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
      double sd = std::sin(theta_r - thcr);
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

namespace detail {
namespace {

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

}  // namespace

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

}  // namespace detail

}  // namespace targetkit::descent
