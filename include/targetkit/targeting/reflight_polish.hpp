#pragma once
/// @file The polish of a converged two-level-targeter answer until one continuous propagation
/// of it (fly_continuously, the re-flight) closes every patch point within a criterion.
///
/// Why a polish: a converged answer meets its continuity tolerances arc by arc (Level I closes
/// each arc's end position to its tolerance, Level II the velocity at each point), but one
/// continuous propagation carries each arc-end residual through every later arc, multiplied
/// by up to ||Phi(t_N, t_k)|| (6e7 on the L1-to-L2 transfer, 8e7 on the DRO mission). With
/// York & Howell's tolerances (1e-8 position, 1e-6 velocity) the residuals of the answer are
/// 1e-8 and 5e-7, and the re-flight misses the last point by km. Three things set the floor:
///  1. the continuity residuals themselves: Level I's position tolerance (tightening only the
///     velocity tolerance leaves the 1e-8 position residuals, hence the gap);
///  2. the integrator: the targeter's arcs are integrated with the STM and, with
///     IntegratorOptions::stm_error_control, on step sequences chosen for the STM too, while
///     the re-flight integrates the state alone; at the stages' rel_tol 1e-13 the two differ
///     by ~2e-14 per arc, a ~5e-8 floor after the amplification whatever the continuity
///     tolerances (at 1e-14 the difference falls below the criterion);
///  3. the integrator's own truncation error, when the re-flight uses another integrator than
///     the solve: a polished L1-L2 answer re-flown at rel_tol 1e-13 misses by 4.5e-8 (at
///     3e-15 it closes: 4.2e-9 and 6.4e-9).
/// The polish re-solves the same targeting problem (same constraints, same weighting) from the
/// converged answer with tighter continuity tolerances, in turn, on an integrator whose steps
/// are chosen from the state alone (stm_error_control = false, so the targeter and the
/// re-flight take the same steps), and re-flies each polished answer with that integrator;
/// it stops at the first that closes. The amplification times the double-precision rounding of
/// the arc ends (about 1e-16 for |r| ~ 1) is the last floor, below 1e-8 but not far.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "targetkit/propagation/integrator.hpp"
#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting {

/// The largest patch-point gaps a re-flight may leave (propagator units). Defaults: York &
/// Howell's tolerances, 1e-8 position and 1e-6 velocity (nondimensional CR3BP).
struct ReflightCriterion {
  double position = 1e-8;
  double velocity = 1e-6;
};

/// Whether a re-flight closes within the criterion.
[[nodiscard]] bool reflight_closes(const ContinuousFlight& flight,
                                   const ReflightCriterion& criterion);

struct PolishOptions {
  bool enabled = false;
  /// Level I position tolerance and velocity-continuity tolerance of each polish, tried in
  /// order until the re-flight closes (propagator units).
  std::vector<double> tolerances = {1e-13, 1e-14, 4e-15};
  /// The polish's integrator (and the re-flight's): steps from the state alone.
  propagation::IntegratorOptions integrator{1e-14, 1e-14, 0.0, 0.0, 1000000, false};
  ReflightCriterion criterion;
};

/// One polish solve.
struct PolishStep {
  double tolerance = 0.0;
  SolveStatus status = SolveStatus::NotConverged;
  int iterations = 0;
  std::string message;
  double reflight_position_gap = 0.0;  ///< of this step's answer (converged steps only)
  double reflight_velocity_gap = 0.0;
};

struct PolishResult {
  bool attempted = false;
  bool closes = false;  ///< the last converged polish re-flies within the criterion
  std::vector<PolishStep> steps;
  /// The last converged polish (points empty when none converged) and its re-flight.
  TargeterResult solved;
  ContinuousFlight reflight;
  int iterations = 0;  ///< global iterations of every polish solve
  /// The polish's propagator (the re-flight's).
  std::shared_ptr<const ArcPropagator> propagator;
};

/// The targeter of the problem being polished: its constraints and weighting unchanged, its
/// propagator on `integrator`, Level I position tolerance and velocity-continuity tolerances
/// (and any velocity constraint's) set to `tolerance`.
using PolishTargeterFactory = std::function<TwoLevelTargeter(
    const propagation::IntegratorOptions& integrator, double tolerance)>;

/// Polishes `converged` (the answer of the problem's own solve). Each step starts from the
/// previous converged one; a step that does not converge ends the polish (the last converged
/// one is kept).
PolishResult polish_until_reflight_closes(const PolishTargeterFactory& make_targeter,
                                          const std::vector<PatchPoint>& converged,
                                          const PolishOptions& options);

/// The re-flight criterion as two reported constraints, `<prefix>reflight_position_gap_km` and
/// `<prefix>reflight_velocity_gap_mps` (upper bounds: the criterion; `length_km`, `velocity_mps`
/// dimensionalize the propagator's units), satisfied when the polish closes. Their achieved
/// values are the polished answer's re-flight gaps, or `unpolished`'s when no polish step
/// converged. A run reporting them exits non-zero when the re-flight does not close.
std::vector<ConstraintRecord> reflight_records(const PolishResult& polish,
                                               const ContinuousFlight& unpolished,
                                               const ReflightCriterion& criterion, double length_km,
                                               double velocity_mps, const std::string& prefix = {});

}  // namespace targetkit::targeting
