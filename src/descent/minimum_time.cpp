#include "targetkit/descent/minimum_time.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#ifdef TK_MARGIN_DEBUG
#include <cstdio>
#endif

#include "targetkit/core/quadrature.hpp"
#include "targetkit/descent/thrust_plane.hpp"

namespace targetkit::descent {

namespace {

/// Adds the Gauss-Legendre sums A_j = int s^j/|w| ds (j = 0..2) and B_j = int s^j/|w|^3 ds
/// (j = 0..4) over [s1, s2], w = c_v + c_r s.
void add_weight_sums(const Vec3& c_v, const Vec3& c_r, double s1, double s2,
                     std::array<double, 3>& A, std::array<double, 5>& B) {
  const double half = 0.5 * (s2 - s1), mid = 0.5 * (s2 + s1);
  const double D = c_v.squaredNorm(), E = c_v.dot(c_r), F = c_r.squaredNorm();
  const GaussLegendreRule& gl = gauss_legendre_rule(12);
  for (int i = 0; i < gl.n; ++i) {
    const double s = mid + half * gl.x[i];
    const double n2 = D + 2.0 * E * s + F * s * s;
    if (!(n2 > 0.0)) continue;
    const double inv = 1.0 / std::sqrt(n2);
    const double wa = gl.w[i] * half * inv, wb = wa * inv * inv;
    A[0] += wa;
    A[1] += wa * s;
    A[2] += wa * s * s;
    double sp = 1.0;
    for (int k = 0; k < 5; ++k) {
      B[k] += wb * sp;
      sp *= s;
    }
  }
}

/// K_k = int_0^tau s^k (I - w^ w^T)/|w| ds, k = 0, 1, 2:
/// K_k = A_k I - (B_k c_v c_v^T + B_(k+1) (c_v c_r^T + c_r c_v^T) + B_(k+2) c_r c_r^T) with
/// A_k = int s^k/|w| ds and B_j = int s^j/|w|^3 ds. Closed form (|w|^2 = D + 2Es + Fs^2,
/// Q = DF - E^2): A_0..2 are L, M, N of thrust_plane.hpp, B_0 = [(Fs + E)/(Q|w|)],
/// B_1 = -[(Es + D)/(Q|w|)], B_(j+2) = (A_j - 2E B_(j+1) - D B_j)/F (for j + 2 = 3, 4 with
/// A_1, A_2). 2 x 12-point Gauss-Legendre, split where |w| is smallest, when the direction
/// is nearly constant (|c_r| tau < 0.1 |c_v|) or c_r is nearly parallel to c_v.
void projector_integrals(const Vec3& c_v, const Vec3& c_r, double tau, Mat3& k0, Mat3& k1,
                         Mat3& k2) {
  const double D = c_v.squaredNorm(), E = c_v.dot(c_r), F = c_r.squaredNorm();
  const double cn = std::sqrt(D), rn = std::sqrt(F);
  const double q = c_v.cross(c_r).squaredNorm();
  std::array<double, 3> A{};
  std::array<double, 5> B{};
  const bool closed = cn > 0.0 && rn * tau >= 0.1 * cn && std::sqrt(q) > 1e-6 * cn * rn;
  if (closed) {
    const double sf = rn;
    auto wnorm = [&](double s) { return std::sqrt(std::max(0.0, D + 2.0 * E * s + F * s * s)); };
    auto log_h = [&](double s, double wn) {
      const double t = F * s + E;
      if (t >= 0.0) return std::log(sf * wn + t);
      return std::log(q) - std::log(sf * wn - t);
    };
    const double w1 = wnorm(0.0), w2 = wnorm(tau);
    const double L = (log_h(tau, w2) - log_h(0.0, w1)) / sf;
    const double M = (w2 - w1) / F - (E / F) * L;
    const double N = ((tau / (2.0 * F) - 1.5 * E / (F * F)) * w2 - (-1.5 * E / (F * F)) * w1) +
                     (3.0 * E * E - D * F) / (2.0 * F * F) * L;
    A = {L, M, N};
    B[0] = (F * tau + E) / (q * w2) - E / (q * w1);
    B[1] = -(E * tau + D) / (q * w2) + D / (q * w1);
    B[2] = (L - 2.0 * E * B[1] - D * B[0]) / F;
    B[3] = (M - 2.0 * E * B[2] - D * B[1]) / F;
    B[4] = (N - 2.0 * E * B[3] - D * B[2]) / F;
  } else {
    double split = 0.5 * tau;
    if (F > 0.0) {
      const double smin = -E / F;
      if (smin > 1e-3 * tau && smin < (1.0 - 1e-3) * tau) split = smin;
    }
    add_weight_sums(c_v, c_r, 0.0, split, A, B);
    add_weight_sums(c_v, c_r, split, tau, A, B);
  }
  const Mat3 vv = c_v * c_v.transpose(), rr = c_r * c_r.transpose();
  const Mat3 vr = c_v * c_r.transpose() + c_r * c_v.transpose();
  k0 = A[0] * Mat3::Identity() - (B[0] * vv + B[1] * vr + B[2] * rr);
  k1 = A[1] * Mat3::Identity() - (B[1] * vv + B[2] * vr + B[3] * rr);
  k2 = A[2] * Mat3::Identity() - (B[2] * vv + B[3] * vr + B[4] * rr);
}

/// Excess of the support function over its value along a reference direction u:
/// E = int_0^tau (|w| - w.u) ds, w = c_v + c_r s, with gradient (int (w^ - u) ds,
/// int s (w^ - u) ds). Near u (|c_r| tau <= |c_v| / 2, c_v within ~25 deg of u) by 2 x 12-point
/// Gauss-Legendre on |w| - w.u = |w_perp|^2 / (|w| + w.u), free of the cancellation between
/// |w| and w.u; elsewhere from the closed-form integrals (Euler's relation for the degree-1
/// homogeneous support function: int |w| = -(c_v . first + c_r . second)).
struct Excess {
  double value = 0.0;
  Vec3 grad_v = Vec3::Zero();
  Vec3 grad_r = Vec3::Zero();
};
Excess support_excess(const Vec3& c_v, const Vec3& c_r, double tau, const Vec3& u) {
  Excess e;
  const double cvn = c_v.norm();
  if (u.squaredNorm() > 0.0 && cvn > 0.0 && c_r.norm() * tau <= 0.5 * cvn &&
      c_v.dot(u) >= 0.9 * cvn) {
    for (int half_i = 0; half_i < 2; ++half_i) {
      const double s1 = 0.5 * tau * half_i, half = 0.25 * tau, mid = s1 + half;
      const GaussLegendreRule& gl = gauss_legendre_rule(12);
      for (int i = 0; i < gl.n; ++i) {
        const double s = mid + half * gl.x[i];
        const double wgt = gl.w[i] * half;
        const Vec3 w = c_v + c_r * s;
        const double n = w.norm(), wu = w.dot(u);
        const Vec3 wp = w - wu * u;
        const double ex = wp.squaredNorm() / (n + wu);  // |w| - w.u
        const Vec3 dg = wp / n - (ex / n) * u;          // w^ - u
        e.value += wgt * ex;
        e.grad_v += wgt * dg;
        e.grad_r += (wgt * s) * dg;
      }
    }
    return e;
  }
  if (cvn == 0.0 && c_r.squaredNorm() == 0.0) return e;
  const PrimerIntegrals in = integrate_thrust_direction(c_v, c_r, 0.0, tau);
  e.value =
      -(c_v.dot(in.first) + c_r.dot(in.second)) - c_v.dot(u) * tau - c_r.dot(u) * 0.5 * tau * tau;
  e.grad_v = -in.first - u * tau;
  e.grad_r = -in.second - u * (0.5 * tau * tau);
  return e;
}

}  // namespace

Separation separation(const DescentProblem& p, double a, const Vec3& lv, const Vec3& lr, double tau,
                      const Vec3& u_ref) {
  Separation out;
  const TildeVectors tv =
      tilde_vectors(p.position, p.velocity, p.target_position, p.target_velocity, p.gravity, tau);
  // phi = lambda_V.(V~ - a tau u) + lambda_R.(R~ - a tau^2 u / 2) - a E(u)
  const Vec3 dv = tv.v_tilde - (a * tau) * u_ref;
  const Vec3 dr = tv.r_tilde - (0.5 * a * tau * tau) * u_ref;
  const Excess ex = support_excess(lv, lr, tau, u_ref);
  out.phi = lv.dot(dv) + lr.dot(dr) - a * ex.value;
  const Vec3 w_end = lv + lr * tau;
  out.dphi = -lv.dot(p.gravity) - lr.dot(p.velocity + p.gravity * tau) - a * w_end.norm();
  out.scale = lv.norm() * dv.norm() + lr.norm() * dr.norm() + a * std::abs(ex.value) +
              1e-4 * a * tau * (lv.norm() + lr.norm() * tau) * (u_ref.squaredNorm() > 0.0);
  return out;
}

double certify_unreachable(const DescentProblem& p, double a, const Vec3& lv, const Vec3& lr,
                           const UnreachableWalk& walk, int* steps, const Vec3& u_ref) {
  const auto [t0, t_end, max_steps] = walk;
  const double curvature = lr.norm() * (p.gravity.norm() + a);  // bound on |phi''|
  double t = t0;
  int n = 0;
  while (n < max_steps) {
    if (t >= t_end) {
      t = t_end;
      break;
    }
    const Separation s = separation(p, a, lv, lr, t, u_ref);
    ++n;
    const double f0 = s.phi - 1e-12 * s.scale;  // phi minus its rounding allowance
    if (!(f0 > 0.0)) break;
    const double f1 = s.dphi;
    // largest d with f0 + f1 d - M d^2 / 2 > 0 (rationalized positive root)
    double d;
    if (curvature > 0.0) {
      d = 2.0 * f0 / (std::sqrt(f1 * f1 + 2.0 * curvature * f0) - f1);
    } else {
      d = f1 < 0.0 ? f0 / -f1 : std::numeric_limits<double>::infinity();
    }
    if (!(d > 1e-13 * t)) break;  // the first zero of phi, to rounding
    t = std::min(t + d, t_end);
  }
  if (steps != nullptr) *steps = n;
  return t;
}

ReachabilityMargin reachability_margin(const DescentProblem& p, double a, double tau,
                                       const Vec3& start_v, const Vec3& start_r, const Vec3& u_ref,
                                       int max_iterations, const Vec6& keep) {
  using V6 = Eigen::Matrix<double, 6, 1>;
  ReachabilityMargin out;
  const bool masked = keep.minCoeff() < 1.0;
  const TildeVectors tv =
      tilde_vectors(p.position, p.velocity, p.target_position, p.target_velocity, p.gravity, tau);
  // b - (u, u / 2): the target relative to the end of the constant-direction arc along u
  V6 b;
  b.head<3>() = tv.v_tilde / (a * tau) - u_ref;
  b.tail<3>() = tv.r_tilde / (a * tau * tau) - 0.5 * u_ref;
  // f(z) = E(x, y; u) - z.b and its gradient; f is positively homogeneous of degree 1
  auto f_grad = [&](const V6& z, V6& grad) {
    const Excess ex = support_excess(z.head<3>(), z.tail<3>(), 1.0, u_ref);
    grad.head<3>() = ex.grad_v - b.head<3>();
    grad.tail<3>() = ex.grad_r - b.tail<3>();
    if (masked) grad = grad.cwiseProduct(keep);
    return ex.value - z.dot(b);
  };
  V6 z, g;
  z.head<3>() = start_v;
  z.tail<3>() = start_r * tau;
  if (!(z.norm() > 0.0) || !z.allFinite()) {
    z.head<3>() = tv.v_tilde / (a * tau);
    z.tail<3>() = tv.r_tilde / (a * tau * tau);
  }
  if (masked) z = z.cwiseProduct(keep);
  if (!(z.norm() > 0.0)) {
    out.converged = true;  // V~ = R~ = 0: the coasting arc reaches the target
    return out;
  }
  z.normalize();
  double f = f_grad(z, g);
  const double gtol = 1e-8 * (1.0 + b.norm()) * (u_ref.squaredNorm() > 0.0 ? 1e-3 : 1.0);
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    const V6 gt = g - g.dot(z) * z;  // gradient on the unit sphere
    if (gt.norm() <= gtol) {
      out.converged = true;
      break;
    }
    // Riemannian Newton step: P H P - f P (kept positive definite), plus z z^T on the normal
    Mat3 k0, k1, k2;
    projector_integrals(z.head<3>(), z.tail<3>(), 1.0, k0, k1, k2);
    Mat6 hess;
    hess.topLeftCorner<3, 3>() = k0;
    hess.topRightCorner<3, 3>() = k1;
    hess.bottomLeftCorner<3, 3>() = k1;
    hess.bottomRightCorner<3, 3>() = k2;
    const Mat6 zz = z * z.transpose();
    const Mat6 proj = Mat6::Identity() - zz;
    // P H P = H - z (H z)^T - (H z) z^T + (z.H z) z z^T; exact where f < 0 (the separating
    // region), |f| keeps it positive definite elsewhere
    const V6 hz = hess * z;
    Mat6 ht = hess - z * hz.transpose() - hz * z.transpose() + (z.dot(hz) + 1.0) * zz;
    ht += (std::abs(f) + 1e-15) * proj;
    if (masked) {
      // directions restricted to the kept components (free final components of eq 6)
      for (int i = 0; i < 6; ++i) {
        if (keep[i] == 0.0) {
          ht.row(i).setZero();
          ht.col(i).setZero();
          ht(i, i) = 1.0;
        }
      }
    }
    // Levenberg-Marquardt damping keeps the step within ~30 degrees on the sphere (the
    // Hessian is nearly singular along C_R parallel to C_V near a constant-direction arc)
    V6 d = V6::Zero();
    double mu = 0.0;
    for (int tr = 0; tr < 12; ++tr) {
      d = (ht + mu * proj).ldlt().solve(-gt);
      d -= d.dot(z) * z;
      if (d.norm() <= 0.5) break;
      mu = mu == 0.0 ? 2.0 * gt.norm() : 4.0 * mu;
    }
    const double slope = gt.dot(d);
#ifdef TK_MARGIN_DEBUG
    std::fprintf(stderr, "  margin it %d f %.6e |gt| %.3e |d| %.3e slope %.3e\n", it, f, gt.norm(),
                 d.norm(), slope);
#endif
    if (!d.allFinite() || !(slope < 0.0)) break;
    if (d.norm() > 0.5) d *= 0.5 / d.norm();
    double step = 1.0;
    bool moved = false;
    for (int k = 0; k < 30; ++k) {
      V6 zn = z + step * d;
      zn.normalize();
      V6 gn;
      const double fn = f_grad(zn, gn);
      if (fn <= f + 1e-4 * step * slope) {
        z = zn;
        f = fn;
        g = gn;
        moved = true;
        break;
      }
      step *= 0.5;
    }
    if (!moved) {
      out.converged = gt.norm() <= 1e3 * gtol;  // no decrease left within rounding
      break;
    }
  }
  out.margin = -f;
  out.lambda_v = z.head<3>();
  out.lambda_r = z.tail<3>() / tau;
  return out;
}

FinalStateJacobian final_state_jacobian(const DescentProblem& p, double a, const Vec3& c_v,
                                        const Vec3& c_r, double tau) {
  FinalStateJacobian j;
  const PrimerIntegrals in = integrate_thrust_direction(c_v, c_r, 0.0, tau);
  j.velocity = p.velocity + p.gravity * tau + a * in.first;
  j.position = p.position + p.velocity * tau + 0.5 * p.gravity * tau * tau + a * in.second;
  Mat3 k0, k1, k2;
  projector_integrals(c_v, c_r, tau, k0, k1, k2);
  j.dv_dcv = -a * k0;
  j.dv_dcr = -a * k1;
  j.dr_dcv = -a * k1;
  j.dr_dcr = -a * k2;
  const Vec3 w = c_v + c_r * tau;
  const double n = w.norm();
  const Vec3 u = n > 0.0 ? Vec3(-w / n) : Vec3(Vec3::Zero());
  j.dv_dtau = p.gravity + a * u;
  j.dr_dtau = p.velocity + p.gravity * tau + a * tau * u;
  return j;
}

PrimerNewtonResult primer_newton(const DescentProblem& p, double a, const Vec3& c_v,
                                 const Vec3& c_r, double tau, int max_iterations) {
  PrimerNewtonResult out;
  if (!(tau > 0.0) || !c_v.allFinite() || !c_r.allFinite()) return out;
  const double T = tau;
  const double sr = 1.0 / (a * T * T), sv = 1.0 / (a * T);
  Vec7 z;
  z.head<3>() = c_v;
  z.segment<3>(3) = c_r * T;
  z[6] = 1.0;
  const double n0 = z.head<6>().norm();
  if (!(n0 > 0.0)) return out;
  z.head<6>() /= n0;
  auto residual = [&](const Vec7& x, Vec7& r) {
    if (!(x[6] > 0.0) || !x.allFinite()) return false;
    const Vec3 cv = x.head<3>(), cr = x.segment<3>(3) / T;
    const double t = x[6] * T;
    const PrimerIntegrals in = integrate_thrust_direction(cv, cr, 0.0, t);
    const Vec3 vf = p.velocity + p.gravity * t + a * in.first;
    const Vec3 rf = p.position + p.velocity * t + 0.5 * p.gravity * t * t + a * in.second;
    for (int i = 0; i < 3; ++i) {
      r[i] = p.sigma.position[i] ? (rf[i] - p.target_position[i]) * sr : x[3 + i];
      r[3 + i] = p.sigma.velocity[i] ? (vf[i] - p.target_velocity[i]) * sv : x[i];
    }
    r[6] = x.head<6>().squaredNorm() - 1.0;
    return r.allFinite();
  };
  Vec7 r;
  if (!residual(z, r)) return out;
  double rn = r.norm();
  for (int it = 0; it < max_iterations; ++it) {
    out.iterations = it + 1;
    if (rn <= 1e-13) break;
    const Vec3 cv = z.head<3>(), cr = z.segment<3>(3) / T;
    const FinalStateJacobian fj = final_state_jacobian(p, a, cv, cr, z[6] * T);
    Mat7 jac = Mat7::Zero();
    for (int i = 0; i < 3; ++i) {
      if (p.sigma.position[i]) {
        jac.block<1, 3>(i, 0) = fj.dr_dcv.row(i) * sr;
        jac.block<1, 3>(i, 3) = fj.dr_dcr.row(i) * (sr / T);
        jac(i, 6) = fj.dr_dtau[i] * sr * T;
      } else {
        jac(i, 3 + i) = 1.0;
      }
      if (p.sigma.velocity[i]) {
        jac.block<1, 3>(3 + i, 0) = fj.dv_dcv.row(i) * sv;
        jac.block<1, 3>(3 + i, 3) = fj.dv_dcr.row(i) * (sv / T);
        jac(3 + i, 6) = fj.dv_dtau[i] * sv * T;
      } else {
        jac(3 + i, i) = 1.0;
      }
    }
    jac.block<1, 6>(6, 0) = 2.0 * z.head<6>().transpose();
    Vec7 dz = jac.partialPivLu().solve(-r);
    if (!dz.allFinite()) dz = jac.fullPivLu().solve(-r);
    bool improved = false;
    auto try_step = [&](const Vec7& d, int halvings) {
      double step = 1.0;
      for (int k = 0; k < halvings; ++k) {
        const Vec7 zn = z + step * d;
        Vec7 rr;
        if (residual(zn, rr)) {
          const double rnn = rr.norm();
          if (rnn < (1.0 - 1e-4 * step) * rn) {
            z = zn;
            r = rr;
            rn = rnn;
            return true;
          }
        }
        step *= 0.5;
      }
      return false;
    };
    if (dz.allFinite()) improved = try_step(dz, 10);
    if (!improved) {
      // Levenberg-Marquardt steps: the Jacobian is nearly singular along C_R parallel to C_V
      // when the arc is close to constant direction
      const Mat7 jtj = jac.transpose() * jac;
      const Vec7 jtr = jac.transpose() * r;
      double mu = 1e-10 * jtj.diagonal().maxCoeff();
      for (int k = 0; k < 12 && !improved; ++k, mu *= 10.0) {
        const Vec7 d = (jtj + mu * Mat7::Identity()).ldlt().solve(-jtr);
        if (d.allFinite()) improved = try_step(d, 4);
      }
    }
    if (!improved) break;
  }
  out.converged = rn <= 1e-10;
  out.c_v = z.head<3>();
  out.c_r = z.segment<3>(3) / T;
  out.tau = z[6] * T;
  return out;
}

}  // namespace targetkit::descent
