#pragma once
/// @file A targeting problem written by the user rather than a named case: the model, the
/// patch points with their freedoms and maneuvers, and constraints by name from the library
/// (what GMAT's Target/Vary/Achieve or an Astrogator sequence says, in patch-point form).
/// The scenario keys are in docs/methods-targeting.md, "Targeting problems of your own"; the
/// io layer parses them into a CustomProblemSpec, solve_custom_problem() runs the two-level
/// targeter and re-flies the answer, custom_problem_report() builds the result.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/body.hpp"
#include "targetkit/core/result.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"
#include "targetkit/propagation/integrator.hpp"
#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/entry_interface_constraint.hpp"
#include "targetkit/targeting/reflight_polish.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting {

/// The dynamical model of a user-posed problem.
struct CustomModelSpec {
  enum class Type {
    TwoBody,    ///< point mass of `central` (SI, inertial axes)
    TwoBodyJ2,  ///< point mass + J2 of `central` about the ICRF z axis
    Cr3bp,      ///< circular restricted three-body problem `system` (nondimensional, rotating)
    Ephemeris   ///< Sun-Earth-Moon point masses on `ephemeris`, centred on `central` (SI, ICRF)
  };
  Type type = Type::TwoBody;
  Body central = Body::Earth;
  dynamics::Cr3bpSystem system = dynamics::earth_moon();
  /// Ephemeris type: the source ephemeris, the Sun as a third body, and the node spacing of the
  /// Hermite cache over the patch points' span +- 2 days (0: the source directly).
  std::shared_ptr<const Ephemeris> ephemeris;
  bool sun = true;
  double ephemeris_cache_step_s = HermiteEphemerisCache::kDefaultStep;
  /// Patch-point time at the scenario's epoch: 0, except for the Ephemeris type, whose
  /// patch-point epochs are TDB seconds since J2000 (the epoch's TDB seconds).
  double time_origin = 0.0;
  propagation::IntegratorOptions integrator = {1e-12, 1e-6, 0.0, 0.0, 1000000, false};
};

/// One constraint by name, in the propagator's units (SI for two-body; nondimensional for the
/// CR3BP).
struct CustomConstraintSpec {
  enum class Type {
    FixedVelocity,    ///< v⁺ (or v⁻) of `point` equals `velocity`
    Apse,             ///< `point` is an apse with respect to the central body (P2 for the CR3BP)
    MinimumAltitude,  ///< |r - r_body| >= body radius + `value` at `point` (with a slack)
    DeltaVSum,        ///< ΣΔV <= `value`
    Propellant,       ///< propellant <= `value` (finite burns)
    EpochBounds,      ///< `lower` <= t_point <= `upper`
    EntryInterface    ///< `entry` targets at `point` (Ephemeris model)
  };
  Type type = Type::DeltaVSum;
  int point = 0;
  Vec3 velocity = Vec3::Zero();
  bool outgoing = true;
  double value = 0.0;
  std::optional<double> lower, upper;
  /// In the row's own units; for MinimumAltitude a distance (converted to the row's units).
  double tolerance = 0.0;
  EntryTargets entry;  ///< EntryInterface (with its own tolerances)
};

/// The whole problem.
struct CustomProblemSpec {
  CustomModelSpec model;
  /// Patch points in the propagator's frame and units; their freedom flags, maneuvers and burns
  /// as the targeter reads them. mass (P0) > 0 when a burn is present or isp_s > 0.
  std::vector<PatchPoint> points;
  std::vector<CustomConstraintSpec> constraints;
  TargeterOptions targeter;
  /// Kilograms per unit of the propagator's mass (the initial mass in the CR3BP, 1 otherwise).
  double mass_unit_kg = 1.0;
  /// After a converged solve, the polish until the re-flight closes (reflight_polish.hpp;
  /// disabled by default; tolerances in the propagator's units).
  PolishOptions polish;
};

/// The answer and its independent check.
struct CustomSolution {
  TargeterResult solved;
  ContinuousFlight reflight;  ///< one continuous propagation through the answer
  PolishResult polish;        ///< when spec.polish is enabled and the solve converged
  std::string model_description;
  std::shared_ptr<const ArcPropagator> propagator;  ///< the model that flew it
};

/// The targeter of a problem: its propagator and every constraint (`description` receives the
/// model's description). @throws InputError for an invalid constraint.
TwoLevelTargeter make_custom_targeter(const CustomProblemSpec& spec,
                                      std::string* description = nullptr);

/// Builds the propagator and the constraints, solves, re-flies; polishes when spec.polish is
/// enabled (the model's integrator, the Level I position and velocity-continuity tolerances
/// and every fixed-velocity constraint's tolerance replaced by the polish's).
/// @throws InputError for an invalid problem (naming the point or the constraint).
CustomSolution solve_custom_problem(const CustomProblemSpec& spec);

/// Constraint records of a CR3BP solve in SI: the targeter writes them in the model's units
/// under their SI names; by the name's unit suffix, `_mps` is multiplied by l*/t*, `_m2ps`
/// by l*²/t*, `_km` by l* (the record holds model length / 1000), `_s` by t*, `_kg` by the mass
/// unit.
void dimensionalize_cr3bp_records(std::vector<ConstraintRecord>& records,
                                  const dynamics::Cr3bpSystem& system, double mass_unit_kg);

/// Status, history, constraint records (in SI), one maneuver record per impulsive maneuver (ΔV in
/// the model axes, propellant from the targeter's impulsive Isp) or finite burn (duration, ṁΔt,
/// rocket-equation ΔV, engine, direction at ignition in the model axes) and the trajectory table
/// (`t_s, arc, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps, mass_kg, thrusting`; nondimensional
/// columns `*_nd` for the CR3BP).
SolveResult custom_problem_report(const CustomProblemSpec& spec, const CustomSolution& solution,
                                  double epoch_tdb_s, int samples_per_arc);

}  // namespace targetkit::targeting
