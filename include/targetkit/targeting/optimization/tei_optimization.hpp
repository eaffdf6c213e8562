#pragma once
/// @file The TEI chain's last step: the converged targeter stage (impulsive or finite) optimized
/// on its own discretization (optimize_trajectory), re-flown, and for an impulsive plan
/// certified by Lawden's primer vector.
#include <optional>

#include "targetkit/targeting/optimization/ipopt_trajectory_optimizer.hpp"
#include "targetkit/targeting/primer.hpp"
#include "targetkit/targeting/tei.hpp"

namespace targetkit::targeting {

struct TeiOptimization {
  TrajectoryOptimizationResult optimization;
  /// The optimized plan as a stage of the chain (name "optimized"; its targeter and entry
  /// constraint are the feasible stage's, `guess` is the feasible answer), re-flown on the
  /// uncached ephemeris whatever TeiMission::reflight says.
  TeiStage stage;
  std::string feasible_stage;  ///< name of the stage it starts from
  /// Re-flight of the optimized plan within 10 m and 1e-3 deg of every entry target.
  bool reflight_ok = false;
  /// Re-flight's closest approach to the Moon no lower than 10 m below
  /// TrajectoryOptimizationOptions::min_lunar_altitude.
  bool altitude_ok = false;
  std::optional<PrimerHistory> primer;  ///< impulsive plans
};

/// Optimizes `feasible` (a converged stage of solve_tei(problem)) with `options`, its
/// targeter's constraints plus a lunar MinimumAltitude row (options.min_lunar_altitude) at
/// every patch point with a free position.
/// Status: the optimizer's; a re-flight that misses an entry target by more than 10 m or
/// 1e-3 deg, or whose closest approach to the Moon is more than 10 m below the limit, turns a
/// converged optimization into ConstraintsNotMet.
/// @throws InputError if `feasible` did not converge or the options are invalid.
TeiOptimization optimize_tei(const TeiProblem& problem, const TeiStage& feasible,
                             const TrajectoryOptimizationOptions& options,
                             int primer_samples_per_arc = 40);

}  // namespace targetkit::targeting
