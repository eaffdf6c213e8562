#include "targetkit/descent/thrust_plane.hpp"

#include <cmath>

#include "targetkit/core/quadrature.hpp"

namespace targetkit::descent {

namespace {}  // namespace

TildeVectors tilde_vectors(const Vec3& r0, const Vec3& v0, const Vec3& rf, const Vec3& vf,
                           const Vec3& g, double tau) {
  TildeVectors t;
  t.v_tilde = (vf - v0) - g * tau;
  t.r_tilde = (rf - r0) - v0 * tau - 0.5 * g * tau * tau;
  return t;
}

ThrustPlaneFrame thrust_plane_frame(const Vec3& v_tilde, const Vec3& r_tilde, double parallel_tol) {
  ThrustPlaneFrame f;
  const double vn = v_tilde.norm();
  const double rn = r_tilde.norm();
  const Vec3 n = v_tilde.cross(r_tilde);
  const double nn = n.norm();
  if (vn == 0.0 || rn == 0.0 || nn <= parallel_tol * vn * rn) {
    f.degenerate = true;
    if (vn > 0.0) f.x = v_tilde / vn;
    return f;
  }
  f.x = v_tilde / vn;
  f.z = n / nn;
  f.y = f.z.cross(f.x);
  return f;
}

PrimerIntegrals integrate_thrust_direction(const Vec3& c_v, const Vec3& c_r, double s1, double s2) {
  PrimerIntegrals out;
  if (s2 == s1) return out;
  const double cn = c_v.norm();
  const double rn = c_r.norm();
  const double smax = std::max(std::abs(s1), std::abs(s2));
  const Vec3 cross = c_v.cross(c_r);
  const double q = cross.squaredNorm();  // D F - E^2
  const bool parallel = cn > 0.0 && rn > 0.0 && std::sqrt(q) <= 1e-10 * cn * rn;

  if (cn > 0.0 && rn * smax < 0.1 * cn) {
    // Nearly constant direction: Gauss-Legendre (integrand analytic, primer far from zero).
    const GaussLegendreRule& gl = gauss_legendre_rule(12);
    const double half = 0.5 * (s2 - s1), mid = 0.5 * (s2 + s1);
    for (int i = 0; i < 12; ++i) {
      const double s = mid + half * gl.x[i];
      const Vec3 w = c_v + c_r * s;
      const Vec3 u = -w / w.norm();
      out.first += gl.w[i] * half * u;
      out.second += gl.w[i] * half * s * u;
    }
    return out;
  }
  if (rn == 0.0 || cn == 0.0 || parallel) {
    // One-dimensional primer w = (alpha + beta s) e: constant direction on each side of its
    // zero.
    const Vec3 e = cn > 0.0 ? Vec3(c_v / cn) : Vec3(c_r / rn);
    const double alpha = c_v.dot(e), beta = c_r.dot(e);
    auto piece = [&](double a, double b) {
      const double m = 0.5 * (a + b);
      const double sgn = (alpha + beta * m) >= 0.0 ? 1.0 : -1.0;
      out.first += -sgn * e * (b - a);
      out.second += -sgn * e * 0.5 * (b * b - a * a);
    };
    if (beta != 0.0) {
      const double s0 = -alpha / beta;
      const double lo = std::min(s1, s2), hi = std::max(s1, s2);
      const double sign = s2 >= s1 ? 1.0 : -1.0;
      if (s0 > lo && s0 < hi) {
        piece(lo, s0);
        piece(s0, hi);
      } else {
        piece(lo, hi);
      }
      if (sign < 0.0) {
        out.first = -out.first;
        out.second = -out.second;
      }
    } else {
      piece(s1, s2);
    }
    return out;
  }
  const double D = c_v.squaredNorm(), E = c_v.dot(c_r), F = c_r.squaredNorm();
  const double sf = std::sqrt(F);
  auto wnorm = [&](double s) { return std::sqrt(std::max(0.0, D + 2.0 * E * s + F * s * s)); };
  // h(s) = sqrt(F)|w| + F s + E, rationalized as Q/(sqrt(F)|w| - (F s + E)) when F s + E < 0.
  auto log_h = [&](double s, double wn) {
    const double t = F * s + E;
    if (t >= 0.0) return std::log(sf * wn + t);
    return std::log(q) - std::log(sf * wn - t);
  };
  const double w1 = wnorm(s1), w2 = wnorm(s2);
  const double L = (log_h(s2, w2) - log_h(s1, w1)) / sf;         // int ds/|w|
  const double M = (w2 - w1) / F - (E / F) * L;                  // int s ds/|w|
  const double N = ((s2 / (2.0 * F) - 1.5 * E / (F * F)) * w2 -  // int s^2 ds/|w|
                    (s1 / (2.0 * F) - 1.5 * E / (F * F)) * w1) +
                   (3.0 * E * E - D * F) / (2.0 * F * F) * L;
  out.first = -(c_v * L + c_r * M);
  out.second = -(c_v * M + c_r * N);
  return out;
}

OnePhaseConstants one_phase_constants(double cv, double cr, double phi, double tau, double accel) {
  // Rea & Bishop eq 33.
  OnePhaseConstants k;
  const double ss = std::sqrt(cv * cv + 2.0 * cr * cv * phi * tau + cr * cr * tau * tau);
  k.p = accel * (cv - ss);
  k.g = -accel * std::log((ss + cr * tau + cv * phi) / (cv + cv * phi));
  k.k = 0.5 * accel * tau * ss;
  return k;
}

TildeVectors tilde_from_constants(const OnePhaseConstants& pgk, const Vec3& c_v, const Vec3& c_r) {
  // Rea & Bishop eq 27.
  const double D = c_v.squaredNorm(), E = c_r.dot(c_v), F = c_r.squaredNorm();
  const double sf = std::sqrt(F);
  const double f3 = F * sf, f5 = F * F * sf;
  TildeVectors t;
  const double a = pgk.p / F - E * pgk.g / f3;
  t.v_tilde = a * c_r + (pgk.g / sf) * c_v;
  t.r_tilde =
      0.5 * ((3.0 * E * E / f5 - D / f3) * pgk.g - 2.0 * pgk.k / F - 3.0 * E * pgk.p / (F * F)) *
          c_r +
      a * c_v;
  return t;
}

}  // namespace targetkit::descent
