#pragma once
/// @file Translunar distant-retrograde-orbit mission like Exploration Mission 1 in the
/// Earth-Moon CR3BP (York & Howell, "Translunar Finite Burn Mission", Table 2, eq. 42):
///  1. the impulsive reference, generated from a short mission description: a DRO from
///     `periodic_orbit`; the DRO insertion (DRI) at a DRO phase, tangential to the orbit, whose
///     backward arc has its perilune at the flyby altitude (the outbound powered flyby, OPF);
///     from the OPF the arc back to a perigee at the trans-lunar-injection altitude, the
///     departure patch point some hours after it; the coast on the DRO to the mirror phase, and
///     the return leg (DRO departure DRD, return powered flyby RPF, return to the Earth's
///     vicinity) as the mirror image of the outbound leg under the CR3BP's symmetry
///     (x, y, z, ẋ, ẏ, ż, t) -> (x, -y, z, -ẋ, ẏ, -ż, -t). The DRI phase is the one of smallest
///     total ΔV on a grid. The two-level targeter (impulsive maneuvers at OPF, DRI, DRD, RPF)
///     then converges the sampled patch points with the mission's constraints.
///  2. the finite-burn guess: OPF, DRI, DRD and RPF become split arcs with γ = 0.45π, α and β
///     along each impulse, burn durations from the rocket equation with m⁺ = 1 (eq. 42), v⁺
///     replaced by v⁻; solved by the same targeter with apse (eq. 33) and altitude-with-slack
///     (eq. 35) constraints at OPF and RPF, the initial state fixed, the final position fixed and
///     the final velocity free.
/// Both problems are `CustomProblemSpec` values (the user-posed form of custom_problem.hpp):
/// one targeter, one report, one file form. Nondimensional CR3BP units inside (mass in units
/// of the initial mass).
#include <functional>
#include <string>
#include <vector>

#include "targetkit/core/constants.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/targeting/custom_problem.hpp"

namespace targetkit::targeting {

/// The mission description and the generator's choices.
struct DroMissionOptions {
  /// Table 2: l* = 384,400 km, t* = 4.3424798440226 d, mu = 0.012150586550569.
  dynamics::Cr3bpSystem system{"earth-moon (York & Howell Table 2)", 0.012150586550569, 384400e3,
                               4.3424798440226 * 86400.0};
  double mass_kg = 25000.0;
  double isp_s = 316.0;
  double thrust_n = 26700.0;  ///< T_max
  double g0_mps2 = constants::kG0;
  /// Epoch of t = 0 in the reports [TDB s since J2000] (the CR3BP itself has none).
  double epoch_tdb_s = 0.0;
  /// The DRO: its x-axis crossing beyond the Moon, distance from the Moon's centre [km].
  double dro_x_km = 70000.0;
  double flyby_altitude_km = 100.0;    ///< OPF and RPF perilune altitude (Moon radius 1737.4 km)
  double tli_altitude_km = 185.0;      ///< perigee altitude of the outbound arc (TLI)
  double departure_delay_days = 0.25;  ///< departure patch point this long after the perigee
  int dri_phases = 48;                 ///< DRO phases tried for the DRI (grid over one period)
  double max_leg_days = 12.0;          ///< longest DRI -> OPF and OPF -> perigee arcs searched
  int dro_extra_revolutions = 0;       ///< whole DRO revolutions added to the DRI -> DRD coast
  /// Arcs of each leg of the patch-point discretization.
  int outbound_arcs = 6;                         ///< departure -> OPF
  int transfer_arcs = 6;                         ///< OPF -> DRI
  int dro_arcs = 6;                              ///< DRI -> DRD (per half revolution)
  double initial_gamma = 0.45 * constants::kPi;  ///< throttle angle of the finite-burn guess
  /// Apse tolerance as a flight-path angle (the row holds sin γ_fpa |ρ||v|) [deg].
  double apse_tolerance_deg = 0.001;
  TargeterOptions targeter = default_targeter_options();
  propagation::IntegratorOptions integrator = propagation::tight_integrator_options();
  /// The finite-burn mission's polish until its re-flight closes (reflight_polish.hpp); the
  /// mission's iterations and burns are reported from its solve at the paper's tolerances, and
  /// the continuation starts from that answer, not the polished one.
  PolishOptions polish = default_polish_options();
  /// Position tolerance 1e-8 and velocity tolerance 1e-6 (nondimensional, York & Howell).
  static TargeterOptions default_targeter_options();
  /// Enabled; continuity tolerances 1e-13, 1e-14, 4e-15 in turn; DOP853 at 1e-13 with steps
  /// from the state alone; criterion 1e-8 position, 1e-6 velocity.
  static PolishOptions default_polish_options();
};

/// Indices of the mission's events among the patch points.
struct DroMissionEvents {
  int opf = 0, dri = 0, drd = 0, rpf = 0;
};

/// The generated impulsive reference before and after the targeter.
struct DroImpulsiveReference {
  propagation::PeriodicOrbit dro;
  double dri_phase = 0.0;         ///< DRI position on the DRO, fraction of the period from x0
  double dri_scale = 0.0;         ///< v⁻ = dri_scale v_DRO at the DRI
  double opf_angle = 0.0;         ///< perilune angle about the Moon from +x [rad]
  double transfer_time = 0.0;     ///< OPF -> DRI [t*]
  double outbound_time = 0.0;     ///< perigee -> OPF [t*]
  double dro_coast_time = 0.0;    ///< DRI -> DRD [t*]
  int phases_feasible = 0;        ///< DRI phases of the grid with both shots solved
  Vec6 departure = Vec6::Zero();  ///< fixed initial state (P0)
  DroMissionEvents events;
  CustomProblemSpec spec;  ///< the impulsive problem (guess = the generated points)
};

/// Checks the options. @throws InputError naming the option.
void validate(const DroMissionOptions& options);

/// Generates the impulsive reference problem (no solve). @throws InputError for invalid
/// options; NumericalError if the DRO, or every DRI phase's shots, fail.
DroImpulsiveReference build_dro_reference(const DroMissionOptions& options);

/// The finite-burn problem from an impulsive answer (York & Howell eq. 42, m⁺ = 1): the
/// impulsive problem's constraints, the four maneuvers as split arcs on the engine "main".
/// @throws InputError if `impulsive` does not have the four maneuvers of `events`.
CustomProblemSpec dro_finite_burn_problem(const DroMissionOptions& options,
                                          const CustomProblemSpec& impulsive_problem,
                                          const std::vector<PatchPoint>& impulsive,
                                          const DroMissionEvents& events);

/// Sets every burn's engine of `points` to T_max, Isp (nondimensional, initial mass m0).
void set_dro_engine(const DroMissionOptions& options, double thrust_n, double isp_s,
                    std::vector<PatchPoint>& points);

/// Lowest altitudes above the Moon's and the Earth's mean radii over a design's trajectory
/// samples (`samples_per_arc` per arc, patch points included: an upper bound of the true
/// minimum) [km]; negative: through the body.
struct DroAltitudes {
  double moon_km = 0.0;
  double earth_km = 0.0;
};
DroAltitudes dro_min_altitudes(const DroMissionOptions& options, const ArcPropagator& propagator,
                               const std::vector<PatchPoint>& points, int samples_per_arc = 50);

/// Thrust and Isp continuation of the finite-burn mission (York & Howell, "Thrust Parameter
/// Continuation", then past it): Isp steps at the mission's thrust, then T_max lowered with
/// automatic step control. Before each solve the secant predictor extrapolates the last two
/// members in ln T_max where they share a discretization; otherwise a predictor keeps each burn's
/// impulse T·Δt (the same ΔV) at the new T_max: it raises γ where the new T_max allows, lengthens
/// the burns, turns a split arc whose burn would pass `split_fill` of its arc into a thrust arc and
/// carries the rest of the burn into the next arc (coast -> split -> thrust). A step that does not
/// converge within `max_iterations` is halved. Before each step the burns' arcs are refined by
/// exact patch-point insertion: a split arc whose burn passes half its arc is cut at the burn end
/// (a thrust arc and a coast arc), a burn over which the velocity turns by more than
/// `max_burn_turn_deg` is halved (two arcs, two directions). Below `smallest_step` every burn is
/// halved and the step retried, up to `max_refinements` times; then the continuation stops and
/// says why.
struct DroContinuationOptions {
  /// Axes the burn angles are held in along the family: Model (rotating, the paper's), or Vnb
  /// about the Moon (velocity-normal-binormal of the Moon-relative state: a long burn through a
  /// flyby keeps its angle to the velocity). The mission's burns are converted at the start
  /// (same direction at ignition) and re-converged.
  dynamics::ThrustAxes burn_axes = dynamics::ThrustAxes::Vnb;
  /// Keep the OPF and RPF apse rows along the family (the burns then start at their perilunes,
  /// which stay the closest approaches at 100 km or more).
  bool keep_apse = true;
  /// Level I designs v⁺ at every burn start along the family (York & Howell eq. 8), not only at
  /// the points the continuation inserts.
  bool velocity_design = false;
  std::vector<double> isp_s = {500, 1000, 1500, 2000, 2500, 3000};
  double thrust_milestone_n = 75.0;  ///< reached exactly on the way down
  double thrust_floor_n = 10.0;      ///< the continuation's aim below the milestone
  double first_step = 0.3;           ///< first relative thrust step 1 - T_{j+1}/T_j
  double largest_step = 0.5;
  double smallest_step = 0.001;
  int max_iterations = 15;  ///< global iterations of one member (the paper's 15)
  double split_fill = 0.9;  ///< largest share of its arc a split arc's burn may take
  /// A burn over which the velocity turns by more than this is halved by a patch point before
  /// the next step (each half then has its own direction) [deg].
  double max_burn_turn_deg = 180.0;
  /// Rounds of halving every burn at one thrust before the continuation stops.
  int max_refinements = 3;
  /// Shortest arc a cut may leave inside a burn [h] (a thrust arc varies only its angles in
  /// Level I: a short one cannot take up a position error).
  double min_burn_arc_hours = 2.0;
  /// Predict each thrust member by extrapolating the last two members linearly in ln T_max
  /// (every patch point and burn variable), where both have the same discretization; else (and
  /// when false) by the impulse-keeping predictor.
  bool secant_predictor = true;
  int max_members = 300;
  int max_patch_points = 200;
};

/// One converged member of the family.
struct DroFamilyMember {
  double thrust_n = 0.0;
  double isp_s = 0.0;
  int iterations = 0;
  double propellant_kg = 0.0;
  double retained_fraction = 0.0;  ///< m_final / m0
  int coast_arcs = 0, split_arcs = 0, thrust_arcs = 0;
  /// Lowest altitudes above the Moon and the Earth over the member's trajectory samples (50 per
  /// arc, patch points included: an upper bound of the true minimum) [km]; negative: through
  /// the body.
  double min_moon_altitude_km = 0.0;
  double min_earth_altitude_km = 0.0;
  std::vector<std::string> repairs;  ///< what the continuation changed to reach this member
  int failed_attempts = 0;           ///< solves that did not converge before this one
  std::vector<PatchPoint> points;
};

struct DroContinuation {
  std::vector<DroFamilyMember> members;  ///< in order; members[0] is the starting mission
  bool reached_milestone = false;
  double lowest_thrust_n = 0.0;
  std::string stop_reason;
  CustomProblemSpec problem;  ///< the continuation's constraints (last member's numbering)
};

/// The continuation's problem from the finite-burn mission: its constraints (fixed initial state
/// and final position, minimum altitudes at OPF and RPF), with the apse rows if `keep_apse`
/// (else a long burn need not start at its perilune, as the paper's continuation, which lists
/// only continuity and the boundary positions).
CustomProblemSpec dro_continuation_problem(const CustomProblemSpec& finite, bool keep_apse);

/// Runs the continuation from the converged `start` (T = options.thrust_n, Isp = options.isp_s).
/// `progress` (may be empty) receives one status line per attempt.
DroContinuation continue_dro_mission(const DroMissionOptions& options,
                                     const CustomProblemSpec& finite,
                                     const std::vector<PatchPoint>& start,
                                     const DroContinuationOptions& continuation,
                                     const std::function<void(const std::string&)>& progress = {});

}  // namespace targetkit::targeting
