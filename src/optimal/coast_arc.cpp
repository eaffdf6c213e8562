#include "targetkit/optimal/coast_arc.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/optimal/jet.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace targetkit::optimal {
namespace {

template <class S>
using A3 = std::array<S, 3>;

template <class S>
S dot(const A3<S>& a, const A3<S>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// Stumpff functions C(z) = c2, S(z) = c3 (Battin eq 4.81), series for |z| <= 1.
template <class S>
void stumpff(const S& z, S& c2, S& c3) {
  using std::cos;
  using std::cosh;
  using std::sin;
  using std::sinh;
  using std::sqrt;
  const double zv = value_of(z);
  if (zv > 1.0) {
    const S s = sqrt(z);
    c2 = (1.0 - cos(s)) / z;
    c3 = (s - sin(s)) / (z * s);
  } else if (zv < -1.0) {
    const S s = sqrt(-z);
    c2 = (cosh(s) - 1.0) / (-z);
    c3 = (sinh(s) - s) / ((-z) * s);
  } else {
    // c2 = sum (-z)^k/(2k+2)!, c3 = sum (-z)^k/(2k+3)!, k = 0..11 (error < 1e-24)
    S term2(1.0 / 2.0), term3(1.0 / 6.0);
    c2 = term2;
    c3 = term3;
    for (int k = 1; k <= 11; ++k) {
      term2 = term2 * (-z) / ((2.0 * k + 1.0) * (2.0 * k + 2.0));
      term3 = term3 * (-z) / ((2.0 * k + 2.0) * (2.0 * k + 3.0));
      c2 = c2 + term2;
      c3 = c3 + term3;
    }
  }
}

// Kepler residual F(chi) and F'(chi) = r.
template <class S>
void kepler_residual(double sqrt_mu, const S& r0, const S& sig0, const S& alpha, const S& dt,
                     const S& chi, S& F, S& dF) {
  const S z = alpha * chi * chi;
  S c2, c3;
  stumpff(z, c2, c3);
  const S chi2 = chi * chi;
  F = sig0 * chi2 * c2 + (1.0 - alpha * r0) * chi2 * chi * c3 + r0 * chi - sqrt_mu * dt;
  dF = sig0 * chi * (1.0 - z * c3) + (1.0 - alpha * r0) * chi2 * c2 + r0;
}

// The root of Kepler's equation on the value: the propagation module's bracketed solver (whole
// elliptic periods removed first), which a plain Newton iteration here could not match on
// eccentric many-revolution coasts (it cycled near apoapsis).
double solve_chi(double mu, double r0, double sig0, double alpha, double dt) {
  return propagation::universal_anomaly(mu, r0, sig0, alpha, dt);
}

// Kepler flow x(dt) of x0 = (r0, v0), on scalar type S.
template <class S>
void kepler_flow(double mu, const A3<S>& r0v, const A3<S>& v0v, const S& dt, A3<S>& r, A3<S>& v) {
  using std::sqrt;
  const double sqrt_mu = std::sqrt(mu);
  const S r0 = sqrt(dot(r0v, r0v));
  const S sig0 = dot(r0v, v0v) / sqrt_mu;
  const S alpha = 2.0 / r0 - dot(v0v, v0v) / mu;
  S chi(solve_chi(mu, value_of(r0), value_of(sig0), value_of(alpha), value_of(dt)));
  // Newton refinement in S arithmetic: each step adds one order of derivative accuracy.
  for (int it = 0; it < 3; ++it) {
    S F, dF;
    kepler_residual(sqrt_mu, r0, sig0, alpha, dt, chi, F, dF);
    chi = chi - F / dF;
  }
  const S z = alpha * chi * chi;
  S c2, c3;
  stumpff(z, c2, c3);
  const S chi2 = chi * chi;
  const S f = 1.0 - chi2 * c2 / r0;
  const S g = dt - chi2 * chi * c3 / sqrt_mu;
  for (int i = 0; i < 3; ++i) r[i] = f * r0v[i] + g * v0v[i];
  const S rn = sqrt(dot(r, r));
  const S fdot = sqrt_mu / (rn * r0) * chi * (z * c3 - 1.0);
  const S gdot = 1.0 - chi2 * c2 / rn;
  for (int i = 0; i < 3; ++i) v[i] = fdot * r0v[i] + gdot * v0v[i];
}

void check_inputs(double mu, const ArcState& z0, double tau) {
  if (!(mu > 0.0) || !std::isfinite(mu)) {
    throw InputError(fmt::format("kepler_coast_arc: mu must be > 0 and finite, got {}", mu));
  }
  if (!std::isfinite(tau)) {
    throw InputError(fmt::format("kepler_coast_arc: tau must be finite, got {}", tau));
  }
  if (!z0.allFinite()) throw InputError("kepler_coast_arc: z0 must be finite in every component");
  if (!(z0.head<3>().norm() > 0.0)) {
    throw InputError("kepler_coast_arc: |R0| must be > 0, got 0");
  }
}

}  // namespace

CoastArcResult kepler_coast_arc(double mu, const ArcState& z0, double tau, bool with_partials) {
  check_inputs(mu, z0, tau);
  CoastArcResult out;
  out.z[12] = z0[12];
  if (!with_partials) {
    using D = Jet<double, 1>;
    A3<D> r0, v0, r, v;
    for (int i = 0; i < 3; ++i) {
      r0[i].v = z0[i];
      r0[i].d[0] = z0[6 + i];
      v0[i].v = z0[3 + i];
      v0[i].d[0] = z0[9 + i];
    }
    kepler_flow<D>(mu, r0, v0, D(tau), r, v);
    for (int i = 0; i < 3; ++i) {
      out.z[i] = r[i].v;
      out.z[3 + i] = v[i].v;
      out.z[6 + i] = r[i].d[0];
      out.z[9 + i] = v[i].d[0];
    }
    out.dz_dz0.setZero();
    out.dz_dtau.setZero();
    return out;
  }
  using J = Jet<double, 13>;
  using D = Jet<J, 1>;
  A3<D> r0, v0, r, v;
  for (int i = 0; i < 3; ++i) {
    r0[i].v = J::variable(z0[i], i);
    r0[i].d[0] = J::variable(z0[6 + i], 6 + i);
    v0[i].v = J::variable(z0[3 + i], 3 + i);
    v0[i].d[0] = J::variable(z0[9 + i], 9 + i);
  }
  const D dt = D::constant(J::variable(tau, 12));
  kepler_flow<D>(mu, r0, v0, dt, r, v);
  out.dz_dz0.setZero();
  out.dz_dz0(12, 12) = 1.0;
  out.dz_dtau.setZero();
  auto put = [&](int row, const J& x) {
    out.z[row] = x.v;
    for (int k = 0; k < 12; ++k) out.dz_dz0(row, k) = x.d[k];
    out.dz_dtau[row] = x.d[12];
  };
  for (int i = 0; i < 3; ++i) {
    put(i, r[i].v);
    put(3 + i, v[i].v);
    put(6 + i, r[i].d[0]);
    put(9 + i, v[i].d[0]);
  }
  return out;
}

}  // namespace targetkit::optimal
