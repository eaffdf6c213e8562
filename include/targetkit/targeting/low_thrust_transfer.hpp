#pragma once
/// @file Low-thrust transfer from a planar L1 Lyapunov orbit to a planar L2 Lyapunov orbit in the
/// Earth-Moon CR3BP (York & Howell, "Low-Thrust L1-to-L2 Transfer", Table 1) with the two-level
/// targeter on thrust and coast arcs (TLT-LT):
///  1. a guess generator (the paper's 53-point guess is not published): the unstable manifold of
///     the L1 orbit and the stable manifold of the L2 orbit, each cut at the plane x = 1 - mu of
///     the Moon; for the pair of orbit phases whose cuts lie closest, a bridge of thrust arcs
///     (directions arc-constant in the inertial frame) across the cut is solved by Newton's
///     method so that the L1 manifold arc, the bridge and the L2 manifold arc form one continuous
///     trajectory, sampled into patch points (coast arcs on the manifolds, thrust arcs on the
///     bridge);
///  2. the inertial stage: the targeter on that continuous guess (a check: it converges at once);
///  3. the rotating stages: the same angles held arc-constant in the rotating frame open
///     discontinuities at the patch points; the transfer is re-targeted with the initial and
///     final positions fixed and the boundary velocities constrained, once with minimum-norm
///     updates and once with local-Lyapunov-exponent weighting.
/// Nondimensional CR3BP units (length l*, time t*, mass m0) inside; kilograms, kilometres and
/// metres per second in reports.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/reflight_polish.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting {

/// The mission and the generator's choices.
struct LowThrustTransferOptions {
  /// Table 1: l* = 381,218.6885503592 km, t* = 4.2886837354572 d, mu = 0.012150584270572.
  dynamics::Cr3bpSystem system{"earth-moon (York & Howell Table 1)", 0.012150584270572,
                               381218.6885503592e3, 4.2886837354572 * 86400.0};
  double mass_kg = 1000.0;
  double isp_s = 2000.0;
  double thrust_n = 0.2;  ///< T_max
  double g0_mps2 = constants::kG0;
  /// Epoch of t = 0 in the reports [TDB s since J2000] (the CR3BP itself has none).
  double epoch_tdb_s = 0.0;
  double jacobi_l1 = 3.15;         ///< Jacobi constant of the departure L1 Lyapunov orbit
  double jacobi_l2 = 3.10;         ///< Jacobi constant of the arrival L2 Lyapunov orbit
  int phases = 120;                ///< orbit phases sampled on each orbit for the manifold cuts
  double manifold_offset = 1e-5;   ///< step along the eigenvector (position part) [l*]
  double max_manifold_time = 8.0;  ///< longest manifold arc to the cut [t*]
  int patch_points = 53;           ///< patch points of the transfer
  int bridge_arcs = 24;            ///< thrust arcs of the bridge across the cut
  double bridge_time = 3.0;        ///< duration of the bridge, centred on the cut [t*]
  double initial_gamma = 0.35;  ///< throttle angle the bridge solve starts from (T = T_max sin²γ)
  TargeterOptions targeter = default_targeter_options();
  propagation::IntegratorOptions integrator = propagation::tight_integrator_options();
  /// After each rotating stage: the polish until the re-flight closes within York & Howell's
  /// tolerances (reflight_polish.hpp); the stage's own iterations and propellant are reported
  /// from its solve at the paper's tolerances.
  PolishOptions polish = default_polish_options();
  /// Position tolerance 1e-8 and velocity tolerance 1e-6 (nondimensional, York & Howell),
  /// nondimensional scales.
  static TargeterOptions default_targeter_options();
  /// Enabled; continuity tolerances 1e-13, 1e-14, 4e-15 in turn; DOP853 at 1e-14 with steps
  /// from the state alone; criterion 1e-8 position, 1e-6 velocity.
  static PolishOptions default_polish_options();
};

/// The generated guess.
struct LowThrustTransferGuess {
  propagation::PeriodicOrbit l1;  ///< departure orbit
  propagation::PeriodicOrbit l2;  ///< arrival orbit
  double phase_l1 = 0.0;          ///< departure phase (fraction of the period from x0)
  double phase_l2 = 0.0;          ///< arrival phase
  /// The state at P0: on the L1 orbit's unstable manifold, `manifold_offset` from the orbit
  /// (position held, v⁺ the desired departure velocity).
  Vec6 departure = Vec6::Zero();
  /// The state at the last point: on the L2 orbit's stable manifold, `manifold_offset` from the
  /// orbit (position held, v⁻ the desired arrival velocity).
  Vec6 arrival = Vec6::Zero();
  double cut_position_gap = 0.0;  ///< |Δr| of the two manifold cuts [l*]
  double cut_velocity_gap = 0.0;  ///< |Δv| of the two manifold cuts [l*/t*]
  int bridge_iterations = 0;      ///< Newton iterations of the bridge
  double bridge_residual = 0.0;   ///< |Δx| left at the bridge end [nondimensional]
  double manifold_time_l1 = 0.0;  ///< departure to the cut [t*]
  double manifold_time_l2 = 0.0;  ///< the cut to the arrival [t*]
  std::vector<PatchPoint> points;
};

/// Largest patch-point discontinuities of a set of points: each arc flown from its start
/// (burns included) against the next point's position and v⁺ (v⁻ at the last point).
struct Discontinuity {
  double position = 0.0;  ///< [l*]
  double velocity = 0.0;  ///< [l*/t*]
};

/// One targeter run of the chain.
struct LowThrustStage {
  std::string name;  ///< "inertial", "rotating-minimum-norm", "rotating-lle"
  dynamics::ThrustAxes axes = dynamics::ThrustAxes::Inertial;
  Level2Weighting weighting = Level2Weighting::MinimumNorm;
  std::vector<PatchPoint> guess;
  Discontinuity guess_discontinuity;
  TargeterResult solved;
  /// Level II point weights of the converged answer (York & Howell eq. 41, normalized by the
  /// smallest; Figure 8), for the LLE stage.
  std::vector<double> lle_weights;
  double propellant_kg = 0.0;
  /// One continuous propagation of the answer from P0 (fly_continuously): the largest position
  /// and velocity gaps at the patch points [nondimensional].
  double reflight_position_gap = 0.0;
  double reflight_velocity_gap = 0.0;
  /// The rotating stages' polish (not attempted for the inertial stage or when disabled).
  PolishResult polish;
  double polish_propellant_kg = 0.0;  ///< propellant of the polished answer
};

/// The problem: the CR3BP arc propagator and the engine in its units.
struct LowThrustTransferProblem {
  LowThrustTransferOptions options;
  std::shared_ptr<const ModelArcPropagator<dynamics::Cr3bp>> propagator;
  dynamics::EngineParameters engine;  ///< nondimensional (cr3bp_engine)
  LowThrustTransferGuess guess;
};

/// Checks the options (what `targetkit check` can know without solving).
/// @throws InputError naming the option.
void validate(const LowThrustTransferOptions& options);

/// Builds the orbits, the manifold cuts and the guess. @throws InputError for invalid options
/// (naming the option); NumericalError if an orbit or the cut search fails.
LowThrustTransferProblem build_l1_l2_transfer(const LowThrustTransferOptions& options);

/// Maximum discontinuities of `points` flown by `propagator`.
Discontinuity patch_point_discontinuity(const ArcPropagator& propagator,
                                        const std::vector<PatchPoint>& points);

/// The targeter of one stage: the problem's options with `weighting`, and the boundary-velocity
/// constraints at the first and last points of `guess`.
TwoLevelTargeter make_l1_l2_targeter(const LowThrustTransferProblem& problem,
                                     Level2Weighting weighting,
                                     const std::vector<PatchPoint>& guess);

/// The polish of a converged answer of the problem (reflight_polish.hpp): the same boundary
/// constraints and `weighting` on options.polish's integrator and tolerances (run even when
/// options.polish.enabled is false).
PolishResult polish_l1_l2_answer(const LowThrustTransferProblem& problem, Level2Weighting weighting,
                                 const std::vector<PatchPoint>& answer);

/// The inertial stage, then the two rotating stages from its answer, each rotating stage
/// followed by its polish (options.polish). Stops after a stage that does not converge. `progress`
/// (may be empty) receives one line per stage.
std::vector<LowThrustStage> solve_l1_l2_transfer(
    const LowThrustTransferProblem& problem,
    const std::function<void(const std::string&)>& progress = {});

/// The report of a stage: one maneuver record per thrust arc (start, duration, ΔV, propellant,
/// direction in the rotating frame at the start), the constraint records and the trajectory
/// (rotating-frame km and km/s, mass, thrusting flag, samples per arc).
SolveResult low_thrust_stage_report(const LowThrustTransferProblem& problem,
                                    const LowThrustStage& stage, int samples_per_arc = 20);

/// A rotating-frame path for plots [km]: samples of every arc and whether the engine is on.
struct LowThrustPath {
  std::vector<double> x_km, y_km;
  std::vector<int> thrusting;
};
/// The answer of a stage, `samples_per_arc` samples per arc.
LowThrustPath low_thrust_stage_path(const LowThrustTransferProblem& problem,
                                    const LowThrustStage& stage, int samples_per_arc = 20);
/// One period of the departure (`l2` false) or the arrival (`l2` true) orbit.
LowThrustPath low_thrust_orbit_path(const LowThrustTransferProblem& problem, bool l2,
                                    int samples = 200);

}  // namespace targetkit::targeting
