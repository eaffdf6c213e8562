#pragma once
/// @file Finite-burn initial guess from an impulsive (or another finite-burn) solution
/// (Scarritt, Marchand & Weeks sec. III.A: the burn duration from the rocket equation with the
/// impulsive ΔV, the direction along the ΔV vector).
#include <string>
#include <vector>

#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/patch_point.hpp"

namespace targetkit::targeting {

/// One maneuver to become a finite burn.
struct BurnSeedRequest {
  int point = -1;  ///< index of an impulsive maneuver point or of a point carrying a burn
  /// The new burn's engine and axes (direction and duration are filled by the seed).
  Burn burn;
};

struct BurnSeedOptions {
  /// Fraction of the burn placed before the reference epoch of the maneuver (the impulsive
  /// epoch, or the midpoint of an existing burn): 0.5 centres the burn on it.
  double placement = 0.5;
  /// Least time between a burn and the neighbouring patch points [propagator time]; patch
  /// points closer than this to a burn (other than held ones) are removed.
  double margin = 60.0;
};

struct BurnSeed {
  std::vector<PatchPoint> points;
  std::vector<int> burn_points;      ///< index in `points` of each request's burn, in request order
  std::vector<std::string> removed;  ///< names of the patch points removed (inside a burn)
};

/// Builds the finite-burn guess. For request j in time order, with m the mass before it
/// (points[0].mass less the propellant of the earlier seeded burns):
///   ΔV_j = |v^+ - v^-| (impulsive) or the burn's rocket-equation ΔV (finite, eq. 22);
///   Δt_j = m (1 - exp(-ΔV_j / c)) / ṁ   (eq. 22 solved for the duration);
///   ignition t_ign = t_ref - placement Δt_j, clamped to at least `margin` after the previous
///   held patch point; the pre-burn state at t_ign by coasting the incoming state from the
///   maneuver's epoch (impulsive: [r; v^-]; finite: the old pre-burn state);
///   direction = ΔV / |ΔV| (in the burn's axes: VNB of the pre-burn state if asked).
/// The maneuver point is replaced by the burn point (v^+ = v^-, not an impulsive maneuver).
/// @throws InputError for a request that is not a maneuver, a burn that uses more than the
/// available mass, or one that cannot fit between held patch points.
BurnSeed seed_finite_burns(const ArcPropagator& propagator, const std::vector<PatchPoint>& points,
                           std::vector<BurnSeedRequest> requests,
                           const BurnSeedOptions& options = {});

}  // namespace targetkit::targeting
