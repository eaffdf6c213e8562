// Universal-variable Kepler propagation and its analytic state transition matrix.
// Method and derivation: docs/methods-closed-forms.md, section "Kepler".
#include "targetkit/propagation/kepler.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::propagation {
namespace {

/// Stumpff functions c0..c5 of psi (Battin 1987 eq. 4.70-ish series definition):
///   c_k(psi) = sum_{j>=0} (-psi)^j / (k + 2j)!
struct Stumpff {
  double c0, c1, c2, c3, c4, c5;
};

Stumpff stumpff(double psi) {
  Stumpff s{};
  if (std::abs(psi) < 1.0) {
    // Series; |psi| < 1 so 12 terms reach ~1e-20 relative.
    double term[6];
    // c_k = 1/k! - psi/(k+2)! + psi^2/(k+4)! ...
    static constexpr double kInvFact[] = {1.0,
                                          1.0,
                                          1.0 / 2.0,
                                          1.0 / 6.0,
                                          1.0 / 24.0,
                                          1.0 / 120.0,
                                          1.0 / 720.0,
                                          1.0 / 5040.0,
                                          1.0 / 40320.0,
                                          1.0 / 362880.0,
                                          1.0 / 3628800.0,
                                          1.0 / 39916800.0,
                                          1.0 / 479001600.0,
                                          1.0 / 6227020800.0,
                                          1.0 / 87178291200.0,
                                          1.0 / 1307674368000.0,
                                          1.0 / 20922789888000.0,
                                          1.0 / 355687428096000.0,
                                          1.0 / 6402373705728000.0,
                                          1.0 / 121645100408832000.0,
                                          1.0 / 2432902008176640000.0,
                                          1.0 / 51090942171709440000.0,
                                          1.0 / 1124000727777607680000.0,
                                          1.0 / 25852016738884976640000.0,
                                          1.0 / 620448401733239439360000.0,
                                          1.0 / 15511210043330985984000000.0,
                                          1.0 / 403291461126605635584000000.0,
                                          1.0 / 10888869450418352160768000000.0};
    for (int k = 0; k < 6; ++k) {
      double sum = 0.0;
      double p = 1.0;
      for (int j = 0; j < 11; ++j) {
        sum += p * kInvFact[k + 2 * j];
        p *= -psi;
      }
      term[k] = sum;
    }
    s.c0 = term[0];
    s.c1 = term[1];
    s.c2 = term[2];
    s.c3 = term[3];
    s.c4 = term[4];
    s.c5 = term[5];
  } else if (psi > 0.0) {
    const double z = std::sqrt(psi);
    const double cz = std::cos(z);
    const double sz = std::sin(z);
    s.c0 = cz;
    s.c1 = sz / z;
    s.c2 = (1.0 - cz) / psi;
    s.c3 = (z - sz) / (psi * z);
    s.c4 = (0.5 - s.c2) / psi;
    s.c5 = (1.0 / 6.0 - s.c3) / psi;
  } else {
    const double z = std::sqrt(-psi);
    const double cz = std::cosh(z);
    const double sz = std::sinh(z);
    s.c0 = cz;
    s.c1 = sz / z;
    s.c2 = (cz - 1.0) / (-psi);
    s.c3 = (sz - z) / (-psi * z);
    s.c4 = (0.5 - s.c2) / psi;
    s.c5 = (1.0 / 6.0 - s.c3) / psi;
  }
  return s;
}

/// Battin's universal functions U_k(chi; alpha) = chi^k c_k(alpha chi^2).
struct Universal {
  double u0, u1, u2, u3, u4, u5;
};

Universal universal(double chi, double alpha) {
  const Stumpff s = stumpff(alpha * chi * chi);
  const double x2 = chi * chi;
  return {s.c0, chi * s.c1, x2 * s.c2, x2 * chi * s.c3, x2 * x2 * s.c4, x2 * x2 * chi * s.c5};
}

void validate(double gm, const Vec6& x0, double dt, const char* who) {
  if (!(gm > 0.0) || !std::isfinite(gm)) {
    throw InputError(fmt::format("{}: gm must be finite and > 0 m^3/s^2, got {}", who, gm));
  }
  if (!x0.allFinite()) {
    throw InputError(fmt::format("{}: x0 must be finite, got [{}, {}, {}, {}, {}, {}]", who, x0[0],
                                 x0[1], x0[2], x0[3], x0[4], x0[5]));
  }
  if (!std::isfinite(dt)) {
    throw InputError(fmt::format("{}: dt must be finite, got {}", who, dt));
  }
  if (!(x0.head<3>().norm() > 0.0)) {
    throw InputError(fmt::format("{}: |r0| must be > 0 m, got 0", who));
  }
}

/// Solution of the universal Kepler equation and the scalars everything else needs.
struct KeplerSolve {
  double r0n;     // |r0|
  double sigma0;  // r0.v0 / sqrt(gm)
  double alpha;   // 1/a [1/m]
  double chi;     // universal anomaly [sqrt(m)], including whole revolutions
  double r;       // |r(t)|
  Universal u;
};

/// The universal Kepler equation's root chi (whole elliptic periods removed first, then a
/// bracketed Laguerre-Conway iteration): r0 U1 + sigma0 U2 + U3 = sqrt(gm) dt.
double solve_universal(double gm, double r0n, double s0, double alpha, double dt, const char* who) {
  const double sqmu = std::sqrt(gm);
  // Elliptic: remove whole periods; chi advances by 2 pi / sqrt(alpha) per period.
  double t_reduced = dt;
  double chi_shift = 0.0;
  if (alpha > 0.0) {
    const double period = constants::kTwoPi / (sqmu * alpha * std::sqrt(alpha));
    const double n_rev = std::round(dt / period);
    if (n_rev != 0.0) {
      t_reduced = dt - n_rev * period;
      chi_shift = n_rev * constants::kTwoPi / std::sqrt(alpha);
    }
  }
  const double target = sqmu * t_reduced;

  // F(chi) = r0 U1 + sigma0 U2 + U3 - sqrt(mu) t; F'(chi) = r(chi) > 0, so F is increasing and
  // the root has the sign of t. Bracket [lo, hi] with F(lo) <= 0 <= F(hi).
  auto eval = [&](double chi, double& f, double& fp, double& fpp) {
    const Universal u = universal(chi, alpha);
    f = r0n * u.u1 + s0 * u.u2 + u.u3 - target;
    fp = r0n * u.u0 + s0 * u.u1 + u.u2;
    fpp = s0 * u.u0 + (1.0 - alpha * r0n) * u.u1;
  };

  if (target == 0.0) {
    return chi_shift;
  } else {
    // Initial guess (Vallado 2013, algorithm 8).
    double chi = target / r0n;
    if (alpha > 0.0) {
      chi = target * alpha;
    } else if (alpha < 0.0) {
      const double a = 1.0 / alpha;
      const double sgn = target > 0.0 ? 1.0 : -1.0;
      const double den = s0 * sqmu + sgn * std::sqrt(-gm * a) * (1.0 - r0n * alpha);
      const double arg = -2.0 * gm * alpha * t_reduced / den;
      if (arg > 0.0 && std::isfinite(arg)) {
        const double guess = sgn * std::sqrt(-a) * std::log(arg);
        if (std::isfinite(guess) && guess * target > 0.0) chi = guess;
      }
    }
    // Bracket.
    double lo, hi;
    double f, fp, fpp;
    const double start = std::max(std::abs(chi), std::abs(target) / r0n);
    if (target > 0.0) {
      lo = 0.0;
      hi = start;
    } else {
      hi = 0.0;
      lo = -start;
    }
    if (alpha > 0.0) {
      // |t_reduced| <= period/2 implies |chi| <= 2 pi / sqrt(alpha) (half a period of chi
      // could exceed pi/sqrt(alpha) for eccentric orbits, never a full one).
      const double lim = constants::kTwoPi / std::sqrt(alpha);
      if (target > 0.0) {
        hi = lim;
      } else {
        lo = -lim;
      }
      chi = std::clamp(chi, lo, hi);
    } else {
      double& edge = target > 0.0 ? hi : lo;
      bool bracketed = false;
      for (int i = 0; i < 200 && !bracketed; ++i) {
        eval(edge, f, fp, fpp);
        if (!std::isfinite(f)) {
          throw NumericalError(
              fmt::format("{}: universal Kepler equation overflowed (dt = {} s, alpha = {} 1/m)",
                          who, dt, alpha));
        }
        bracketed = (target > 0.0) == (f >= 0.0);
        if (!bracketed) {
          (target > 0.0 ? lo : hi) = edge;
          edge *= 2.0;
        }
      }
      if (!bracketed) {
        throw NumericalError(
            fmt::format("{}: could not bracket the universal anomaly (dt = {} s, alpha = {} 1/m)",
                        who, dt, alpha));
      }
      chi = std::clamp(chi, lo, hi);
    }

    // Laguerre-Conway iteration (n = 5), kept inside the bracket; bisection if it leaves.
    constexpr double kN = 5.0;
    bool converged = false;
    for (int it = 0; it < 100; ++it) {
      eval(chi, f, fp, fpp);
      if (f == 0.0) {
        converged = true;
        break;
      }
      if (f < 0.0) {
        lo = std::max(lo, chi);
      } else {
        hi = std::min(hi, chi);
      }
      const double disc = std::abs((kN - 1.0) * (kN - 1.0) * fp * fp - kN * (kN - 1.0) * f * fpp);
      const double den = fp + (fp >= 0.0 ? 1.0 : -1.0) * std::sqrt(disc);
      double next = chi - kN * f / den;
      if (!(next > lo && next < hi) || !std::isfinite(next)) next = 0.5 * (lo + hi);
      const double step = next - chi;
      chi = next;
      if (std::abs(step) <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(chi) ||
          hi - lo <= 4.0 * std::numeric_limits<double>::epsilon() * std::abs(chi)) {
        converged = true;
        break;
      }
    }
    if (!converged) {
      throw NumericalError(fmt::format(
          "{}: universal Kepler equation did not converge in 100 iterations (dt = {} s, "
          "alpha = {} 1/m, residual {} sqrt(m))",
          who, dt, alpha, f));
    }
    return chi + chi_shift;
  }
}

KeplerSolve solve_kepler(double gm, const Vec6& x0, double dt, const char* who) {
  const Vec3 r0 = x0.head<3>();
  const Vec3 v0 = x0.tail<3>();
  const double sqmu = std::sqrt(gm);
  KeplerSolve k{};
  k.r0n = r0.norm();
  k.sigma0 = r0.dot(v0) / sqmu;
  k.alpha = 2.0 / k.r0n - v0.squaredNorm() / gm;
  const double r0n = k.r0n;
  const double s0 = k.sigma0;
  const double alpha = k.alpha;
  k.chi = solve_universal(gm, r0n, s0, alpha, dt, who);
  k.u = universal(k.chi, alpha);
  k.r = r0n * k.u.u0 + s0 * k.u.u1 + k.u.u2;
  if (!std::isfinite(k.r) || !(k.r > 0.0)) {
    throw NumericalError(
        fmt::format("{}: radius at dt = {} s is not finite and positive ({} m)", who, dt, k.r));
  }
  return k;
}

}  // namespace

double universal_anomaly(double gm, double r0, double sigma0, double alpha, double dt) {
  if (!(gm > 0.0) || !std::isfinite(gm) || !(r0 > 0.0) || !std::isfinite(r0) ||
      !std::isfinite(sigma0) || !std::isfinite(alpha) || !std::isfinite(dt)) {
    throw InputError(fmt::format(
        "universal_anomaly: gm and r0 must be > 0 and every input finite, got gm = {}, r0 = {}, "
        "sigma0 = {}, alpha = {}, dt = {}",
        gm, r0, sigma0, alpha, dt));
  }
  return solve_universal(gm, r0, sigma0, alpha, dt, "universal_anomaly");
}

Vec6 kepler_propagate(double gm, const Vec6& x0, double dt) {
  validate(gm, x0, dt, "kepler_propagate");
  const KeplerSolve k = solve_kepler(gm, x0, dt, "kepler_propagate");
  const double sqmu = std::sqrt(gm);
  const Universal& u = k.u;
  const double f = 1.0 - u.u2 / k.r0n;
  const double g = (k.r0n * u.u1 + k.sigma0 * u.u2) / sqmu;
  const double fdot = -sqmu * u.u1 / (k.r * k.r0n);
  const double gdot = 1.0 - u.u2 / k.r;
  Vec6 x;
  x.head<3>() = f * x0.head<3>() + g * x0.tail<3>();
  x.tail<3>() = fdot * x0.head<3>() + gdot * x0.tail<3>();
  return x;
}

KeplerStmResult kepler_propagate_with_stm(double gm, const Vec6& x0, double dt) {
  validate(gm, x0, dt, "kepler_propagate_with_stm");
  const KeplerSolve k = solve_kepler(gm, x0, dt, "kepler_propagate_with_stm");
  const double sqmu = std::sqrt(gm);
  const Vec3 r0 = x0.head<3>();
  const Vec3 v0 = x0.tail<3>();
  const Universal& u = k.u;
  const double r0n = k.r0n, s0 = k.sigma0, alpha = k.alpha, chi = k.chi, r = k.r;

  const double f = 1.0 - u.u2 / r0n;
  const double g = (r0n * u.u1 + s0 * u.u2) / sqmu;
  const double fdot = -sqmu * u.u1 / (r * r0n);
  const double gdot = 1.0 - u.u2 / r;

  // d U_k / d alpha = -(chi U_{k+1} - k U_{k+2}) / 2 (from the series of U_k).
  const double u0a = -0.5 * chi * u.u1;
  const double u1a = -0.5 * (chi * u.u2 - u.u3);
  const double u2a = -0.5 * (chi * u.u3 - 2.0 * u.u4);
  const double u3a = -0.5 * (chi * u.u4 - 3.0 * u.u5);

  // Gradients of the scalars with respect to x0 = [r0; v0] (row vectors as Vec6).
  Vec6 d_r0n, d_s0, d_alpha;
  d_r0n << r0 / r0n, Vec3::Zero();
  d_s0 << v0 / sqmu, r0 / sqmu;
  d_alpha << -2.0 * r0 / (r0n * r0n * r0n), -2.0 * v0 / gm;

  // Implicit chi(x0) from K = r0n U1 + s0 U2 + U3 = sqrt(mu) dt, dK/dchi = r.
  const double k_alpha = r0n * u1a + s0 * u2a + u3a;
  const Vec6 d_chi = -(u.u1 * d_r0n + u.u2 * d_s0 + k_alpha * d_alpha) / r;
  // r = r0n U0 + s0 U1 + U2.
  const double r_alpha = r0n * u0a + s0 * u1a + u2a;
  const double r_chi = -alpha * r0n * u.u1 + s0 * u.u0 + u.u1;
  const Vec6 d_r = u.u0 * d_r0n + u.u1 * d_s0 + r_alpha * d_alpha + r_chi * d_chi;

  const Vec6 d_f = (u.u2 / (r0n * r0n)) * d_r0n - (u2a * d_alpha + u.u1 * d_chi) / r0n;
  const Vec6 d_g = -(u3a * d_alpha + u.u2 * d_chi) / sqmu;  // g = dt - U3 / sqrt(mu)
  const Vec6 d_fdot =
      -sqmu / (r * r0n) * (u1a * d_alpha + u.u0 * d_chi) - fdot * (d_r / r + d_r0n / r0n);
  const Vec6 d_gdot = -(u2a * d_alpha + u.u1 * d_chi) / r + (u.u2 / (r * r)) * d_r;

  KeplerStmResult out;
  out.x.head<3>() = f * r0 + g * v0;
  out.x.tail<3>() = fdot * r0 + gdot * v0;
  const Mat3 eye = Mat3::Identity();
  out.stm.block<3, 3>(0, 0) = f * eye;
  out.stm.block<3, 3>(0, 3) = g * eye;
  out.stm.block<3, 3>(3, 0) = fdot * eye;
  out.stm.block<3, 3>(3, 3) = gdot * eye;
  out.stm.topRows<3>() += r0 * d_f.transpose() + v0 * d_g.transpose();
  out.stm.bottomRows<3>() += r0 * d_fdot.transpose() + v0 * d_gdot.transpose();
  return out;
}

double kepler_min_radius(double gm, const Vec6& x0, double dt) {
  Vec6 a = x0;
  if (dt < 0.0) {
    a = kepler_propagate(gm, x0, dt);
    dt = -dt;
  }
  const Vec6 b = kepler_propagate(gm, a, dt);
  const Vec3 r = a.head<3>(), v = a.tail<3>();
  const double r0 = r.norm(), r1 = b.head<3>().norm();
  const double ends = std::min(r0, r1);
  const Vec3 h = r.cross(v);
  const Vec3 evec = v.cross(h) / gm - r / r0;
  const double e = evec.norm();
  if (e < 1e-12) return ends;  // circular: the radius is constant
  const double rp = h.squaredNorm() / (gm * (1.0 + e));
  const double inv_a = 2.0 / r0 - v.squaredNorm() / gm;
  const double rdotv = r.dot(v);
  if (inv_a > 0.0) {
    // Elliptic: time from `a` to the next periapsis, from the mean anomaly in (-pi, pi].
    const double sma = 1.0 / inv_a;
    const double ecc_anomaly =
        std::atan2(rdotv / (e * std::sqrt(gm * sma)), (1.0 - r0 * inv_a) / e);
    const double mean = ecc_anomaly - e * std::sin(ecc_anomaly);
    const double n = std::sqrt(gm * inv_a * inv_a * inv_a);
    const double to_periapsis = (mean <= 0.0 ? -mean : 2.0 * constants::kPi - mean) / n;
    return to_periapsis <= dt ? std::min(ends, rp) : ends;
  }
  // Parabolic or hyperbolic: approaching at the start and receding at the end.
  const bool passed = rdotv < 0.0 && b.head<3>().dot(b.tail<3>()) > 0.0;
  return passed ? std::min(ends, rp) : ends;
}

Mat6 symplectic_unit() {
  Mat6 j = Mat6::Zero();
  j.block<3, 3>(0, 3) = Mat3::Identity();
  j.block<3, 3>(3, 0) = -Mat3::Identity();
  return j;
}

Mat6 symplectic_inverse(const Mat6& phi) {
  // -J Phi^T J with J = [0 I; -I 0]: blocks [A B; C D] -> [D^T -B^T; -C^T A^T].
  Mat6 inv;
  inv.block<3, 3>(0, 0) = phi.block<3, 3>(3, 3).transpose();
  inv.block<3, 3>(0, 3) = -phi.block<3, 3>(0, 3).transpose();
  inv.block<3, 3>(3, 0) = -phi.block<3, 3>(3, 0).transpose();
  inv.block<3, 3>(3, 3) = phi.block<3, 3>(0, 0).transpose();
  return inv;
}

Vec6 kepler_primer_propagate(double gm, const Vec6& x0, const Vec6& primer0, double dt) {
  if (!primer0.allFinite()) {
    throw InputError("kepler_primer_propagate: primer0 must be finite");
  }
  return kepler_propagate_with_stm(gm, x0, dt).stm * primer0;
}

Vec6 kepler_adjoint_propagate(double gm, const Vec6& x0, const Vec6& adjoint0, double dt) {
  if (!adjoint0.allFinite()) {
    throw InputError("kepler_adjoint_propagate: adjoint0 must be finite");
  }
  return symplectic_inverse(kepler_propagate_with_stm(gm, x0, dt).stm).transpose() * adjoint0;
}

}  // namespace targetkit::propagation
