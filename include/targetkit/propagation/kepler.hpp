#pragma once
/// @file Closed-form two-body (Kepler) propagation in universal variables, its state transition
/// matrix, and the transport of the costate of a coast arc.
///
/// Method (derivation in docs/methods-closed-forms.md): universal anomaly chi with the Stumpff
/// functions c_k(psi), psi = alpha chi^2, alpha = 2/r0 - v0^2/gm (Battin 1987, ch. 4; Vallado
/// 2013, algorithm 8). Kepler's equation in universal form
///   sqrt(gm) dt = r0 U1 + sigma0 U2 + U3,   U_k = chi^k c_k(psi),  sigma0 = r0.v0/sqrt(gm),
/// is solved by a bracketed Laguerre-Conway iteration; the state follows from the Lagrange
/// coefficients f, g, fdot, gdot. The STM is the exact Jacobian of that closed form (chain rule
/// through f, g and the implicit dependence of chi on the initial state).
/// Works for elliptic, parabolic and hyperbolic conics and for dt of either sign.
/// No heap allocation.
#include "targetkit/core/types.hpp"

namespace targetkit::propagation {

/// State and state transition matrix Phi(t0 + dt, t0) = d x(t0 + dt) / d x(t0).
struct KeplerStmResult {
  Vec6 x;    ///< [r; v] at t0 + dt [m, m/s], same inertial frame and center as x0
  Mat6 stm;  ///< 6x6 Jacobian of x with respect to x0 (SI)
};

/// Two-body propagation by universal variables.
/// @param gm gravitational parameter of the central body [m^3/s^2], > 0
/// @param x0 initial state [r; v] [m, m/s] in any inertial frame centered on the body
/// @param dt time of flight [s], any sign (negative propagates backwards)
/// @return state at t0 + dt in the frame of x0
/// @throws InputError if gm <= 0 or not finite, x0 or dt not finite, or |r0| = 0
/// @throws NumericalError if Kepler's equation does not converge or overflows (extreme
///         hyperbolic time of flight)
Vec6 kepler_propagate(double gm, const Vec6& x0, double dt);

/// The root chi [sqrt(length)] of the universal Kepler equation
/// r0 U1(chi) + sigma0 U2(chi) + U3(chi) = sqrt(gm) dt (alpha = 1/a = 2/r0 - v0^2/gm,
/// sigma0 = r0.v0 / sqrt(gm)), including whole revolutions: kepler_propagate's solver (whole
/// elliptic periods removed, then a bracketed Laguerre-Conway iteration), for callers that
/// carry the equation in other forms (OPBURN's coast arcs).
/// @throws InputError for gm or r0 <= 0 or a non-finite input; NumericalError as
///         kepler_propagate
double universal_anomaly(double gm, double r0, double sigma0, double alpha, double dt);

/// As kepler_propagate, plus the analytic state transition matrix.
/// Phi is symplectic: Phi^T J Phi = J with J = [0 I; -I 0].
/// @throws as kepler_propagate
KeplerStmResult kepler_propagate_with_stm(double gm, const Vec6& x0, double dt);

/// Smallest distance from the centre reached on the two-body arc from x0 over dt (either sign:
/// the arc between t0 + dt and t0), in closed form: the smaller end radius, or the periapsis
/// radius h^2 / (gm (1 + e)) when a periapsis passage falls inside the arc (elliptic: the time
/// to the next periapsis from the mean anomaly, Kepler's equation; hyperbolic and parabolic:
/// the radius has one minimum, passed when the radial velocity changes sign on the arc).
/// @return [m]
/// @throws as kepler_propagate
double kepler_min_radius(double gm, const Vec6& x0, double dt);

/// The 6x6 symplectic unit J = [0 I; -I 0].
Mat6 symplectic_unit();

/// Inverse of a symplectic matrix without factorization: Phi^{-1} = -J Phi^T J.
/// Exact only for symplectic Phi (a ballistic STM in Cartesian position/velocity).
Mat6 symplectic_inverse(const Mat6& phi);

/// Primer-vector costate of a coast arc, lambda = [P; Pdot], transported by the STM:
///   lambda(t0 + dt) = Phi(t0 + dt, t0) lambda(t0)        (OPBURN, NASA TN D-7882, eq. 22)
/// The primer P (adjoint of velocity) obeys Pddot = G(r) P, the same variational equation as a
/// state deviation, so the state STM carries it (see docs/methods-closed-forms.md).
/// @param gm, x0, dt as kepler_propagate (x0 is the reference state at the start of the coast)
/// @param primer0 [P; Pdot] at t0 (P dimensionless, Pdot [1/s])
/// @throws as kepler_propagate
Vec6 kepler_primer_propagate(double gm, const Vec6& x0, const Vec6& primer0, double dt);

/// Adjoint (Lagrange-multiplier) costate nu = [nu_r; nu_v] of the state [r; v] along a coast,
/// nu_dot = -A^T nu, transported by nu(t0 + dt) = Phi^{-T} nu(t0) = -J Phi J nu(t0)
/// (symplectic inverse, no factorization). Related to the primer form by [P; Pdot] = J nu,
/// i.e. P = nu_v, Pdot = -nu_r (OPBURN eq. 17: Pdot = -Q with Q = nu_r).
/// @throws as kepler_propagate
Vec6 kepler_adjoint_propagate(double gm, const Vec6& x0, const Vec6& adjoint0, double dt);

}  // namespace targetkit::propagation
