// Lambert's problem after Izzo (2015), "Revisiting Lambert's problem", CMDA 121:1-15.
// Equation numbers below refer to that paper.
#include "targetkit/propagation/lambert.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::propagation {
namespace {

using constants::kPi;

/// Geometry of one problem, non-dimensionalized (eq. 7 and the surrounding text).
struct Geometry {
  double lambda;    // in [-1, 1]
  double t;         // non-dimensional time of flight T = sqrt(2 gm / s^3) tof
  double gamma;     // sqrt(gm s / 2)
  double rho;       // (|r1| - |r2|) / c
  double sigma;     // sqrt(1 - rho^2)
  double r1n, r2n;  // |r1|, |r2|
  Vec3 ir1, ir2, it1, it2;
};

Geometry make_geometry(const Vec3& r1, const Vec3& r2, double tof, double gm, bool prograde,
                       const char* who) {
  if (!r1.allFinite() || !r2.allFinite()) {
    throw InputError(fmt::format("{}: r1 and r2 must be finite", who));
  }
  if (!(tof > 0.0) || !std::isfinite(tof)) {
    throw InputError(fmt::format("{}: tof must be finite and > 0 s, got {}", who, tof));
  }
  if (!(gm > 0.0) || !std::isfinite(gm)) {
    throw InputError(fmt::format("{}: gm must be finite and > 0 m^3/s^2, got {}", who, gm));
  }
  Geometry g{};
  g.r1n = r1.norm();
  g.r2n = r2.norm();
  if (!(g.r1n > 0.0) || !(g.r2n > 0.0)) {
    throw InputError(
        fmt::format("{}: |r1| and |r2| must be > 0 m, got {} and {}", who, g.r1n, g.r2n));
  }
  const double c = (r2 - r1).norm();
  const double s = 0.5 * (g.r1n + g.r2n + c);
  g.ir1 = r1 / g.r1n;
  g.ir2 = r2 / g.r2n;
  Vec3 ih = g.ir1.cross(g.ir2);
  const double sin_angle = ih.norm();
  if (!(sin_angle > 1e-12)) {
    throw InputError(
        fmt::format("{}: r1 and r2 are collinear (|r1 x r2|/(|r1||r2|) = {}, must be > 1e-12): the "
                    "transfer plane is undefined",
                    who, sin_angle));
  }
  ih /= sin_angle;
  double lambda = std::sqrt(std::max(0.0, 1.0 - c / s));
  if (ih.z() < 0.0) {
    lambda = -lambda;
    g.it1 = g.ir1.cross(ih);
    g.it2 = g.ir2.cross(ih);
  } else {
    g.it1 = ih.cross(g.ir1);
    g.it2 = ih.cross(g.ir2);
  }
  if (!prograde) {
    lambda = -lambda;
    g.it1 = -g.it1;
    g.it2 = -g.it2;
  }
  g.lambda = lambda;
  g.t = std::sqrt(2.0 * gm / (s * s * s)) * tof;
  g.gamma = std::sqrt(gm * s / 2.0);
  g.rho = (g.r1n - g.r2n) / c;
  g.sigma = std::sqrt(std::max(0.0, 1.0 - g.rho * g.rho));
  return g;
}

/// Gauss hypergeometric 2F1(3, 1; 5/2; z) by its series (Battin's form, used near x = 1).
double hypergeometric(double z) {
  double sum = 1.0, term = 1.0;
  for (int j = 0; j < 200; ++j) {
    term *= (3.0 + j) * (1.0 + j) / (2.5 + j) * z / (j + 1.0);
    sum += term;
    if (std::abs(term) < 1e-17 * std::abs(sum)) break;
  }
  return sum;
}

/// Non-dimensional time of flight T(x) for M revolutions (eq. 9 Lancaster form; Battin's
/// series for |x - 1| < 0.01; Lagrange's form for 0.01 <= |x - 1| < 0.2).
double x_to_tof(double x, int m, double lambda) {
  const double dist = std::abs(x - 1.0);
  if (dist < 0.2 && dist > 0.01) {
    const double a = 1.0 / (1.0 - x * x);
    if (a > 0.0) {
      const double alpha = 2.0 * std::acos(x);
      double beta = 2.0 * std::asin(std::sqrt(lambda * lambda / a));
      if (lambda < 0.0) beta = -beta;
      return a * std::sqrt(a) *
             ((alpha - std::sin(alpha)) - (beta - std::sin(beta)) + 2.0 * kPi * m) / 2.0;
    }
    const double alpha = 2.0 * std::acosh(x);
    double beta = 2.0 * std::asinh(std::sqrt(-lambda * lambda / a));
    if (lambda < 0.0) beta = -beta;
    return -a * std::sqrt(-a) * ((beta - std::sinh(beta)) - (alpha - std::sinh(alpha))) / 2.0;
  }
  const double k = lambda * lambda;
  const double e = x * x - 1.0;
  const double rho = std::abs(e);
  const double z = std::sqrt(1.0 + k * e);
  if (dist < 0.01) {
    const double eta = z - lambda * x;
    const double s1 = 0.5 * (1.0 - lambda - x * eta);
    const double q = 4.0 / 3.0 * hypergeometric(s1);
    return (eta * eta * eta * q + 4.0 * lambda * eta) / 2.0 + m * kPi / std::pow(rho, 1.5);
  }
  const double y = std::sqrt(rho);
  const double g = x * z - lambda * e;
  double d;
  if (e < 0.0) {
    d = m * kPi + std::acos(std::clamp(g, -1.0, 1.0));
  } else {
    const double f = y * (z - lambda * x);
    d = std::log(f + g);
  }
  return (x - lambda * z - d / y) / e;
}

/// dT/dx, d2T/dx2, d3T/dx3 (eq. 22).
void tof_derivatives(double x, double t, double lambda, double& d1, double& d2, double& d3) {
  const double l2 = lambda * lambda;
  const double l3 = l2 * lambda;
  double umx2 = 1.0 - x * x;
  if (umx2 == 0.0) umx2 = 1e-300;
  const double y = std::sqrt(1.0 - l2 * umx2);
  const double y2 = y * y;
  const double y3 = y2 * y;
  d1 = (3.0 * t * x - 2.0 + 2.0 * l3 * x / y) / umx2;
  d2 = (3.0 * t + 5.0 * x * d1 + 2.0 * (1.0 - l2) * l3 / y3) / umx2;
  d3 = (7.0 * x * d2 + 8.0 * d1 - 6.0 * (1.0 - l2) * l2 * l3 * x / y3 / y2) / umx2;
}

/// Householder iteration (order 4) on T(x) = t for M revolutions, from x0.
double householder(double x0, int m, const Geometry& g, const char* who) {
  double x = x0;
  double step = 0.0;
  for (int it = 0; it < 40; ++it) {
    const double tof = x_to_tof(x, m, g.lambda);
    double d1, d2, d3;
    tof_derivatives(x, tof, g.lambda, d1, d2, d3);
    const double delta = tof - g.t;
    if (delta == 0.0) return x;
    const double d1sq = d1 * d1;
    const double next = x - delta * (d1sq - delta * d2 / 2.0) /
                                (d1 * (d1sq - delta * d2) + d3 * delta * delta / 6.0);
    if (!std::isfinite(next)) break;
    step = next - x;
    x = next;
    if (std::abs(step) <= 1e-14 * std::max(1.0, std::abs(x))) return x;
  }
  if (std::abs(step) <= 1e-10 * std::max(1.0, std::abs(x))) return x;  // round-off stall
  throw NumericalError(fmt::format(
      "{}: Householder iteration on the time of flight did not converge (M = {}, lambda = {}, "
      "T = {}, last x = {}, last step {})",
      who, m, g.lambda, g.t, x, step));
}

/// Minimum non-dimensional time of flight of the M-revolution family (Halley iterations on
/// dT/dx = 0 from x = 0, as in Izzo's section 3); returns also the x of the minimum.
double minimum_tof(int m, double lambda, double& x_min) {
  double x = 0.0;
  double t_min = x_to_tof(0.0, m, lambda);
  for (int it = 0; it < 30; ++it) {
    double d1, d2, d3;
    tof_derivatives(x, t_min, lambda, d1, d2, d3);
    if (d1 == 0.0) break;
    const double next = x - d1 * d2 / (d2 * d2 - d1 * d3 / 2.0);
    const double step = std::abs(next - x);
    x = next;
    t_min = x_to_tof(x, m, lambda);
    if (step < 1e-13) break;
  }
  x_min = x;
  return t_min;
}

LambertSolution velocities(double x, int m, bool low, const Geometry& g) {
  const double l = g.lambda;
  const double y = std::sqrt(1.0 - l * l + l * l * x * x);
  const double vr1 = g.gamma * ((l * y - x) - g.rho * (l * y + x)) / g.r1n;
  const double vr2 = -g.gamma * ((l * y - x) + g.rho * (l * y + x)) / g.r2n;
  const double vt = g.gamma * g.sigma * (y + l * x);
  LambertSolution sol;
  sol.v1 = vr1 * g.ir1 + (vt / g.r1n) * g.it1;
  sol.v2 = vr2 * g.ir2 + (vt / g.r2n) * g.it2;
  sol.revolutions = m;
  sol.low_path = low;
  return sol;
}

/// Initial guess for M = 0 (eq. 30).
double guess_single(const Geometry& g) {
  const double l = g.lambda;
  const double t00 = std::acos(l) + l * std::sqrt(1.0 - l * l);
  const double t1 = 2.0 / 3.0 * (1.0 - l * l * l);
  if (g.t >= t00) return std::pow(t00 / g.t, 2.0 / 3.0) - 1.0;
  if (g.t < t1) return 2.5 * t1 / g.t * (t1 - g.t) / (1.0 - std::pow(l, 5)) + 1.0;
  return std::pow(g.t / t00, std::log(2.0) / std::log(t1 / t00)) - 1.0;
}

/// Root of T(x) = t on [lo, hi] where T(x) - t changes sign: Newton steps kept inside the
/// shrinking bracket, bisection otherwise (fallback when the eq. 31 guesses of the two
/// multi-revolution roots converge to the same root, which happens close to T_min).
double bracketed_root(double lo, double hi, int m, const Geometry& g, const char* who) {
  double f_lo = x_to_tof(lo, m, g.lambda) - g.t;
  double x = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const double tof = x_to_tof(x, m, g.lambda);
    const double f = tof - g.t;
    if (f == 0.0) return x;
    if ((f < 0.0) == (f_lo < 0.0)) {
      lo = x;
      f_lo = f;
    } else {
      hi = x;
    }
    double d1, d2, d3;
    tof_derivatives(x, tof, g.lambda, d1, d2, d3);
    double next = x - f / d1;
    if (!(next > std::min(lo, hi) && next < std::max(lo, hi)) || !std::isfinite(next)) {
      next = 0.5 * (lo + hi);
    }
    const double step = next - x;
    x = next;
    if (std::abs(step) <= 1e-15 * std::max(1.0, std::abs(x)) ||
        std::abs(hi - lo) <= 1e-15 * std::max(1.0, std::abs(x))) {
      return x;
    }
  }
  throw NumericalError(fmt::format(
      "{}: bracketed time-of-flight iteration did not converge (M = {}, lambda = {}, T = {})", who,
      m, g.lambda, g.t));
}

/// The two M-revolution roots (eq. 31 initial guesses), left then right.
void solve_pair(int m, const Geometry& g, double& x_left, double& x_right, const char* who) {
  const double tl = std::pow((m * kPi + kPi) / (8.0 * g.t), 2.0 / 3.0);
  const double tr = std::pow((8.0 * g.t) / (m * kPi), 2.0 / 3.0);
  bool ok = true;
  try {
    x_left = householder((tl - 1.0) / (tl + 1.0), m, g, who);
    x_right = householder((tr - 1.0) / (tr + 1.0), m, g, who);
    ok = x_right - x_left > 1e-9 && x_left > -1.0 && x_right < 1.0;
  } catch (const NumericalError&) {
    ok = false;
  }
  if (!ok) {
    // Separate the branches at the minimum of T(x): T decreases on (-1, x_min) and increases
    // on (x_min, 1), tending to infinity at both ends.
    double x_min;
    minimum_tof(m, g.lambda, x_min);
    const double edge = 1.0 - 1e-12;
    x_left = bracketed_root(-edge, x_min, m, g, who);
    x_right = bracketed_root(x_min, edge, m, g, who);
  }
}

/// Whether the M-revolution family reaches T = g.t; t_min_out gets its minimum time.
bool family_exists(int m, const Geometry& g, double& t_min_out) {
  const double t_x0 = x_to_tof(0.0, m, g.lambda);
  if (g.t >= t_x0) {
    t_min_out = t_x0;  // an upper bound of the minimum, enough to decide
    return true;
  }
  double x_min;
  t_min_out = minimum_tof(m, g.lambda, x_min);
  return g.t >= t_min_out;
}

}  // namespace

std::vector<LambertSolution> solve_lambert(const Vec3& r1, const Vec3& r2, double tof, double gm,
                                           bool prograde, int max_revolutions) {
  constexpr const char* kWho = "solve_lambert";
  if (max_revolutions < 0) {
    throw InputError(
        fmt::format("{}: max_revolutions must be >= 0, got {}", kWho, max_revolutions));
  }
  const Geometry g = make_geometry(r1, r2, tof, gm, prograde, kWho);
  int n_max = std::min(max_revolutions, static_cast<int>(std::floor(g.t / kPi)));
  double t_min;
  while (n_max > 0 && !family_exists(n_max, g, t_min)) --n_max;
  std::vector<LambertSolution> out;
  out.reserve(1 + 2 * static_cast<std::size_t>(n_max));
  out.push_back(velocities(householder(guess_single(g), 0, g, kWho), 0, true, g));
  for (int m = 1; m <= n_max; ++m) {
    double xl, xr;
    solve_pair(m, g, xl, xr, kWho);
    const bool left_low = std::abs(xl) <= std::abs(xr);
    out.push_back(velocities(xl, m, left_low, g));
    out.push_back(velocities(xr, m, !left_low, g));
  }
  return out;
}

LambertSolution solve_lambert_single(const Vec3& r1, const Vec3& r2, double tof, double gm,
                                     bool prograde, int revolutions, bool low_path) {
  constexpr const char* kWho = "solve_lambert_single";
  if (revolutions < 0) {
    throw InputError(fmt::format("{}: revolutions must be >= 0, got {}", kWho, revolutions));
  }
  const Geometry g = make_geometry(r1, r2, tof, gm, prograde, kWho);
  if (revolutions == 0) {
    return velocities(householder(guess_single(g), 0, g, kWho), 0, true, g);
  }
  double t_min;
  if (!family_exists(revolutions, g, t_min)) {
    const double scale = tof / g.t;
    throw InputError(fmt::format(
        "{}: no {}-revolution arc exists for tof = {} s; the family's minimum time of flight "
        "is {} s",
        kWho, revolutions, tof, t_min * scale));
  }
  double xl, xr;
  solve_pair(revolutions, g, xl, xr, kWho);
  const bool left_low = std::abs(xl) <= std::abs(xr);
  const double x = (low_path == left_low) ? xl : xr;
  return velocities(x, revolutions, low_path, g);
}

}  // namespace targetkit::propagation
