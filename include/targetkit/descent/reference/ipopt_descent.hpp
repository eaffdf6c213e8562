#pragma once
/// @file Reference optimizer for tests and benchmarks (never flight code): direct
/// transcription of the powered-descent problem (Rea & Bishop section III) by separated
/// Hermite-Simpson collocation with free final time, solved with Ipopt.
///
/// Variables at every node and segment midpoint: position, velocity, thrust acceleration
/// vector u and its magnitude bound sigma; plus tau. Constraints: Hermite-Simpson defects of
/// eq 1, |u|^2 <= sigma^2, a_min <= sigma <= a_max, initial state, final position/velocity.
/// Objective: Simpson quadrature of int sigma dt (eq 2); for the constant-acceleration
/// problem sigma is fixed at a_T and the objective is a_T tau (minimum time). Exact first and
/// second derivatives.
#include <vector>

#include "targetkit/descent/problem.hpp"

namespace targetkit::descent::reference {

struct IpoptDescentOptions {
  int segments = 60;           ///< Hermite-Simpson segments
  double initial_tau = 0.0;    ///< initial guess of tau [s]; 0: max(2 dR/(V_o+V_f), dV/(0.8 a_max))
  bool constant_accel = true;  ///< sigma fixed at accel.max; else a_min <= sigma <= a_max
  double tol = 1e-10;
  int max_iter = 400;           ///< per attempt; a second attempt starts from 1.5 x the guessed tau
  double max_cpu_time_s = 0.0;  ///< per attempt (Ipopt max_cpu_time); 0: no limit
};

struct IpoptDescentResult {
  bool converged = false;
  int ipopt_status = 0;  ///< Ipopt ApplicationReturnStatus / SolverReturn value
  int iterations = 0;
  double tau = 0.0;                ///< [s]
  double performance_index = 0.0;  ///< Simpson int |u| dt [m/s] (uses |u|, not sigma)
  std::vector<double> t;           ///< node and midpoint times [s]
  std::vector<Vec3> position, velocity, thrust_accel;
};

/// Solves one problem. @throws InputError as validate().
IpoptDescentResult solve_ipopt(const DescentProblem& problem,
                               const IpoptDescentOptions& options = {});

/// Constraint Jacobian of the transcription at a variable vector x (dense, for the
/// finite-difference test of the analytic partials): rows = constraints, columns = variables.
std::vector<std::vector<double>> transcription_jacobian(const DescentProblem& problem,
                                                        const IpoptDescentOptions& options,
                                                        const std::vector<double>& x);
/// Constraint values g(x) of the transcription (same ordering).
std::vector<double> transcription_constraints(const DescentProblem& problem,
                                              const IpoptDescentOptions& options,
                                              const std::vector<double>& x);
/// Hessian of the Lagrangian sigma_f f + lambda . g (dense, lower and upper filled).
std::vector<std::vector<double>> transcription_hessian(const DescentProblem& problem,
                                                       const IpoptDescentOptions& options,
                                                       const std::vector<double>& x,
                                                       double obj_factor,
                                                       const std::vector<double>& lambda);
/// Objective value and gradient.
double transcription_objective(const DescentProblem& problem, const IpoptDescentOptions& options,
                               const std::vector<double>& x, std::vector<double>* grad);
/// Number of variables for the options (10 per node/midpoint, plus tau).
int transcription_variable_count(const IpoptDescentOptions& options);

}  // namespace targetkit::descent::reference
