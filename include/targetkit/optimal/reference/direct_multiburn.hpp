#pragma once
/// @file Reference optimizer for tests (never flight code): an independent direct-shooting
/// solution of OPBURN's multiburn problem, solved with Ipopt. It shares no primer-vector theory
/// with the OPBURN programs, so it checks their optimum from outside.
///
/// Transcription: n full-thrust burns with the structure and the constants of a
/// MultiburnProblem (thrust, Isp, mass, inverse-square gravity). Variables: the switch times
/// t1 ... t2n+1 (t1 = end of the initial coast, t2n+1 = time at which the final state is
/// reached, both free, so departure and arrival phase on the two orbits are free) and, for each
/// burn, the steering angles in the current local frame (in-plane angle alpha from the
/// horizontal toward the radius, out-of-plane angle beta toward the angular momentum), each a
/// Chebyshev series of degree K in the burn's normalized time. Coasts are closed-form Kepler
/// arcs; burns are integrated by DOP853 with a fixed number of equal steps in normalized time
/// (a map smooth in every variable, so the finite-difference Jacobian carries no step-control
/// noise). Constraints: the final state (6, canonical units) and nonnegative burn and interior
/// coast durations. Objective: total burn time (propellant). Jacobian: fourth-order central
/// differences; Hessian: Ipopt's limited-memory quasi-Newton.
///
/// Switch times can be held fixed, which gives the cost of moving a burn away from the
/// optimum (a profile of the cost along a switch time).
#include <string>
#include <utility>
#include <vector>

#include "targetkit/optimal/multiburn.hpp"

namespace targetkit::optimal::reference {

struct DirectMultiburnOptions {
  int steering_degree = 6;  ///< K: degree of each Chebyshev steering series, >= 0
  int steps_per_burn = 64;  ///< fixed DOP853 steps per burn, >= 4
  double tol = 1e-11;       ///< Ipopt tol (scaled KKT error)
  int max_iter = 1000;      ///< Ipopt iterations
  double fd_step = 1e-3;    ///< finite-difference step, relative to max(1, |x_j|)
  int print_level = 0;      ///< Ipopt print_level (0: silent)
  /// Switch times held fixed: (k, t_k [s]) with 1 <= k <= 2n.
  std::vector<std::pair<int, double>> fixed_switch_times;
};

/// Starting point: switch times t1 ... t2n+1 [s] and each burn's thrust direction at ignition
/// (inertial unit vector); the steering starts constant in the local frame.
struct DirectMultiburnStart {
  std::vector<double> switch_times_s;
  std::vector<Vec3> ignition_directions;
  /// Steering coefficients of a previous solve (alpha then beta for each burn, each K+1);
  /// when of the right size they replace ignition_directions.
  std::vector<double> steering;
};

struct DirectMultiburnResult {
  bool converged = false;
  int ipopt_status = 0;  ///< Ipopt ApplicationReturnStatus
  int iterations = 0;
  std::vector<double> switch_times_s;  ///< t0 = 0, t1 ... t2n+1
  std::vector<double> burn_dv_mps;     ///< c ln(m_start / m_end) per burn
  double total_dv_mps = 0.0;
  double propellant_kg = 0.0;
  double final_position_error_m = 0.0;    ///< |R(t2n+1) - R_f|
  double final_velocity_error_mps = 0.0;  ///< |V(t2n+1) - V_f|
  std::vector<double> steering;           ///< coefficients (see DirectMultiburnStart)
  std::string message;                    ///< last evaluation failure (a propagation error), if any
};

/// A start from an OPBURN solution: its switch times and ignition directions.
DirectMultiburnStart start_from(const MultiburnResult& solution);

/// Solves the direct problem. @throws InputError for invalid options or an inconsistent start
/// (wrong number of switch times or directions, a fixed index out of range).
DirectMultiburnResult solve_direct(const MultiburnProblem& problem,
                                   const DirectMultiburnStart& start,
                                   const DirectMultiburnOptions& options = {});

/// Holds switch time k (1 <= k <= 2n) fixed and walks it from the start's value to target_s in
/// steps of at most max_step_s, each solve started from the last with the next switch time
/// moved by the same step (the burn keeps its length). This follows the cost along a nearly
/// free direction, where one long jump starts too far from feasibility. Other fixed times in
/// options stay fixed. Returns the solve at target_s, or the first that did not converge.
/// @throws InputError as solve_direct, or for max_step_s <= 0.
DirectMultiburnResult walk_switch_time(const MultiburnProblem& problem, DirectMultiburnStart start,
                                       int k, double target_s, double max_step_s,
                                       const DirectMultiburnOptions& options = {});

/// Final-state residual (canonical units: length |R0|, time sqrt(|R0|^3/mu)) of the
/// transcription at a variable vector x = (t1 ... t2n+1 canonical, steering coefficients).
/// Exposed for tests.
Vec6 direct_final_residual(const MultiburnProblem& problem, const DirectMultiburnOptions& options,
                           const std::vector<double>& x);

}  // namespace targetkit::optimal::reference
