#pragma once
/// @file Symmetric periodic orbits of the CR3BP (nondimensional rotating frame of
/// targetkit/dynamics/cr3bp.hpp): differential correction exploiting the x-z plane symmetry,
/// pseudo-arclength continuation of families, monodromy matrix and stability index.
///
/// Symmetry (Roy & Ovenden 1955 mirror theorem; used by Howell 1984, "Three-dimensional,
/// periodic 'halo' orbits", Celest. Mech. 32): the CR3BP is invariant under
/// (x, y, z, vx, vy, vz, t) -> (x, -y, z, -vx, vy, -vz, -t). An orbit that crosses the x-z plane
/// perpendicularly (y = vx = vz = 0) twice is periodic, with period T = 2 tau, tau the time
/// between the crossings. The corrector starts on the plane, x0 = [x, 0, z, 0, vy, 0], and
/// solves by Newton's method
///   F(u) = [y(tau), vx(tau), vz(tau)] = 0         (planar: [y(tau), vx(tau)])
/// for the free variables u among {x, z, vy, tau}. tau is itself an unknown (Newton on the
/// crossing time, no event location): dF/dx0_j = Phi(tau)_(i, j), dF/dtau = f(x(tau))_i.
/// One quantity is held fixed: x0, z0, the Jacobi constant C (then C(x0) - C* = 0 is
/// appended, with dC/dx = 2 U_x, dC/dz = 2 U_z, dC/dvy = -2 vy), or the period (tau leaves the
/// unknowns).
///
/// Convergence is judged on the scaled residual: y(tau) as it is, vx(tau) and vz(tau) divided by
/// max(1, |v(tau)|) (the perpendicularity of the crossing as an angle once the speed exceeds
/// one). Near-rectilinear halos cross the plane a few tens of km from the Moon at speeds above 10
/// (nondimensional), where the unscaled velocity residual has an integration noise floor above
/// 1e-11.
///
/// Everything here is nondimensional: lengths in L*, times in T* (1/mean motion).
#include <Eigen/Core>
#include <array>
#include <complex>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/propagation/integrator.hpp"

namespace targetkit::propagation {

/// IntegratorOptions with rel_tol = abs_tol = 1e-13 (the default of the periodic-orbit tools).
inline IntegratorOptions tight_integrator_options() {
  IntegratorOptions o;
  o.rel_tol = 1e-13;
  o.abs_tol = 1e-13;
  return o;
}

/// A converged symmetric periodic orbit (nondimensional CR3BP units, rotating frame).
struct PeriodicOrbit {
  Vec6 x0;                        ///< [x, 0, z, 0, vy, 0] on the x-z plane
  double period = 0.0;            ///< T [T*]
  double jacobi = 0.0;            ///< C = 2U - v^2 (Szebehely 1967)
  double stability_index = 0.0;   ///< nu = (|lambda_max| + 1/|lambda_max|) / 2 of the monodromy
  Mat6 monodromy = Mat6::Zero();  ///< Phi(T, 0)
  int iterations = 0;             ///< Newton iterations used
  double residual = 0.0;  ///< max scaled |F| at convergence (crossing conditions, C if fixed)
  /// The final correction, iteration by iteration: entry 0 is its starting guess (for a family
  /// member, the guess the continuation ends with), entry k after k Newton steps.
  struct Iteration {
    double residual = 0.0;   ///< max scaled |F|
    double step_norm = 0.0;  ///< max |dx| of the Newton step taken to reach it (0 for entry 0)
  };
  std::vector<Iteration> history;
};

/// An initial guess: a state on the x-z plane (the y, vx, vz entries are ignored and set to 0)
/// and the full period.
struct PeriodicOrbitGuess {
  Vec6 x0;
  double period = 0.0;
};

/// What the corrector holds fixed.
enum class FixedQuantity {
  X0,      ///< the x coordinate of the plane crossing
  Z0,      ///< the z coordinate of the plane crossing (spatial orbits only)
  Jacobi,  ///< the Jacobi constant
  Period,  ///< the full period T (tau = T/2 is then not an unknown)
};

/// Name of a fixed quantity as used in messages: "x0", "z0", "jacobi", "period".
const char* to_string(FixedQuantity fixed);

/// Settings of the differential corrector.
struct CorrectorOptions {
  /// Convergence when the max scaled |F| <= tolerance (see the file comment), or when it is
  /// <= noise_factor * tolerance and a Newton step no longer halves it (the integration noise
  /// floor of arcs that pass very close to a primary).
  double tolerance = 1e-11;
  double noise_factor = 100.0;
  int max_iterations = 40;
  /// Integration settings of every propagation (tight by default, rel_tol = abs_tol = 1e-13:
  /// the catalog comparison needs the period to 1e-8).
  IntegratorOptions integrator = tight_integrator_options();
  /// Largest Newton step, as a max-norm in nondimensional units (steps are scaled down to it).
  double max_step = 0.05;
  bool compute_monodromy = true;  ///< propagate one full period for the monodromy matrix
};

/// Corrects a guess to a symmetric periodic orbit.
/// @param mu CR3BP mass ratio, 0 < mu <= 0.5
/// @param guess a state on the x-z plane and its full period (> 0)
/// @param fixed the quantity held fixed; `value` is its target (for X0/Z0 the guess's own
///        coordinate is replaced by `value`, for Period the guess's period)
/// @param planar true: planar orbit (z = vz = 0, constraints y, vx); false: spatial
/// @throws InputError for mu out of range, non-finite guess, period <= 0, Z0 with planar, or a
///         Period value <= 0
/// @throws NumericalError if Newton does not converge within max_iterations or the Jacobian
///         is singular
PeriodicOrbit correct_symmetric_orbit(double mu, const PeriodicOrbitGuess& guess,
                                      FixedQuantity fixed, double value, bool planar,
                                      const CorrectorOptions& options = {});

/// Monodromy matrix Phi(T, 0) by propagating x0 over one period with the STM.
Mat6 monodromy_matrix(double mu, const Vec6& x0, double period,
                      const IntegratorOptions& options = tight_integrator_options());

/// Stability index nu = (|lambda_max| + 1/|lambda_max|) / 2, lambda_max the eigenvalue of the
/// monodromy matrix of largest modulus (the definition of the JPL Three-Body Periodic Orbits
/// catalog: nu = 1 for linearly stable orbits, nu > 1 unstable).
double stability_index(const Mat6& monodromy);

/// The six eigenvalues of a monodromy matrix (Eigen's EigenSolver order), as result.json's
/// periodic_orbit.monodromy_eigenvalues lists them: a reciprocal pair lambda, 1/lambda, the
/// pair at 1 of the periodic direction and the energy, and a pair on or off the unit circle.
std::array<std::complex<double>, 6> monodromy_eigenvalues(const Mat6& monodromy);

/// One period of a periodic orbit in the rotating frame, as the periodic_orbit kind reports it.
struct PeriodicOrbitSamples {
  std::vector<double> t;       ///< [T*], samples + 1 equally spaced times 0 .. period
  std::vector<Vec6> x;         ///< the state at each time (each propagated from the previous)
  std::vector<double> jacobi;  ///< the Jacobi constant at each time (constant but for the
                               ///< integration error)
  Vec6 half_period_state = Vec6::Zero();  ///< x(T/2), propagated from x0: the other crossing
  /// Smallest distance to the second primary (1 - mu, 0, 0) over the samples and x(T/2) [L*].
  double min_secondary_distance = 0.0;
  double closure = 0.0;  ///< |x(T) - x0| (2-norm, nondimensional)
};

/// Samples `orbit` over one period (`samples` steps, >= 1) with `options`.
/// @throws InputError for mu out of range, samples < 1 or a period <= 0
/// @throws NumericalError if a propagation fails
PeriodicOrbitSamples sample_periodic_orbit(
    double mu, const PeriodicOrbit& orbit, int samples,
    const IntegratorOptions& options = tight_integrator_options());

/// Settings of pseudo-arclength continuation. Step control: a step is rejected and ds halved
/// when the corrector fails or the tangent turns by more than max_turn_deg; after an accepted
/// step ds grows by `grow` when the corrector needed <= 3 iterations, shrinks by 0.7 when it
/// needed > 8, and stays within [min_step, max_step].
struct ContinuationOptions {
  double step = 1e-3;      ///< initial arclength step ds in (x, z, vy, tau) (planar: x, vy, tau)
  double max_step = 0.02;  ///< largest ds
  double min_step = 1e-7;  ///< failure when a step must be halved below this
  double grow = 1.5;       ///< growth factor of ds after an easy step (> 1)
  double max_turn_deg = 15.0;  ///< largest angle between consecutive tangents (degrees, > 0)
  int members = 20;            ///< members to compute after the start (the start is member 0)
  /// Sign of the initial tangent: +1 continues towards increasing x0 first, -1 decreasing.
  int direction = 1;
  CorrectorOptions corrector;
};

/// The family equations at X = (x, [z], vy, tau): G(X) = [y, vx, (vz)](tau) of the orbit
/// starting at [x, 0, z, 0, vy, 0], their Jacobian DG = [Phi_(r, x) Phi_(r, z) Phi_(r, vy) f_r]
/// (rows r of y, vx, vz; columns x, [z], vy, tau) and the family tangent, the unit null vector of
/// DG (sign: positive x component).
struct FamilyEquations {
  Eigen::VectorXd g;        ///< G(X), size 2 (planar) or 3
  Eigen::MatrixXd dg;       ///< DG, 2 x 3 or 3 x 4
  Eigen::VectorXd tangent;  ///< unit null vector of DG
};

/// Evaluates the family equations (see FamilyEquations).
/// @throws InputError for mu out of range or an X of the wrong size or tau <= 0
/// @throws NumericalError if the half arc cannot be propagated
FamilyEquations family_equations(double mu, const Eigen::VectorXd& X, bool planar,
                                 const IntegratorOptions& options = tight_integrator_options());

/// A family by pseudo-arclength continuation (Keller 1977; Doedel et al. 2003 for periodic
/// orbits): unknowns X = (x, z, vy, tau), equations G(X) = [y, vx, vz](tau) = 0 plus the
/// arclength condition (X - X_k) . t_k = ds, t_k the unit null vector of DG at member k
/// (oriented to continue the previous tangent). The arclength parameterization passes folds of
/// x0, z0, C or T (where natural continuation in that quantity stalls). Returns `start` followed
/// by the new members.
/// @throws InputError for invalid options; NumericalError naming the last member (x0, z0, vy0,
///         T, C) and the reason if a member cannot be computed with ds >= min_step
std::vector<PeriodicOrbit> continue_family(double mu, const PeriodicOrbit& start, bool planar,
                                           const ContinuationOptions& options = {});

/// Which member of a family: the `occurrence`-th passage of `fixed` through `value` along the
/// family, counted from the start member of the walk.
struct MemberTarget {
  FixedQuantity fixed = FixedQuantity::X0;
  double value = 0.0;
  int occurrence = 1;  ///< >= 1
};

/// Walks the family of `start` by pseudo-arclength continuation until `fixed` (x0, z0, C or T)
/// has passed `value` `occurrence` times, then corrects with it held fixed, starting from the
/// interpolated guess between the two bracketing members. The walk leaves `start` in the
/// direction in which the quantity first moves towards `value`; it continues through folds of
/// the quantity, so a value that the family takes several times is reached at each of them.
/// @throws InputError for invalid options or occurrence < 1; NumericalError if the target is
///         not bracketed within max_members steps (the message gives the passages found and the
///         last value), continuation fails, or the final correction fails
PeriodicOrbit continue_to(double mu, const PeriodicOrbit& start, bool planar,
                          const MemberTarget& target, const ContinuationOptions& options = {},
                          int max_members = 5000);

/// continue_to with occurrence 1.
PeriodicOrbit continue_to(double mu, const PeriodicOrbit& start, bool planar, FixedQuantity fixed,
                          double value, const ContinuationOptions& options = {},
                          int max_members = 5000);

}  // namespace targetkit::propagation
