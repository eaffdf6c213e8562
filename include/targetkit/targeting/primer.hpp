#pragma once
/// @file Lawden's primer vector along an impulsive patch-point trajectory, from the STMs of the
/// arc propagator (Lawden 1963; Prussing, "Primer vector theory and applications", in Conway
/// (ed.), Spacecraft Trajectory Optimization, 2010, ch. 2). Between two impulses at t_a and t_b
/// the primer p (the adjoint of the velocity) obeys the variational equation, so
/// [p; ṗ](t) = Φ(t, t_a) [p_a; ṗ_a] with p_a = ΔV_a/|ΔV_a|, and p(t_b) = ΔV_b/|ΔV_b| gives
/// ṗ_a = B⁻¹ (p_b - A p_a), Φ(t_b, t_a) = [A B; C D]. Lawden's necessary conditions for an
/// optimal impulsive trajectory: |p| <= 1 between impulses, ṗ continuous at interior impulses,
/// p·ṗ = 0 at an impulse whose epoch is free. Before the first and after the last impulse the
/// primer is the first and last segment's costate carried on by the STM (Φ⁻¹ by the symplectic
/// inverse); those samples are marked `extrapolated`.
#include <string>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/patch_point.hpp"

namespace targetkit::targeting {

struct PrimerSample {
  double t = 0.0;  ///< propagator time
  int arc = 0;
  Vec3 p = Vec3::Zero();
  double norm = 0.0;
  bool extrapolated = false;  ///< before the first or after the last impulse
};

/// The primer at one impulse.
struct PrimerImpulse {
  std::string name;
  int point = 0;
  double t = 0.0;
  double delta_v = 0.0;
  /// d|p|/dt = p·ṗ on the segment before (−) and after (+) the impulse [1/s] (one side only at
  /// the first and last impulse; the other is NaN).
  double slope_before = 0.0, slope_after = 0.0;
  /// |ṗ⁺ - ṗ⁻| (0 at the first and last impulse) [1/s].
  double rate_jump = 0.0;
  /// First-order change of the objective per second of delay of this interior impulse,
  /// ∂J/∂t = |ΔV| p·(ṗ⁻ - ṗ⁺) (Prussing 2010, impulse-time gradient) [m/s per s]; NaN at the first
  /// and last.
  double cost_rate = 0.0;
};

/// One segment between consecutive impulses.
struct PrimerSegment {
  int from_point = 0, to_point = 0;
  std::string from, to;
  double max_norm = 0.0;  ///< largest |p| strictly inside the segment
  double t_max = 0.0;     ///< where
  Vec3 p_max = Vec3::Zero();
};

struct PrimerHistory {
  std::vector<PrimerSample> samples;
  std::vector<PrimerImpulse> impulses;
  std::vector<PrimerSegment> segments;
  double max_norm_between = 0.0;  ///< largest |p| between impulses (all segments)
  int max_segment = -1;           ///< segment of that maximum
  double max_norm_extrapolated = 0.0;
};

/// Primer history of an impulsive trajectory (the patch points' maneuvers with |ΔV| > 0;
/// Level-I-converged points), `samples_per_arc` >= 2 samples per arc, STMs from `propagator`.
/// @throws InputError with fewer than two impulses or a burn arc; NumericalError if a
/// propagation fails or a segment's B block is singular.
PrimerHistory impulsive_primer(const ArcPropagator& propagator,
                               const std::vector<PatchPoint>& points, int samples_per_arc);

}  // namespace targetkit::targeting
