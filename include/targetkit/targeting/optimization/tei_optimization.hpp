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

/// The NLP's constraints for a stage of the chain: `stage.targeter`'s constraints plus an
/// ArcMinimumAltitude row (the Moon, options.min_lunar_altitude, 1 m tolerance) on every arc,
/// coast or burn, whose first point has a free position and lies inside the Moon's sphere of
/// influence (66,100 km) at `stage.solved.points`. @throws InputError if the stage has no targeter.
std::shared_ptr<TwoLevelTargeter> tei_optimization_targeter(
    const TeiProblem& problem, const TeiStage& stage, const TrajectoryOptimizationOptions& options);

/// Optimizes `feasible` (a converged stage of solve_tei(problem)) with `options`, under the
/// constraints of tei_optimization_targeter().
/// Status: the optimizer's; a re-flight that misses an entry target by more than 10 m or
/// 1e-3 deg, or whose closest approach to the Moon is more than 10 m below the limit, turns a
/// converged optimization into ConstraintsNotMet.
/// @throws InputError if `feasible` did not converge or the options are invalid.
TeiOptimization optimize_tei(const TeiProblem& problem, const TeiStage& feasible,
                             const TrajectoryOptimizationOptions& options,
                             int primer_samples_per_arc = 40);

}  // namespace targetkit::targeting
