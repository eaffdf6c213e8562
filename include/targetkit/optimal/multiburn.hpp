#pragma once
/// @file OPBURN: optimal multiple-burn transfers by primer-vector theory (McAdoo, Jezewski &
/// Dawkins, NASA TN D-7882, 1975). Full thrust or coast, n burns, thrust and Isp fixed, thrust
/// along the primer (eq 13). Unknowns alpha = (P, -Q, t1 ... t2n+1) at t0 (eq 46); the 2n+7
/// boundary conditions: final state (eq 2), H = 0 (eq 30), |lambda| = 1 (eq 31), primer
/// magnitude continuity across interior coasts (eq 37; eq 44 with the gravity-discontinuity
/// term on omega arcs), equal transversality at the start and end of every burn (eq 39).
/// Stages: costate estimation (eqs 47-59, Figure 1), the omega program (closed-form thrust
/// arcs, eqs 23-29), the inverse-square program (numerical thrust arcs with variational
/// equations); each is solved by the modified Newton/gradient iteration of eq A12 with the
/// penalty function of eq A1 for nonnegative arc durations.
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit::optimal {

/// Intended thrust direction at the start of a burn (OPBURN, STARTING ITERATES).
enum class BurnDirection { Posigrade, Retrograde, OrbitNormal, AntiNormal, Vector };
/// "posigrade", "retrograde", "orbit_normal", "anti_normal", "vector".
std::string to_string(BurnDirection direction);
/// @throws InputError naming the valid spellings.
BurnDirection burn_direction_from_string(const std::string& text);

/// Planner's estimate of one burn.
struct BurnEstimate {
  double ignition_s = 0.0;  ///< estimated engine-on time from t0 [s]
  double cutoff_s = 0.0;    ///< estimated engine-off time from t0 [s], > ignition_s
  BurnDirection direction = BurnDirection::Posigrade;
  Vec3 vector = Vec3::UnitX();  ///< inertial direction when direction == Vector
};

// States given as the paper's tables give them (Table I, Table IV: radius, right ascension,
// declination, speed, flight-path angle, azimuth) are core's SphericalState
// (core/elements.hpp, spherical_to_cartesian).

/// Program stages, run in the order given.
enum class Stage { CostateEstimate, Omega, InverseSquare };
/// "costate_estimate", "omega", "inverse_square".
std::string to_string(Stage stage);
/// @throws InputError naming the valid spellings.
Stage stage_from_string(const std::string& text);

/// Continuation in thrust (beyond the paper; its CONCLUSIONS, recommendation 3): the stage chain
/// is run at start_thrust_N, then the thrust is stepped to MultiburnProblem::thrust_N, each step
/// an inverse-square solve started from the previous solution with every burn's duration scaled
/// about its midpoint by the thrust ratio (equal propellant for equal dV). A failed step is
/// retried with half the step (in log thrust) until a step is below min_step_ratio.
struct ThrustContinuation {
  double start_thrust_N = 0.0;    ///< > 0, the thrust of the first (full-chain) solve
  double step_ratio = 0.85;       ///< first step: thrust multiplied (or divided) by this, (0, 1)
  double min_step_ratio = 0.995;  ///< give up when a step would change thrust by less
  int max_steps = 200;            ///< solves after the first
  /// The program of every step after the first: InverseSquare, or Omega to trace the omega
  /// solution (with MultiburnOptions::omega_segments, the segmented one) down to the thrust.
  Stage stage = Stage::InverseSquare;
};

/// One continuation solve.
struct ContinuationStep {
  double thrust_N = 0.0, thrust_to_weight = 0.0;  ///< T / (m0 g0)
  SolveStatus status = SolveStatus::NotConverged;
  int iterations = 0;
  double total_dv_mps = 0.0;
};

/// A multiburn transfer (SI). Arc indices: 0 = initial coast (t0..t1), 2i-1 = burn i,
/// 2i = coast after burn i, 2n = final coast.
struct MultiburnProblem {
  std::string name;
  double mu = 3.986004415e14;         ///< [m^3/s^2]
  double body_radius_m = 6378137.0;   ///< for altitudes only [m]
  Vec6 initial_state = Vec6::Zero();  ///< [R; V] at t0 [m, m/s], inertial
  Vec6 final_state = Vec6::Zero();    ///< target [R; V] reached at t2n+1 (eq 2)
  double thrust_N = 0.0;
  double isp_s = 0.0;
  double mass_kg = 0.0;                         ///< at t0
  double g0 = 9.80665;                          ///< for c = Isp g0 [m/s^2]
  std::vector<BurnEstimate> burns;              ///< n >= 1, in time order
  std::optional<double> final_time_estimate_s;  ///< t2n+1; default from the post-burn orbit
  std::vector<int> nonnegative_arcs;            ///< arcs kept >= 0 by the penalty of eq A1
  std::vector<Stage> stages = {Stage::CostateEstimate, Stage::Omega, Stage::InverseSquare};
  /// Starting costate at t0 (the paper's units, see MultiburnResult) instead of the estimate.
  std::optional<Vec6> initial_costate;
  /// Starting switch times t1..t2n+1 [s] with initial_costate (default: the burn estimates).
  std::vector<double> initial_switch_times_s;
  /// Reach thrust_N by continuation from another thrust (see ThrustContinuation).
  std::optional<ThrustContinuation> thrust_continuation;
};

/// Iteration settings.
struct MultiburnOptions {
  int max_iterations = 150;  ///< per stage (Jacobian evaluations)
  double tolerance = 1e-10;  ///< on max |f_i| in canonical units
  /// Initial gamma of eq A12 (W_x = I). After each step gamma follows the ratio of the actual to
  /// the predicted decrease of J' (Nielsen's gain-ratio rule); a fixed factor of 0.1 per
  /// accepted step walked the GEO transfer of Table V off to other revolutions.
  double gamma0 = 1e-4;
  /// Largest change of a switch time per iteration, in units of sqrt(|R0|^3/mu).
  double max_time_step = 0.3;
  double max_costate_step = 0.5;  ///< largest |delta lambda| per iteration (|lambda| = 1)
  /// Also try the step of eq A12 corrected by its geodesic acceleration (second order along
  /// curved valleys of J', estimated from the trial point) and take it where J' is lower
  /// (docs/methods-opburn.md, "Iteration"). false: the plain step only.
  bool geodesic_acceleration = true;
  /// Keep every burn and every interior coast nonnegative with the penalty of eq A1 (the
  /// paper's default); nonnegative_arcs adds the initial / final coasts.
  bool constrain_burns_and_interior_coasts = true;
  double direction_tolerance_rad = 0.6;  ///< costate estimation, Figure 1
  int estimation_max_iterations = 20;
  int penalty_k = 2501;    ///< eq A1, odd
  int penalty_j = 2;       ///< d = 10^j C, eq A13
  int omega_segments = 1;  ///< >1: segmented omega arcs (beyond the paper)
  /// When the inverse-square stage fails from a converged single-segment omega solution, the
  /// chain re-runs the omega program with this many segments from that solution and the
  /// inverse-square program from the result (beyond the paper; its CONCLUSIONS, recommendations
  /// 1 and 3). 0 disables the fallback; ignored when omega_segments > 1.
  int omega_fallback_segments = 16;
  double integration_tolerance = 1e-12;  ///< inverse-square thrust arcs (rel = abs)
  int samples_per_arc = 40;              ///< trajectory samples per arc (even)
  /// Called with one line per thrust-continuation solve (long runs); may be empty.
  std::function<void(const std::string&)> progress;
};

/// One burn of a solution.
struct BurnReport {
  double ignition_s = 0.0, cutoff_s = 0.0, duration_s = 0.0;
  double dv_mps = 0.0;  ///< c ln(m_start/m_end)
  double propellant_kg = 0.0;
  double inclination_change_deg = 0.0;  ///< osculating inclination after minus before
  Vec3 start_direction = Vec3::Zero();  ///< thrust unit vector at ignition (inertial)
};

/// Orbit of an interior coast (between burns).
struct OrbitReport {
  double perigee_altitude_km = 0.0, apogee_altitude_km = 0.0;
  double inclination_deg = 0.0;
};

/// One sample along the trajectory.
struct TrajectorySample {
  double t_s = 0.0;
  Vec6 x = Vec6::Zero();  ///< [m, m/s]
  double mass_kg = 0.0;
  double primer_magnitude = 0.0;  ///< |P| (costate normalized |lambda(t0)| = 1)
  /// S/lambda0 (eq 34 up to the costate scale): 0 at every switch, > 0 on burns, < 0 on coasts.
  double switching_function = 0.0;
  double hamiltonian = 0.0;  ///< H = h + (T/c) S (eq 32), canonical units; 0 on optimum
  bool thrusting = false;
};

/// Outcome of one stage.
struct StageReport {
  Stage stage = Stage::Omega;
  SolveResult solve;                   ///< status, iteration history
  std::vector<double> switch_times_s;  ///< t0 ... t2n+1
  /// lambda(t0) in the paper's units (length = body radius, time = sqrt(radius^3/mu)):
  /// |lambda| = 1 for the omega and inverse-square stages (eq 31); for the estimate |P(t1)| = 1
  /// as Figure 1 constructs it (the "initial estimate" columns of Tables II and V).
  Vec6 costate = Vec6::Zero();
  Vec6 costate_canonical = Vec6::Zero();  ///< lambda(t0), length |R0|, |lambda| = 1 (internal)
  std::vector<BurnReport> burns;
  std::vector<OrbitReport> intermediate_orbits;
  double total_dv_mps = 0.0;
  double max_boundary_error = 0.0;  ///< max |f_i| at the end, canonical
};

/// A coast the solution gives a negative duration (the initial or final coast, which the
/// penalty of eq A1 leaves free unless nonnegative_arcs names it): a final coast of -300 s means
/// the target state lies 300 s before the last cutoff on the orbit the vehicle is on after it.
struct NegativeCoast {
  int arc = 0;              ///< arc index (0 = initial coast, 2n = final coast)
  std::string name;         ///< "initial coast", "final coast", "coast 2" (after burn 2)
  double duration_s = 0.0;  ///< < 0
};

/// Result of solve_multiburn(). The costate lambda = (P, Pdot) is given at t0 with Pdot per
/// time unit sqrt(R_body^3/mu) and |lambda| = 1 (eq 31), as the paper's tables give it (Table
/// II's columns are reproduced in these units). Internally the solver works with length |R(t0)|.
struct MultiburnResult {
  SolveResult solve;  ///< of the whole chain (history of every stage)
  std::vector<StageReport> stages;
  std::vector<double> switch_times_s;  ///< of the last stage run
  Vec6 costate = Vec6::Zero();
  double length_unit_m = 0.0, time_unit_s = 0.0;
  std::vector<BurnReport> burns;
  std::vector<OrbitReport> intermediate_orbits;
  double total_dv_mps = 0.0;
  /// Along the last stage's trajectory, time increasing: the samples of a coast of negative
  /// duration (negative_coasts) are left out, the trajectory starts at the first burn's
  /// ignition for a negative initial coast and ends at the last cutoff for a negative final one.
  std::vector<TrajectorySample> samples;
  std::vector<NegativeCoast> negative_coasts;
  /// Smallest distance from the body's centre on the flown arcs (coasts of nonnegative duration
  /// in closed form, propagation::kepler_min_radius; burns over their samples) [m], and the arc
  /// where it occurs ("burn 1", "coast 1", "final coast", ...). Reported as the lower-bound
  /// constraint minimum_radius_m >= body_radius_m in solve.constraints. Infinity when no
  /// trajectory could be computed.
  double min_radius_m = std::numeric_limits<double>::infinity();
  std::string min_radius_arc;
  /// With a thrust continuation: every solve in order (the first is the stage chain); failed
  /// tries are listed too. The stages above are those of the last converged solve.
  std::vector<ContinuationStep> continuation;
};

/// Propellant the planner's burn estimates use at the problem's thrust (or at the continuation's
/// start thrust, where the chain starts) [kg]; solve_multiburn requires it below mass_kg.
double estimated_propellant_kg(const MultiburnProblem& problem);

/// Solves the multiburn problem through the stages it names.
/// @throws InputError for an invalid problem (message names the field, the valid range and the
/// value). Non-convergence is not an exception: status NotConverged with the history.
MultiburnResult solve_multiburn(const MultiburnProblem& problem,
                                const MultiburnOptions& options = {});

/// Impulsive two-burn bound between coplanar-node circular orbits of radii r1, r2 with a plane
/// change di split optimally between the two impulses (vis-viva, law of cosines).
/// @return total dv [m/s]; *first_split_deg receives the plane change of the first impulse.
double impulsive_hohmann_plane_change(double mu, double r1, double r2, double di_deg,
                                      double* first_split_deg = nullptr);

}  // namespace targetkit::optimal
