#pragma once
/// @file Named CR3BP periodic-orbit families: planar Lyapunov and halo orbits about L1 and L2,
/// and distant retrograde orbits (DROs) about the second primary. Each corrector fixes either
/// the x-z plane crossing coordinate (x0; z0 for halos) or the Jacobi constant, and starts
/// either from a caller's guess or from a built-in one:
///  - Lyapunov: linearized motion about the collinear point (Szebehely 1967, ch. 5),
///    xi = Ax cos(w t), eta = -k Ax sin(w t), w^2 the positive root of
///    w^4 - (4 - Uxx - Uyy) w^2 + Uxx Uyy = 0, k = (w^2 + Uxx) / (2 w),
///    then pseudo-arclength continuation to the target;
///  - halo: the bifurcation of the Lyapunov family where the out-of-plane block of the
///    monodromy matrix has trace 2 (Howell 1984), a small out-of-plane step on the chosen
///    branch, then continuation of the halo family to the target;
///  - DRO: a retrograde circular orbit about P2 in the rotating frame,
///    vy0 = -(sqrt(mu/d) + d) at x0 = 1 - mu + d (Hill-type approximation for small d), then
///    continuation to the target.
/// The member is the `occurrence`-th passage of the fixed quantity (x0, z0, C or period) through
/// `value` along the family walked from the built-in start (small Lyapunov orbit, halo next to
/// the bifurcation, DRO close to P2): values that repeat along a family (C and z0 of the L2 halos
/// on both sides of their extrema) select each member that has them. Nondimensional CR3BP units
/// throughout (see periodic_orbit.hpp).
#include <array>
#include <complex>
#include <optional>
#include <string>

#include "targetkit/propagation/periodic_orbit.hpp"

namespace targetkit::propagation {

/// Collinear libration point of a Lyapunov or halo family.
enum class LibrationPoint { L1 = 1, L2 = 2 };

/// Halo branch: Northern has z > 0 at its x-z plane crossings, Southern z < 0 (the JPL
/// catalog's "N" and "S").
enum class HaloBranch { Northern, Southern };

/// Planar Lyapunov orbit about L1 or L2.
/// @param fixed X0 (value = x of the crossing, != x of the libration point), Jacobi or Period
/// @param guess optional starting guess; without it, the linear solution at amplitude 1e-3 on
///        the side of the target (x0 below the point for a Jacobi or period target) and
///        continuation
/// @param occurrence which passage of `value` along the family (>= 1; ignored with a guess)
/// @throws InputError for mu out of range, fixed = Z0, x0 equal to the libration point, or
///         occurrence < 1
/// @throws NumericalError if correction or continuation fails
PeriodicOrbit correct_lyapunov(double mu, LibrationPoint point, FixedQuantity fixed, double value,
                               const std::optional<PeriodicOrbitGuess>& guess = std::nullopt,
                               const CorrectorOptions& options = {}, int occurrence = 1);

/// Three-dimensional halo orbit about L1 or L2 on the given branch.
/// @param fixed X0, Z0 (value must have the branch's sign), Jacobi or Period
/// @param occurrence which passage of `value` along the family from the bifurcation (>= 1;
///        ignored with a guess): e.g. the L2 family's C has a minimum near T = 2.38 and |z0| a
///        maximum near T = 2.35, so C = 3.05 or z0 = -0.18 (southern) occur twice, the second time
///        on the near-rectilinear side
/// @throws InputError for mu out of range, a Z0 value of the wrong sign or occurrence < 1
/// @throws NumericalError if correction, bifurcation search or continuation fails
PeriodicOrbit correct_halo(double mu, LibrationPoint point, HaloBranch branch, FixedQuantity fixed,
                           double value,
                           const std::optional<PeriodicOrbitGuess>& guess = std::nullopt,
                           const CorrectorOptions& options = {}, int occurrence = 1);

/// Planar distant retrograde orbit about P2 (the Moon in Earth-Moon).
/// @param fixed X0 (value > 1 - mu: the crossing beyond P2), Jacobi or Period
/// @param occurrence which passage of `value` along the family (>= 1; ignored with a guess)
/// @throws InputError for mu out of range, fixed = Z0, X0 <= 1 - mu or occurrence < 1
/// @throws NumericalError if correction or continuation fails
PeriodicOrbit correct_dro(double mu, FixedQuantity fixed, double value,
                          const std::optional<PeriodicOrbitGuess>& guess = std::nullopt,
                          const CorrectorOptions& options = {}, int occurrence = 1);

/// Linear-theory guess of the planar Lyapunov orbit crossing the x axis at x0 (see file
/// comment). @throws InputError for mu out of range
PeriodicOrbitGuess lyapunov_linear_guess(double mu, LibrationPoint point, double x0);

/// The member of the planar Lyapunov family at which the halo family bifurcates (trace of the
/// out-of-plane monodromy block (z, vz) equal to 2), found by walking the Lyapunov family from
/// small amplitude on the side x0 < x(L) and bisecting in x0 to 1e-10.
/// @throws NumericalError if no crossing is found
PeriodicOrbit halo_bifurcation(double mu, LibrationPoint point,
                               const CorrectorOptions& options = {});

/// The named families, as the periodic_orbit kind names them.
enum class OrbitFamily { Lyapunov, Halo, Dro };
/// "lyapunov", "halo", "dro".
std::string to_string(OrbitFamily family);

/// Which member of which family: the periodic_orbit kind's problem (docs/scenarios.md).
struct FamilyMemberRequest {
  OrbitFamily family = OrbitFamily::Lyapunov;
  LibrationPoint point = LibrationPoint::L1;  ///< Lyapunov and halo
  HaloBranch branch = HaloBranch::Northern;   ///< halo
  FixedQuantity fixed = FixedQuantity::X0;
  double value = 0.0;  ///< of the fixed quantity (nondimensional)
  int occurrence = 1;  ///< which passage of `value` along the family
  CorrectorOptions corrector;
  int samples = 400;  ///< steps of the period sampled (sample_periodic_orbit)
};

/// A family member and what the periodic_orbit kind reports of it.
struct FamilyMemberReport {
  bool found = false;   ///< false: the correction or continuation failed (message says why)
  std::string message;  ///< the NumericalError's text when not found
  PeriodicOrbit orbit;
  PeriodicOrbitSamples samples;                     ///< one period in the rotating frame
  std::array<std::complex<double>, 6> eigenvalues;  ///< of the monodromy matrix
};

/// Finds the member (correct_lyapunov, correct_halo or correct_dro from the built-in start),
/// then samples one period and takes the monodromy's eigenvalues.
/// @throws InputError for a bad request; NumericalError if sampling the found orbit fails
/// (a member not found is reported, not thrown).
FamilyMemberReport family_member_report(double mu, const FamilyMemberRequest& request);

}  // namespace targetkit::propagation
