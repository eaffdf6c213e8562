#pragma once
/// @file The validated problem of each scenario kind as a public value (the Spec), and the
/// parse that makes it from the scenario: scenario → parse_*() → Spec → the kind's solve. The
/// values are the solvers' own problem and option types where they have one, with the library's
/// defaults for the keys left out. Scenario keys: docs/scenarios.md. Every parse_* reads the
/// keys it knows and throws InputError (file, line, key) for bad input; load_scenario then
/// rejects any key nobody read.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/epoch.hpp"
#include "targetkit/descent/problem.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/optimal/multiburn.hpp"
#include "targetkit/propagation/chosen_model.hpp"
#include "targetkit/propagation/cr3bp_families.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/monte_carlo.hpp"
#include "targetkit/targeting/custom_problem.hpp"
#include "targetkit/targeting/dro_mission.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"
#include "targetkit/targeting/optimization/dro_optimization.hpp"
#include "targetkit/targeting/tei.hpp"

namespace targetkit::io {

// ---- multiburn_optimization ------------------------------------------------------------------
struct MultiburnSpec {
  optimal::MultiburnProblem problem;
  optimal::MultiburnOptions options;
  Epoch epoch;  ///< t = 0 of the maneuvers' epochs
};
MultiburnSpec parse_multiburn(const ScenarioNode& root, const Epoch& epoch);

// ---- periodic_orbit --------------------------------------------------------------------------
struct PeriodicOrbitSpec {
  dynamics::Cr3bpSystem system;
  /// Which member; the library's FamilyMemberRequest defaults for occurrence, samples and the
  /// corrector (tolerance from tolerance_nd).
  propagation::FamilyMemberRequest request;
  std::string fixed_key;  ///< the scenario key that gave request.value (x0_nd, jacobi_constant..)
  Epoch epoch;  ///< the scenario's epoch (J2000 when it has none): t = 0 of trajectory.oem
};
PeriodicOrbitSpec parse_periodic_orbit(const ScenarioNode& root, const Epoch& epoch);

// ---- propagate -------------------------------------------------------------------------------
struct PropagateSpec {
  /// The force model; for the ephemeris model its ephemeris is wrapped in a Hermite cache over
  /// the flight and a day on either side unless model.ephemeris_cache_step_s is 0.
  propagation::ModelChoice model;
  std::vector<propagation::EventChoice> events;  ///< in the scenario's order
  /// A named CR3BP system (rows in SI from its l*, t*), or empty: a CR3BP given by mu alone,
  /// whose rows stay nondimensional.
  std::string cr3bp_system;
  Epoch epoch;             ///< t = 0 (the ephemeris model's epoch)
  Vec6 x0 = Vec6::Zero();  ///< SI, inertial axes (the CR3BP: nondimensional, rotating)
  double duration = 0.0;   ///< s (the CR3BP: nondimensional)
  bool stm = false;
  int samples = 200;  ///< intervals: samples + 1 rows
  propagation::IntegratorOptions integrator;
};
PropagateSpec parse_propagate(const ScenarioNode& root, const Epoch& epoch);

// ---- powered_descent -------------------------------------------------------------------------
struct PoweredDescentSpec {
  descent::DescentProblem problem;
  int samples = 201;  ///< trajectory samples over the time of flight
};
PoweredDescentSpec parse_powered_descent(const ScenarioNode& root);

// ---- landing_simulation, landing_monte_carlo -------------------------------------------------
struct LandingSpec {
  sim::LandingConfig config;
  bool divert = false;
  /// Touchdown acceptance [m, m/s]; defaults: the library's Monte Carlo tolerances.
  double position_tol = sim::MonteCarloOptions{}.position_tolerance_m;
  double velocity_tol = sim::MonteCarloOptions{}.velocity_tolerance_mps;
  double mass_kg = 0.0, isp_s = 0.0;
  bool gravity_model = false;  ///< guidance.gravity: model (g_o = GM/R^2)
  bool bounded = false;        ///< vehicle.min_thrust_accel_mps2 given: bounded guidance law
  bool warm_start = false;     ///< guidance.warm_start: each call from the previous solution
  /// The scenario's `epoch` (t = 0 of the flight), when it has one: it places the simulation's
  /// frame in the ICRF for trajectory.oem (none: no OEM).
  std::optional<Epoch> epoch;
  // Monte Carlo only
  sim::MonteCarloOptions mc;
  std::size_t plot_runs = 100;
};
/// The landing_simulation kind's problem (the Monte Carlo fields keep their defaults).
LandingSpec parse_landing_simulation(const ScenarioNode& root);
/// The landing_monte_carlo kind's problem: the landing plus the monte_carlo block.
LandingSpec parse_landing_monte_carlo(const ScenarioNode& root);

// ---- two_level_targeter ----------------------------------------------------------------------
/// case trans_earth_injection.
struct TeiSpec {
  targeting::TeiMission mission;
  int samples_per_arc = 40;
  std::shared_ptr<const Ephemeris> ephemeris;
};
TeiSpec parse_trans_earth_injection(const ScenarioNode& root, const Epoch& epoch);

/// case l1_l2_low_thrust.
struct LowThrustSpec {
  targeting::LowThrustTransferOptions options;
  int samples_per_arc = 20;
};
LowThrustSpec parse_l1_l2_low_thrust(const ScenarioNode& root, const Epoch& epoch);

/// case dro_mission.
struct DroMissionSpec {
  targeting::DroMissionOptions options;
  std::optional<targeting::DroContinuationOptions> continuation;
  /// The `optimization:` block (SI options; targeting/optimization/dro_optimization.hpp).
  std::optional<targeting::DroOptimizationSpec> optimization;
  int samples_per_arc = 20;
};
DroMissionSpec parse_dro_mission(const ScenarioNode& root, const Epoch& epoch);

/// case custom.
struct CustomTargetingSpec {
  targeting::CustomProblemSpec problem;
  double epoch_tdb_s = 0.0;  ///< t = 0 of the reports (0 when the scenario has no epoch)
  int samples_per_arc = 40;
};
CustomTargetingSpec parse_custom_targeting(const ScenarioNode& root, const Epoch& epoch);

}  // namespace targetkit::io
