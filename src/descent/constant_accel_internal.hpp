#pragma once
// Internal pieces of the constant-acceleration solver shared by constant_accel*.cpp (not
// installed API).
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/minimum_time.hpp"

namespace targetkit::descent::detail {

/// The problem, the thrust acceleration and the options of one section X search.
struct Ctx {
  const DescentProblem& p;
  double a = 0.0;
  const ConstantAccelOptions& opt;
  int evals = 0;
  SectionXEvaluation eval(double tau) {
    ++evals;
    return evaluate_section_x(p.position, p.velocity, p.target_position, p.target_velocity,
                              p.gravity, a, tau);
  }
};

/// A solution holding the problem's initial state and gravity, nothing solved.
DescentSolution base_solution(const DescentProblem& p);

/// Scans [lo, hi] with n points; returns the smallest verified root (status Ok) or an
/// Infeasible solution.
DescentSolution scan(Ctx& ctx, double lo, double hi, int n, int depth_end);

/// Solution from a converged primer Newton result: C_V scaled by the final Hamiltonian
/// (eq 65, as build_from_candidate), thrust-plane angles at tau; status Ok only when the
/// closed-form final state meets the target.
DescentSolution build_from_primer(const DescentProblem& p, double a, const PrimerNewtonResult& pn,
                                  const ConstantAccelOptions& opt);

/// Per-component switches of eq 6 (other than all / velocity only): Newton on the primer with
/// the transversality conditions (C_R,i = 0 for a free position component, C_V,i = 0 for a free
/// velocity component), started from the fully constrained solution and, failing that, from
/// the lower-bound arc of the constrained problem; verified on the constrained components; the
/// certificate of its own direction (whose free components are zero) is checked from 1e-3 tau.
DescentSolution solve_general_switches(const DescentProblem& p, const ConstantAccelOptions& opt);

}  // namespace targetkit::descent::detail
