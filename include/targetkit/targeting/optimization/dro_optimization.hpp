#pragma once
/// @file The EM-1-like DRO mission (dro_mission.hpp) optimized on the targeter's own
/// discretization: minimum propellant over the free patch-point positions and epochs of the
/// finite-burn mission (or of the lowest-thrust member of its continuation), Level I re-solving
/// every burn's angles and duration at each evaluation, the mission's constraints kept (fixed
/// initial state, fixed final position, apse and 100 km altitude rows at OPF and RPF), then the
/// answer polished and re-flown in one continuous propagation like the feasible mission.
#include <optional>
#include <string>

#include "targetkit/targeting/cases.hpp"
#include "targetkit/targeting/optimization/ipopt_trajectory_optimizer.hpp"

namespace targetkit::targeting {

/// Which converged design is optimized.
enum class DroOptimizationStart {
  Mission,      ///< the finite-burn mission at the vehicle's thrust and Isp
  LowestThrust  ///< the continuation's last (lowest-thrust) member, on the continuation's problem
};

/// The scenario's `optimization:` block for the DRO mission: the optimizer's options in SI
/// (positions and the Level I tolerance in m, epochs in s, dual tolerance in kg per variable
/// unit, hessian_initial_value in kg per variable unit squared), converted to the CR3BP's units by
/// dro_nondimensional_options().
struct DroOptimizationSpec {
  TrajectoryOptimizationOptions options;
  DroOptimizationStart start = DroOptimizationStart::Mission;
  /// Hold the positions and epochs of the DRO coast's patch points (named "dro-<j>") at the
  /// start's: the
  /// mission's constraints alone (York & Howell's: boundary states, apse and altitude rows) do
  /// not keep the coast on the DRO, and without this the optimizer trades the DRO for a cheaper
  /// neighbouring orbit (DRD shrinks to nothing); with their epochs free, DRI and DRD slide
  /// onto them.
  bool hold_dro = true;
  /// Hold the arrival epoch (the last point's) at the start's: the fixed-time problem. At the
  /// continuation's lowest thrust the propellant falls slowly and steadily as the arrival is
  /// delayed, and with the epoch free the optimizer crawls along that direction.
  bool hold_arrival_epoch = false;
  /// With hold_arrival_epoch: the arrival epoch moved by this much [s] before the optimization
  /// (the start re-converged by the targeter at that arrival, every other point where it was),
  /// so that the fixed-time problem is solved at another flight time.
  double arrival_epoch_shift_s = 0.0;
};

/// `si` in the mission's CR3BP units: position_scale and level1_position_tolerance / l*,
/// time_scale and epoch_separation / t*, dual_tolerance and hessian_initial_value / mass_kg (the
/// objective is the propellant in units of the initial mass); the objective is always the
/// propellant. @throws InputError if `si` asks for
/// anything the CR3BP mission has no use for (smoothing, held coast epochs).
TrajectoryOptimizationOptions dro_nondimensional_options(const DroMissionOptions& mission,
                                                         const TrajectoryOptimizationOptions& si);

/// DroOptimizationSpec::hold_dro on `points`: the positions and epochs of the points named
/// "dro-<j>" held. Returns how many.
int hold_dro_coast(std::vector<PatchPoint>& points);

/// One burn of a design, dimensional.
struct DroBurnFigures {
  std::string name;
  double start_days = 0.0;
  double duration_s = 0.0;
  double delta_v_mps = 0.0;  ///< rocket equation of its ṁΔt
  double propellant_kg = 0.0;
};

struct DroOptimization {
  DroOptimizationStart start = DroOptimizationStart::Mission;
  int held_dro_points = 0;  ///< patch points whose position hold_dro held
  double thrust_n = 0.0;    ///< T_max of the optimized design
  double isp_s = 0.0;
  /// The optimizer's outcome; objective, objective_start and the stages' objectives in kg.
  TrajectoryOptimizationResult optimization;
  CustomProblemSpec problem;  ///< the problem optimized, its points the feasible start
  /// The optimized answer as a custom-problem solution: the targeter's check of it, its
  /// continuous re-flight and the polish (the mission's PolishOptions) with the polished
  /// answer's re-flight.
  CustomSolution optimal;
  /// custom_problem_report of `optimal` with the re-flight records; status Converged only if
  /// the optimization converged, every constraint record is met and the polished re-flight closes.
  SolveResult report;
  double feasible_propellant_kg = 0.0, optimal_propellant_kg = 0.0;
  double polished_propellant_kg = 0.0;  ///< of the polished optimum (its re-flight closes)
  double feasible_delta_v_mps = 0.0, optimal_delta_v_mps = 0.0;
  std::vector<DroBurnFigures> feasible_burns, optimal_burns;
  DroAltitudes feasible_altitudes, optimal_altitudes;  ///< sampled, 50 per arc
  RotatingPath optimal_path;                           ///< the optimum, `samples_per_arc` per arc
  /// The start's re-convergence at the shifted arrival (arrival_epoch_shift_s): targeter
  /// iterations, and its propellant before the shift (feasible_propellant_kg is after).
  double arrival_epoch_shift_s = 0.0;
  int shift_iterations = 0;
  double unshifted_propellant_kg = 0.0;
  /// A converged fixed-time optimum (hold_arrival_epoch): d(optimal propellant)/d(arrival
  /// epoch) [kg per hour], the Lagrangian's derivative along the held arrival epoch at the
  /// optimum's multipliers (the envelope theorem); negative: a later arrival costs less.
  std::optional<double> arrival_sensitivity_kg_per_h;
};

/// Optimizes the design of `mission` (the finite-burn answer, or its continuation's lowest
/// member, per `spec.start`) for minimum propellant. Status of the report: the optimizer's
/// (NotConverged when Ipopt does not succeed or the targeter's check of the answer iterates),
/// ConstraintsNotMet when a constraint record or the polished re-flight fails.
/// @throws InputError if the design to optimize did not converge or the options are invalid.
DroOptimization optimize_dro_mission(const DroMissionOptions& options,
                                     const DroMissionCase& mission, const DroOptimizationSpec& spec,
                                     int samples_per_arc);

/// `case: dro_mission` with an optional optimization: solve_dro_mission_case, then, when asked
/// and the design to optimize converged, optimize_dro_mission. The kind's one solve entry.
struct DroMissionOptimalCase {
  DroMissionCase mission;
  std::optional<DroOptimization> optimization;
};
DroMissionOptimalCase solve_dro_mission_optimal_case(
    const DroMissionOptions& options, const std::optional<DroContinuationOptions>& continuation,
    const std::optional<DroOptimizationSpec>& optimization, int samples_per_arc,
    const CaseProgress& progress = {}, const CaseProgress& status = {});

}  // namespace targetkit::targeting
