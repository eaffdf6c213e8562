#pragma once
/// @file Ipopt driver of the optimization on the targeter's discretization (the NLP is
/// TargeterNlp, trajectory_optimization.hpp): exact first derivatives (DF = U V and the
/// objective's row of U times V), sparse Jacobian, a quasi-Newton Hessian (Ipopt's
/// limited-memory one, or a dense damped BFGS matrix passed as the Hessian). Its own library
/// (tk_targeting_optimization) so that the targeter itself never links an NLP solver.
#include <vector>

#include "targetkit/targeting/trajectory_optimization.hpp"

namespace targetkit::targeting {

/// A dense Powell-damped BFGS approximation of a Lagrangian's Hessian (Nocedal & Wright,
/// Numerical Optimization, 2nd ed., Procedure 18.2), as Ipopt's Hessian when
/// TrajectoryOptimizationOptions::dense_hessian is set. B starts at b0 I. At each new point x
/// with objective gradient ∇f, constraint Jacobian J and the point's multipliers σ, λ:
/// s = x − x_prev, y = σ (∇f − ∇f_prev) + (J − J_prev)ᵀ λ; r = θ y + (1 − θ) B s with θ = 1 if
/// sᵀy ≥ 0.2 sᵀBs, else 0.8 sᵀBs / (sᵀBs − sᵀy); B ← B − B s sᵀB / sᵀBs + r rᵀ / sᵀr. B stays
/// symmetric positive definite; with θ = 1 it satisfies the secant condition B s = y.
struct DampedBfgs {
  MatX b;            ///< the approximation (empty before the first point)
  VecX x, gradient;  ///< the previous point and its objective gradient
  MatX jacobian;     ///< its constraint Jacobian
  /// Takes the point `at` (the first call sets B = b0 I; a repeated point changes nothing).
  void update(const VecX& at, double sigma, const VecX& grad, const MatX& jac, const VecX& lambda,
              double b0);
};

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
