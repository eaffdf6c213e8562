#pragma once
/// @file Trans-Earth injection (TEI) from lunar orbit, the Orion case of Scarritt, Marchand &
/// Weeks (sec. IV.A, impulsive): a three-burn departure (TEI-1, TEI-2, TEI-3) from a fixed
/// lunar-orbit state to entry-interface targets, with a ΔV-sum limit, in the Sun-Earth-Moon
/// point-mass ephemeris model. This header holds the mission description, the patched-conic
/// initial-guess generator, the problem builder and the report (burn table, trajectory).
#include <memory>
#include <string>
#include <vector>

#include "targetkit/core/body.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/result.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/propagation/integrator.hpp"
#include "targetkit/targeting/entry_interface_constraint.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting {

/// Short mission description from which the whole problem is built.
struct TeiMission {
  Epoch epoch;                             ///< epoch of the initial state
  Vec6 initial_state_moon = Vec6::Zero();  ///< Moon-centred ICRF state [m, m/s]
  double initial_mass_kg = 20339.9;
  double isp_s = 326.0;  ///< for the impulsive mass feed-forward (0: mass constant)
  // Guess-generator inputs.
  double tei1_delay_s = 1200.0;   ///< rough TEI-1 ignition time after the epoch [s]
  double tei1_search_s = 3600.0;  ///< the ignition time is searched within +- this [s]
  double intermediate_apoapsis_radius_m = 20000e3;  ///< Moon-centred apoapsis after TEI-1
  /// Also try 0.5, 0.75, 1.5 and 2 times that apoapsis radius and keep the cheapest.
  bool search_apoapsis = true;
  double return_tof_s = 3.5 * 86400.0;     ///< rough TEI-3 to entry time of flight [s]
  double departure_leg_s = 12.0 * 3600.0;  ///< time on the Moon-centred departure hyperbola
  int lunar_arc_points = 2;                ///< interior patch points per lunar-orbit arc
  int departure_points = 2;                ///< patch points on the departure hyperbola
  int return_points = 3;                   ///< patch points on the Earth-centred return conic
  // Targets.
  EntryTargets entry;
  double max_delta_v_sum_mps = 1400.0;
  // Model and solver.
  /// Propagation centre: Moon (default; keeps the integrator error control tight on the
  /// low lunar orbit and the flyby) or Earth.
  Body central = Body::Moon;
  bool sun = true;  ///< include the Sun as a third body
  /// Node spacing of the Hermite cache of the ephemeris over [epoch - 2 d, epoch + 20 d]
  /// (ephemeris/hermite_cache.hpp); 0 evaluates the given ephemeris directly.
  double ephemeris_cache_step_s = 900.0;
  propagation::IntegratorOptions integrator = {1e-12, 1e-7, 0.0, 0.0, 1000000, false};
  TargeterOptions targeter = default_targeter_options();
  static TargeterOptions default_targeter_options();
};

/// The patched-conic estimate and the patch points made from it.
struct TeiGuess {
  std::vector<PatchPoint> points;  ///< in the propagation frame (see TeiMission::central)
  int tei_index[3] = {0, 0, 0};    ///< patch-point indices of TEI-1, TEI-2, TEI-3
  double tei1_delay_s = 0.0;       ///< chosen TEI-1 ignition time after the epoch
  double return_tof_s = 0.0;       ///< TEI-3 to entry
  Vec3 v_infinity = Vec3::Zero();  ///< Moon-relative departure asymptote velocity [m/s]
  double conic_delta_v_mps[3] = {0.0, 0.0, 0.0};
  double entry_latitude_rad = 0.0;
};

/// Builds the initial guess (method in docs/methods-targeting.md, "Initial guess"):
/// 1. TEI-1: horizontal burn raising the apoapsis to intermediate_apoapsis_radius_m;
///    coast half a period to the apoapsis, where TEI-2 happens.
/// 2. Return conic: Earth-centred Lambert arc from the Moon's centre at TEI-3 to the entry
///    point (target altitude and longitude, free latitude) whose latitude and time of flight
///    are solved so that the arrival flight-path angle and azimuth equal the targets.
/// 3. Departure hyperbola: v_inf = v_Lambert - v_Moon; periapsis at the lunar-orbit radius in
///    the plane of the TEI-2 position and v_inf (Battin, hyperbolic asymptote relations).
/// 4. TEI-2 puts the spacecraft on the ellipse from its position to that periapsis; TEI-3 is
///    the tangential burn there. TEI-3's epoch is iterated to a fixed point, and the TEI-1
///    ignition time is searched for the lowest conic ΔV sum.
/// Two-body conics (Moon, Earth) use the closed-form Kepler propagation.
/// @throws InputError if no geometry with a bound intermediate ellipse exists in the search
/// window or an input is out of range.
TeiGuess generate_tei_guess(const TeiMission& mission, const Ephemeris& ephemeris);

/// Everything needed to solve the TEI case.
struct TeiProblem {
  TeiMission mission;
  std::shared_ptr<const Ephemeris> ephemeris;
  std::shared_ptr<const ArcPropagator> propagator;
  std::shared_ptr<TwoLevelTargeter> targeter;
  std::shared_ptr<const EntryInterfaceConstraint> entry;
  TeiGuess guess;
  /// State of the propagation origin relative to the Earth (zero for an Earth-centred model).
  BodyTrack origin_wrt_earth;
  /// State of the Moon relative to the propagation origin.
  BodyTrack moon;
};

/// Builds the ephemeris model, the targeter with its constraints (fixed initial state, ΔV
/// sum, entry interface) and the guess. @throws InputError for an invalid mission.
TeiProblem build_tei_problem(const TeiMission& mission, std::shared_ptr<const Ephemeris> ephemeris);

/// The solve result with maneuvers (ignition epoch, ΔV in ICRF and in the Moon-relative VNB
/// axes of the pre-burn state, magnitude, propellant), the constraint records and the
/// trajectory table (`samples_per_arc` rows per arc; columns in docs/methods-targeting.md).
SolveResult tei_report(const TeiProblem& problem, const TargeterResult& solved,
                       int samples_per_arc = 40);

/// Copies patch points and shifts their free positions and epochs by seeded perturbations: a
/// uniformly random direction (rejection-sampled in the unit ball) times a magnitude uniform in
/// [0, max_position_m], and an epoch shift uniform in [-max_epoch_s, max_epoch_s]. Held
/// components (the fixed initial point) are untouched. Used by the robustness study.
std::vector<PatchPoint> perturb_patch_points(const std::vector<PatchPoint>& points, unsigned seed,
                                             double max_position_m, double max_epoch_s);

}  // namespace targetkit::targeting
