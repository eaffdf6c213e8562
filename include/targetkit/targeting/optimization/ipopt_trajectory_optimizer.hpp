#pragma once
/// @file Ipopt driver of the optimization on the targeter's discretization (the NLP is
/// TargeterNlp, trajectory_optimization.hpp): exact first derivatives (DF = U V and the
/// objective's row of U times V), sparse Jacobian, a quasi-Newton Hessian (Ipopt's
/// limited-memory one, or a dense damped BFGS matrix passed as the Hessian). Its own library
/// (tk_targeting_optimization) so that the targeter itself never links an NLP solver.
#include <string>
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

/// First-order stationarity of a point with least-squares multipliers: the multipliers λ of
/// the rows listed in `rows` (zero for the others) minimizing ‖W (∇f + Jᵀλ)‖₂ with
/// W = diag(weights), subject to s_i λ_i ≥ 0 for each listed row of sense s_i ≠ 0 (an active
/// inequality s_i g_i ≤ 0; sense 0: an equality, either sign). A row whose multiplier comes out
/// of the wrong sign is dropped and the rest solved again (an active-set pass). This is the
/// smallest dual infeasibility (in the 2-norm) any multipliers give on those rows, whatever the
/// solver's own estimate; Ipopt's, with a quasi-Newton Hessian, can stall well above it near a
/// solution.
struct StationarityCertificate {
  double dual_infeasibility = 0.0;  ///< ‖W (∇f + Jᵀλ)‖∞ at the multipliers below
  VecX multipliers;                 ///< λ per row of `jacobian`
  int dropped_rows = 0;             ///< inequality rows dropped for their multiplier's sign
};
[[nodiscard]] StationarityCertificate least_squares_stationarity(const VecX& gradient,
                                                                 const MatX& jacobian,
                                                                 const std::vector<int>& rows,
                                                                 const std::vector<int>& sense,
                                                                 const VecX& weights);

/// " with least-squares multipliers (Ipopt stopped at its acceptable level, its own multipliers
/// at …)" for an answer certified so (least_squares_multipliers), else empty; Ipopt's dual
/// infeasibility in the units of `r`.
[[nodiscard]] std::string least_squares_note(const TrajectoryOptimizationResult& r);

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
