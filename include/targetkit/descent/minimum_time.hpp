#pragma once
/// @file Certified minimum time for the constant-thrust-acceleration problem (Rea & Bishop
/// section X): a separating-hyperplane (support function) test that proves a time of flight
/// unreachable, the convex reachability margin whose iteration (Neustadt / Eaton) reaches the
/// first reachable time from below, and Newton's method on the primer unknowns (C_V, C_R, tau)
/// with the eq 6 switches.
///
/// With |a_T| <= a the set of (V~, R~) reachable in time tau (eq 26) is the convex set
/// A(tau) = { a int_0^tau (u(s), s u(s)) ds : |u| <= 1 } (s = time-to-go), whose support
/// function in a direction (lambda_V, lambda_R) is a int_0^tau |lambda_V + lambda_R s| ds. If
/// phi(tau) = lambda_V.V~(tau) + lambda_R.R~(tau) - a int_0^tau |lambda_V + lambda_R s| ds > 0
/// the target is not reachable at tau even with |a_T| <= a. At the first reachable time the
/// boundary point is reached by |a_T| = a with u = -(C_V + C_R s)/|.| (eq 15), so the relaxed
/// and the constant-magnitude problems have the same minimum time. All functions here are
/// allocation-free. Frame and units as in problem.hpp.
#include "targetkit/core/types.hpp"
#include "targetkit/descent/problem.hpp"

namespace targetkit::descent {

/// phi(tau) and dphi/dtau for one direction (lambda_V, lambda_R) [-, 1/s].
struct Separation {
  double phi = 0.0;    ///< [m/s]
  double dphi = 0.0;   ///< [m/s^2]
  double scale = 0.0;  ///< sum of the magnitudes of the terms of phi (rounding scale) [m/s]
};
/// @param u_ref  optional unit reference direction (zero: none). With u_ref the same phi is
///        evaluated as lambda.(V~ - a tau u, R~ - a tau^2 u / 2) - a int (|w| - w.u) ds, which
///        keeps its digits when the target is close to the end of the constant-direction arc
///        along u (the lower-bound arc of eqs 84-94).
Separation separation(const DescentProblem& problem, double accel, const Vec3& lambda_v,
                      const Vec3& lambda_r, double tau, const Vec3& u_ref = Vec3::Zero());

/// Where certify_unreachable walks: from t0 toward t_end [s] in at most max_steps steps.
struct UnreachableWalk {
  double t0 = 0.0;
  double t_end = 0.0;
  int max_steps = 0;
};

/// Walks from t0 toward t_end with steps that keep the quadratic lower bound
/// phi + phi' d - M d^2 / 2 positive, M = |lambda_R| (|g| + a) >= |phi''|, so phi > 0 (the
/// target unreachable) is proven on [t0, returned value). Stops where phi <= 1e-12 x its
/// rounding scale (the first zero of phi, to that accuracy), at t_end, or after max_steps.
/// @param steps  number of phi evaluations made (out)
double certify_unreachable(const DescentProblem& problem, double accel, const Vec3& lambda_v,
                           const Vec3& lambda_r, const UnreachableWalk& walk, int* steps = nullptr,
                           const Vec3& u_ref = Vec3::Zero());

/// Reachability margin at tau: with x = lambda_V, y = tau lambda_R and the normalized
/// f(x, y) = int_0^1 |x + y w| dw - x.V~/(a tau) - y.R~/(a tau^2), the strongly convex
/// h = f + |(x, y)|^2 / 2 is minimized by Newton's method (analytic gradient from the closed-form
/// integrals, Gauss-Legendre Hessian, Armijo steps). Its minimizer is m (x, y)^ with
/// m = max(0, -min over unit (x, y) of f): m > 0 means unreachable at tau, and (x, y)^ is the
/// best separating direction there. `keep` (1 or 0 per component of (lambda_V, lambda_R))
/// restricts the directions, e.g. to the constrained final components of eq 6.
struct ReachabilityMargin {
  double margin = 0.0;  ///< m [-]
  Vec3 lambda_v = Vec3::Zero();
  Vec3 lambda_r = Vec3::Zero();  ///< [1/s]
  int iterations = 0;
  bool converged = false;
};
ReachabilityMargin reachability_margin(const DescentProblem& problem, double accel, double tau,
                                       const Vec3& start_v, const Vec3& start_r,
                                       const Vec3& u_ref = Vec3::Zero(), int max_iterations = 10,
                                       const Vec6& keep = Vec6::Ones());

/// Final position and velocity of the bilinear-tangent arc (eq 15, |a_T| = accel, one phase)
/// and their partial derivatives with respect to C_V, C_R and tau.
struct FinalStateJacobian {
  Vec3 position = Vec3::Zero();  ///< closed form (eq 26 with the integrals of eq 27)
  Vec3 velocity = Vec3::Zero();
  Mat3 dr_dcv = Mat3::Zero(), dr_dcr = Mat3::Zero(), dv_dcv = Mat3::Zero(), dv_dcr = Mat3::Zero();
  Vec3 dr_dtau = Vec3::Zero(), dv_dtau = Vec3::Zero();
};
/// Partials: d/dC_V int s^k u ds = -int s^k (I - w^ w^T)/|w| ds, w = C_V + C_R s (and s^(k+1)
/// for C_R), by 2 x 12-point Gauss-Legendre split at the minimum of |w|; d/dtau exactly.
FinalStateJacobian final_state_jacobian(const DescentProblem& problem, double accel,
                                        const Vec3& c_v, const Vec3& c_r, double tau);

/// Newton's method on (C_V, C_R, tau): final position / velocity components that sigma
/// constrains, C_R,i = 0 for a free position component and C_V,i = 0 for a free velocity
/// component (the transversality conditions of eq 6 with lambda_r constant), and
/// |C_V|^2 + tau_0^2 |C_R|^2 = 1. Damped (Armijo) steps, at most max_iterations.
struct PrimerNewtonResult {
  bool converged = false;
  Vec3 c_v = Vec3::Zero();
  Vec3 c_r = Vec3::Zero();
  double tau = 0.0;
  int iterations = 0;
};
PrimerNewtonResult primer_newton(const DescentProblem& problem, double accel, const Vec3& c_v,
                                 const Vec3& c_r, double tau, int max_iterations = 30);

}  // namespace targetkit::descent
