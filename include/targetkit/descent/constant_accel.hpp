#pragma once
/// @file Constant thrust acceleration: the one-dimensional bounded search in time of flight of
/// Rea & Bishop section X, bracketed by the bounds of section XI. The constant-acceleration
/// solution is the minimum-time solution for that acceleration (J = a_T tau).
#include <array>

#include "targetkit/descent/problem.hpp"
#include "targetkit/descent/solution.hpp"

namespace targetkit::descent {

/// How solve_constant_acceleration finds the minimum time (docs/methods-descent.md).
enum class ConstantAccelMethod {
  /// Separating-hyperplane (Neustadt / Eaton) iteration from tau_lb upward, Newton on the
  /// primer at its end, the section X search as the fallback; the answer carries a
  /// certificate that no smaller time of flight reaches the target.
  Certified,
  /// The section X search alone (eqs 71-83 over [tau_lb, tau_ub]); the certificate is still
  /// checked and reported, nothing else is tried.
  SectionX,
};

/// Options of the constant-acceleration solver.
struct ConstantAccelOptions {
  ConstantAccelMethod method = ConstantAccelMethod::Certified;
  int grid_points = 16;         ///< section X: samples of the bracket used to isolate sign changes
  int refine_grid_points = 96;  ///< section X: finer pass when the first finds no verified root
  int surface_samples = 32;     ///< samples of Z(t) for the below-surface flag (0: no check)
  double position_tol = 1e-3;   ///< accepted final position miss [m] (plus 1e-9 |R~|)
  double velocity_tol = 1e-5;   ///< accepted final velocity miss [m/s]
  /// Warm start (closed-loop guidance): Newton on the primer from (warm_c_v, warm_c_r,
  /// warm_time_of_flight) first, e.g. the previous call's solution with its time of flight
  /// reduced by the elapsed time (the primer is a function of time-to-go, so it carries
  /// over). Its answer is returned only when the minimum-time certificate holds; otherwise the
  /// cold solve runs.
  bool warm_start = false;
  Vec3 warm_c_v = Vec3::Zero();
  Vec3 warm_c_r = Vec3::Zero();      ///< [1/s]
  double warm_time_of_flight = 0.0;  ///< [s]
};

/// One candidate of the section X resolution at a fixed tau: theta_CV from the quartic (eq 82)
/// resolved through eq 80, theta_CR from eq 72 with the sign that makes rho > 0 (eqs 69, 83),
/// and the remaining condition eq 62 as a dimensionless residual.
struct SectionXCandidate {
  double theta_cv = 0.0;  ///< [rad], Thrust-Plane frame (x along V~)
  double theta_cr = 0.0;  ///< [rad]
  double rho = 0.0;       ///< C_R / C_V [1/s] (eq 60)
  /// eq 62 times sin(theta_CV - theta_CR), divided by rho tau:
  /// ln[(SS + rho tau + Phi)/(1 + Phi)] sin(theta_CV - theta_CR)/(rho tau) - V~ sin(theta_CR)/(a_T
  /// tau)
  double residual = 0.0;
};

/// All candidates at one tau (at most eight: four quartic roots, two cosine signs each when
/// eq 80 cannot tell them apart).
struct SectionXEvaluation {
  std::array<SectionXCandidate, 8> candidates{};
  int count = 0;
  bool degenerate_plane = false;  ///< V~ parallel to R~ at this tau
  /// Coefficients of eq 78 (for tests): D_{S3C0}, D_{S2C1}, D_{S1C2}, D_{S2C0}, D_{S1C1},
  /// D_{S1C0}, and the four that the paper shows vanish: D_{S0C3}, D_{S0C2}, D_{S0C1}, D_{S0C0}.
  std::array<double, 10> d_coeffs{};
  std::array<double, 5> quartic{};  ///< eq 82, coefficient of sin^k theta_CV at index k
};

/// Evaluates the section X reduction at one time of flight tau [s] with thrust acceleration
/// accel [m/s^2] (Rea & Bishop eqs 71, 76, 78, 80, 82, 72, 69, 83, 61, 62). Allocation-free.
SectionXEvaluation evaluate_section_x(const Vec3& r0, const Vec3& v0, const Vec3& rf,
                                      const Vec3& vf, const Vec3& g, double accel, double tau);

/// Solves the constant-thrust-acceleration problem with a_T = problem.accel.max
/// (problem.accel.min is not used). Allocation-free.
///
/// Cases: full final state (section X search in [tau_lb, tau_ub], tau_lb from eqs 84-94 with
/// a_T, tau_ub from eqs 95-108 with both segments at a_T; the smallest tau whose candidate
/// meets the final state is returned); final position free (constant direction, eq 88);
/// everything along gravity (vertical: one-dimensional minimum time, one direction flip).
/// An unreachable target returns status Infeasible with the reason.
/// @throws InputError for invalid inputs (see validate()).
DescentSolution solve_constant_acceleration(const DescentProblem& problem,
                                            const ConstantAccelOptions& options = {});

/// Fills min_z / passes_below_surface by sampling Z(t) at n points (closed form) and the
/// final misses. Used by every solver.
void finish_solution(DescentSolution& s, const DescentProblem& problem, int surface_samples);

}  // namespace targetkit::descent
