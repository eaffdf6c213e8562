#pragma once
/// @file The result of a powered-descent solve as the powered_descent kind reports it: status,
/// message, the flat trajectory, the final-state constraints and the one maneuver; and the
/// maneuver record the landing kinds share. Values only: io renders them.
#include "targetkit/core/result.hpp"
#include "targetkit/descent/problem.hpp"
#include "targetkit/descent/solution.hpp"

namespace targetkit::descent {

/// What descent_maneuver records, named at the call.
struct DescentManeuverFigures {
  double time_of_flight_s = 0.0;
  double performance_index_mps = 0.0;
  double propellant_kg = 0.0;
};

/// The powered descent as one maneuver: from the start for the time of flight [s], delta-V =
/// the performance index [m/s] (the integral of the thrust acceleration, Rea & Bishop eq 2). A
/// steered burn has no single direction: dv_vector is zero in frame "none".
ManeuverRecord descent_maneuver(const DescentManeuverFigures& figures);

/// The powered_descent kind's solve: the constant-acceleration solution and what it reports.
struct PoweredDescentReport {
  DescentSolution solution;  ///< solve_constant_acceleration's
  /// Infeasible (message: the reason) or converged: iterations = function evaluations + dual
  /// iterations, `samples` flat samples (flat_samples), the constraints final_position_miss_m
  /// <= 1e-3, final_velocity_miss_mps <= 1e-5 and minimum_z_m >= the surface, one maneuver.
  SolveResult result;
  DescentSample final_state;  ///< at the time of flight (closed form); zero when infeasible
};

/// Solves `problem` at constant thrust acceleration (solve_constant_acceleration, accel.max)
/// and reports it. @throws InputError for an invalid problem or samples < 2.
PoweredDescentReport solve_powered_descent(const DescentProblem& problem, int samples);

}  // namespace targetkit::descent
