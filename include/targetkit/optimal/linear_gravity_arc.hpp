#pragma once
/// @file Closed-form full-thrust arc in the linear gravity field G = -omega^2 R of OPBURN's
/// omega program (McAdoo, Jezewski & Dawkins, NASA TN D-7882, eqs 23-29), with the primer
/// costate and the exact partial derivatives of the end point.
///
/// Along the arc (tau measured from its start, thrust direction L = P/|P|, OPBURN eq 13):
///   P(t) = P0 cos wt + Pdot0 sin(wt)/w,  Pdot(t) = -w P0 sin wt + Pdot0 cos wt    (eq 26)
///   m(t) = m0 - (T/c) t
///   w1 = int_0^tau P/(m p) cos wt dt,  w2 = int_0^tau P/(m p) sin wt dt             (eq 29)
///   R(tau) = R0 cos w tau + V0 sin(w tau)/w + (T/w) (sin(w tau) w1 - cos(w tau) w2)  (eq 25, 28)
///   V(tau) = -w R0 sin w tau + V0 cos w tau + T (cos(w tau) w1 + sin(w tau) w2)
/// The integrals w are evaluated by composite Gauss-Legendre quadrature; their partials are
/// the quadratures of the differentiated integrands (differentiation under the integral).
/// The printed eq 28 lacks the factor w on the second row; the form above is the variation-of-
/// constants solution of Rddot + w^2 R = (T/m) L, derived in docs/methods-opburn.md.
#include "targetkit/core/types.hpp"

namespace targetkit::optimal {

/// Augmented arc state z = [R (3); V (3); P (3); Pdot (3); m (1)], any consistent units
/// (SI: m, m/s, -, 1/s, kg), inertial axes centered on the attracting body.
using ArcState = VecN<13>;

/// End point of a closed-form omega thrust arc and its partial derivatives.
struct LinearGravityArcResult {
  ArcState z;           ///< z at tau
  Vec6 w;               ///< thrust integrals [w1; w2] of eq 29 [s/kg]
  MatN<13, 13> dz_dz0;  ///< d z(tau) / d z(0) at fixed omega and tau
  ArcState dz_dtau;     ///< d z(tau) / d tau (the equations of motion at tau)
  ArcState dz_domega;   ///< d z(tau) / d omega at fixed z(0), tau
};

/// Options of the quadrature of eq 29.
struct LinearGravityArcOptions {
  int nodes_per_panel = 8;    ///< Gauss-Legendre nodes per panel, 2..16
  double panel_angle = 0.25;  ///< largest omega*tau per panel [rad], > 0
  bool with_partials = true;  ///< compute dz_dz0 and dz_domega (dz_dtau is always filled)
};

/// Closed-form full-thrust arc of duration tau in G = -omega^2 R (OPBURN eqs 23-29).
/// @param omega Schuler frequency [rad/s] (OPBURN eq 24: sqrt(mu/|R|^3) at the arc start), > 0
/// @param thrust thrust magnitude T [N], >= 0
/// @param exhaust_velocity effective exhaust velocity c = Isp g0 [m/s], > 0
/// @param z0 augmented state at the arc start (m0 > 0, |P0| > 0)
/// @param tau arc duration [s], any sign (negative runs the burn backwards)
/// @throws InputError if omega, exhaust_velocity or m0 is not positive and finite, thrust is
///         negative, tau or z0 not finite, |P0| = 0, the mass reaches zero on the arc, or the
///         quadrature options are out of range
LinearGravityArcResult linear_gravity_arc(double omega, double thrust, double exhaust_velocity,
                                          const ArcState& z0, double tau,
                                          const LinearGravityArcOptions& options = {});

/// omega = sqrt(mu/|R0|^3) (OPBURN eq 24) and its gradient with respect to R0.
/// @throws InputError unless mu > 0 and |R0| > 0.
double schuler_frequency(double mu, const Vec3& r0, Vec3* domega_dr0 = nullptr);

}  // namespace targetkit::optimal
