#pragma once
/// @file Ipopt driver of the optimization on the targeter's discretization (the NLP is
/// TargeterNlp, trajectory_optimization.hpp): exact first derivatives (DF = U V and the
/// objective's row of U times V), sparse Jacobian, limited-memory Hessian. Its own library
/// (tk_targeting_optimization) so that the targeter itself never links an NLP solver.
#include <vector>

#include "targetkit/targeting/trajectory_optimization.hpp"

namespace targetkit::targeting {

/// Minimizes the objective of `options` over the free patch-point positions and epochs of
/// `targeter`'s problem, from `start` (Level-I-converged points, normally the targeter's
/// converged answer), subject to every Level II row of the targeter. The answer is checked by
/// the targeter itself (TwoLevelTargeter::solve from it, at its own tolerances), which gives the
/// constraint records; status Converged only if Ipopt reports success and that check passes
/// without an iteration. Never throws for a numerical failure (status NotConverged, message).
/// @throws InputError for invalid options or a start where Level I fails.
TrajectoryOptimizationResult optimize_trajectory(const TwoLevelTargeter& targeter,
                                                 const std::vector<PatchPoint>& start,
                                                 const TrajectoryOptimizationOptions& options);

}  // namespace targetkit::targeting
