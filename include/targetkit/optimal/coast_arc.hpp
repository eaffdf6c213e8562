#pragma once
/// @file Closed-form coast arc of OPBURN (NASA TN D-7882 eqs 20-22) for the augmented state
/// z = [R; V; P; Pdot; m]: the state by the universal-variable Kepler solution (eq 21), the
/// primer costate by the state transition matrix, lambda(tau) = Phi lambda(0) (eq 22), and the
/// exact partial derivatives of both with respect to z(0) and tau, including the second-order
/// dependence of Phi lambda on the state (needed for the Newton matrix df/dalpha).
#include "targetkit/core/types.hpp"
#include "targetkit/optimal/linear_gravity_arc.hpp"

namespace targetkit::optimal {

/// End point of a coast arc and its partials.
struct CoastArcResult {
  ArcState z;           ///< z at tau (m unchanged)
  MatN<13, 13> dz_dz0;  ///< d z(tau) / d z(0)
  ArcState dz_dtau;     ///< d z(tau) / d tau
};

/// Kepler coast of duration tau (any sign) of state and primer costate.
/// Universal variables (Battin 1987 sec 4.5; Curtis 2014 algorithm 3.4): Kepler's equation
/// sqrt(mu) dt = sigma0 chi^2 C(a chi^2) + (1 - a r0) chi^3 S(a chi^2) + r0 chi solved by Newton
/// on the value, then refined twice in forward-mode derivative arithmetic (jet.hpp) so the
/// implicit dependence of chi carries into the partials.
/// @param mu gravitational parameter (units consistent with z), > 0
/// @param with_partials false: only z is computed (dz_dz0, dz_dtau zero)
/// @throws InputError if mu <= 0, |R0| = 0 or an input is not finite
/// @throws NumericalError if Kepler's equation does not converge
CoastArcResult kepler_coast_arc(double mu, const ArcState& z0, double tau,
                                bool with_partials = true);

}  // namespace targetkit::optimal
