// Each problem kind's spec mapping: a small scenario text → the public Spec value
// (io/kind_specs.hpp). The expected values are the texts' own numbers (converted to SI where
// the key's unit says so), and each test checks one key left out against the library's own
// default option object, so a default copied into the loader would be caught when the library's
// changes.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace {

using namespace targetkit;
using io::ScenarioDocument;

constexpr double kDeg = constants::kPi / 180.0;

/// The scenario text as load_scenario would hand it to the kind (its common keys read).
struct Parsed {
  ScenarioDocument doc;
  Epoch epoch;
  [[nodiscard]] io::ScenarioNode root() const { return doc.root(); }
};
Parsed parse(const std::string& text) {
  Parsed p{ScenarioDocument::parse(text, "spec.yaml", {}), {}};
  const auto root = p.doc.root();
  root.accept({"name", "problem"});
  p.epoch = root.has("epoch") ? root.epoch("epoch") : Epoch::from_tdb_seconds(0.0);
  return p;
}

TEST(KindSpecs, MultiburnOptimization) {
  const auto p = parse(R"(name: mb
problem: multiburn_optimization
epoch: 2000-01-01T12:00:00 TDB
initial_state: {position_m: [7000000, 0, 0], velocity_mps: [0, 7546, 0]}
final_state: {radius_m: 42164000, right_ascension_deg: 180, speed_mps: 3075, azimuth_deg: 61}
vehicle: {thrust_N: 44482, isp_s: 420, mass_kg: 45360}
burns:
  - {ignition_estimate_s: 100, cutoff_estimate_s: 400}
  - {ignition_estimate_s: 19000, cutoff_estimate_s: 19100, direction: orbit_normal}
constraints: {final_coast_nonnegative: true}
stages: [omega, inverse_square]
thrust_continuation: {start_thrust_N: 133447, stage: omega}
options: {max_iterations: 321, omega_segments: 4}
)");
  const auto s = io::parse_multiburn(p.root(), p.epoch);
  const optimal::MultiburnProblem dp;
  const optimal::MultiburnOptions dopt;
  const auto& pb = s.problem;
  EXPECT_EQ(pb.mu, dp.mu);  // no central_body block: the library's Earth
  EXPECT_EQ(pb.body_radius_m, dp.body_radius_m);
  EXPECT_EQ(pb.initial_state, (Vec6() << 7000000, 0, 0, 0, 7546, 0).finished());
  // radius 42164 km at right ascension 180 deg: on the -x axis; speed 3075 m/s, azimuth 61 deg
  EXPECT_NEAR(pb.final_state[0], -42164000.0, 1e-6);
  EXPECT_NEAR(pb.final_state.tail<3>().norm(), 3075.0, 1e-9);
  EXPECT_NEAR(pb.final_state[5], 3075.0 * std::cos(61.0 * kDeg), 1e-9);  // north component
  EXPECT_EQ(pb.thrust_N, 44482.0);
  EXPECT_EQ(pb.isp_s, 420.0);
  EXPECT_EQ(pb.mass_kg, 45360.0);
  ASSERT_EQ(pb.burns.size(), 2U);
  EXPECT_EQ(pb.burns[0].ignition_s, 100.0);
  EXPECT_EQ(pb.burns[0].cutoff_s, 400.0);
  EXPECT_EQ(pb.burns[0].direction, optimal::BurnEstimate{}.direction);  // posigrade by default
  EXPECT_EQ(pb.burns[1].direction, optimal::BurnDirection::OrbitNormal);
  EXPECT_EQ(pb.nonnegative_arcs, std::vector<int>{4});  // 2n = 4: the final coast
  EXPECT_EQ(pb.stages, (std::vector{optimal::Stage::Omega, optimal::Stage::InverseSquare}));
  ASSERT_TRUE(pb.thrust_continuation.has_value());
  EXPECT_EQ(pb.thrust_continuation->start_thrust_N, 133447.0);
  EXPECT_EQ(pb.thrust_continuation->stage, optimal::Stage::Omega);
  EXPECT_EQ(pb.thrust_continuation->step_ratio, optimal::ThrustContinuation{}.step_ratio);
  EXPECT_EQ(s.options.max_iterations, 321);
  EXPECT_EQ(s.options.omega_segments, 4);
  EXPECT_EQ(s.options.tolerance, dopt.tolerance);  // left out: the library's
  EXPECT_EQ(s.options.penalty_k, dopt.penalty_k);
  EXPECT_EQ(s.epoch, p.epoch);
}

TEST(KindSpecs, PeriodicOrbit) {
  const auto p = parse(R"(name: halo
problem: periodic_orbit
system: earth-moon
family: halo
libration_point: L2
branch: southern
jacobi_constant: 3.05
occurrence: 2
samples: 123
)");
  const auto s = io::parse_periodic_orbit(p.root(), p.epoch);
  const auto& q = s.request;
  EXPECT_EQ(s.system.mu, dynamics::cr3bp_system("earth-moon").mu);
  EXPECT_EQ(q.family, propagation::OrbitFamily::Halo);
  EXPECT_EQ(q.point, propagation::LibrationPoint::L2);
  EXPECT_EQ(q.branch, propagation::HaloBranch::Southern);
  EXPECT_EQ(q.fixed, propagation::FixedQuantity::Jacobi);
  EXPECT_EQ(s.fixed_key, "jacobi_constant");
  EXPECT_EQ(q.value, 3.05);
  EXPECT_EQ(q.occurrence, 2);
  EXPECT_EQ(q.samples, 123);
  const propagation::CorrectorOptions dc;
  EXPECT_EQ(q.corrector.tolerance, dc.tolerance);  // tolerance_nd left out
  EXPECT_EQ(q.corrector.max_iterations, dc.max_iterations);
  const auto r = parse(
      "name: d\nproblem: periodic_orbit\nsystem: earth-moon\nfamily: dro\n"
      "x0_nd: 1.1\ntolerance_nd: 1.0e-9\n");
  const auto t = io::parse_periodic_orbit(r.root(), r.epoch);
  EXPECT_EQ(t.request.family, propagation::OrbitFamily::Dro);
  EXPECT_EQ(t.request.fixed, propagation::FixedQuantity::X0);
  EXPECT_EQ(t.request.value, 1.1);
  EXPECT_EQ(t.request.corrector.tolerance, 1e-9);
  // occurrence and samples left out: the library's request
  EXPECT_EQ(t.request.occurrence, propagation::FamilyMemberRequest{}.occurrence);
  EXPECT_EQ(t.request.samples, propagation::FamilyMemberRequest{}.samples);
}

TEST(KindSpecs, PoweredDescent) {
  const auto p = parse(R"(name: pd
problem: powered_descent
initial_state: {position_m: [-21000, 3000, 6000], velocity_mps: [330, -80, -110]}
target: {position_m: [0, 0, 100], velocity_mps: [0, 0, -5], constrain_position: true}
gravity_mps2: 1.62
thrust_accel_mps2: 4.5
samples: 51
)");
  const auto s = io::parse_powered_descent(p.root());
  EXPECT_EQ(s.problem.position, Vec3(-21000, 3000, 6000));
  EXPECT_EQ(s.problem.velocity, Vec3(330, -80, -110));
  EXPECT_EQ(s.problem.target_position, Vec3(0, 0, 100));
  EXPECT_EQ(s.problem.target_velocity, Vec3(0, 0, -5));
  EXPECT_EQ(s.problem.gravity, Vec3(0, 0, -1.62));
  EXPECT_EQ(s.problem.accel.min, 4.5);
  EXPECT_EQ(s.problem.accel.max, 4.5);
  EXPECT_EQ(s.samples, 51);
  // constrain_position: true keeps the library's position constraints
  const descent::DescentProblem d;
  EXPECT_EQ(s.problem.sigma.position, d.sigma.position);
  const auto q = parse(R"(name: pd
problem: powered_descent
initial_state: {range_north_m: 3100, range_east_m: -21120, altitude_m: 6000, speed_mps: 350,
                flight_path_deg: -18.65, azimuth_deg: 104}
target: {position_m: [0, 0, 100], velocity_mps: [0, 0, -5], constrain_position: false}
)");
  const auto t = io::parse_powered_descent(q.root());
  // Table 1 quantities: east = -21120 m, north = 3100 m, up = 6000 m; speed 350 m/s
  EXPECT_NEAR((t.problem.position - Vec3(-21120, 3100, 6000)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(t.problem.velocity.norm(), 350.0, 1e-9);
  EXPECT_NEAR(t.problem.velocity.z(), 350.0 * std::sin(-18.65 * kDeg), 1e-9);
  EXPECT_FALSE(t.problem.sigma.position[0] || t.problem.sigma.position[1] ||
               t.problem.sigma.position[2]);
}

constexpr const char* kLanding = R"(
initial_state: {range_north_m: 3000, range_east_m: -20000, altitude_m: 5000, speed_mps: 340,
                flight_path_deg: -18, azimuth_deg: 100, convention: target_frame}
vehicle: {thrust_accel_mps2: 5.0, initial_mass_kg: 15000, isp_s: 311}
guidance: {warm_start: true, period_s: 5, frame: target_topocentric}
simulation: {step_s: 0.1, max_time_s: 1500, sample_interval_s: 2}
tolerance: {position_m: 2.0, velocity_mps: 0.25}
)";

TEST(KindSpecs, LandingSimulation) {
  const auto p = parse(std::string("name: l\nproblem: landing_simulation\n") + kLanding);
  const auto s = io::parse_landing_simulation(p.root());
  const auto& c = s.config;
  EXPECT_EQ(c.initial.range_north_m, 3000.0);
  EXPECT_EQ(c.initial.range_east_m, -20000.0);
  EXPECT_EQ(c.initial.altitude_m, 5000.0);
  EXPECT_EQ(c.initial.speed_mps, 340.0);
  EXPECT_EQ(c.initial.flight_path_deg, -18.0);
  EXPECT_EQ(c.initial.azimuth_deg, 100.0);
  EXPECT_EQ(c.convention, sim::StateConvention::TargetFrame);
  EXPECT_EQ(c.accel.max, 5.0);
  EXPECT_EQ(s.mass_kg, 15000.0);
  EXPECT_EQ(s.isp_s, 311.0);
  EXPECT_TRUE(s.warm_start);
  EXPECT_FALSE(s.bounded);
  EXPECT_EQ(c.guidance_period_s, 5.0);
  EXPECT_EQ(c.guidance_frame, sim::GuidanceFrame::TargetTopocentric);
  EXPECT_EQ(c.step_s, 0.1);
  EXPECT_EQ(c.max_time_s, 1500.0);
  EXPECT_EQ(c.sample_interval_s, 2.0);
  EXPECT_EQ(s.position_tol, 2.0);
  EXPECT_EQ(s.velocity_tol, 0.25);
  // no moon block, no primary_target: the library's Moon and Table 2 primary target
  const sim::LandingConfig d;
  EXPECT_EQ(c.planet.gm, d.planet.gm);
  EXPECT_EQ(c.planet.radius, d.planet.radius);
  EXPECT_EQ(c.planet.rotation_rate, d.planet.rotation_rate);
  EXPECT_EQ(c.primary.latitude_deg, sim::rea_bishop_primary_target().latitude_deg);
  EXPECT_EQ(c.primary.longitude_deg, sim::rea_bishop_primary_target().longitude_deg);
  EXPECT_FALSE(s.divert);
}

TEST(KindSpecs, LandingMonteCarlo) {
  const auto p = parse(std::string("name: mc\nproblem: landing_monte_carlo\n") + kLanding +
                       "monte_carlo: {runs: 250, seed: 7, threads: 3, plot_runs: 12}\n");
  const auto s = io::parse_landing_monte_carlo(p.root());
  EXPECT_EQ(s.config.initial.altitude_m, 5000.0);  // the landing part as above
  EXPECT_EQ(s.mc.runs, 250U);
  EXPECT_EQ(s.mc.seed, 7U);
  EXPECT_EQ(s.mc.threads, 3U);
  EXPECT_EQ(s.plot_runs, 12U);
  // the acceptance and the vehicle reach the campaign
  EXPECT_EQ(s.mc.position_tolerance_m, 2.0);
  EXPECT_EQ(s.mc.velocity_tolerance_mps, 0.25);
  EXPECT_EQ(s.mc.initial_mass_kg, 15000.0);
  EXPECT_EQ(s.mc.isp_s, 311.0);
  // no dispersions block: the library's
  const sim::MonteCarloOptions d;
  EXPECT_EQ(s.mc.dispersions.range_north_m, d.dispersions.range_north_m);
  EXPECT_EQ(s.mc.dispersions.azimuth_deg, d.dispersions.azimuth_deg);
  const auto q = parse(std::string("name: mc\nproblem: landing_monte_carlo\n") + kLanding +
                       "monte_carlo: {dispersions: {altitude_m: 40, speed_mps: 2}}\n");
  const auto t = io::parse_landing_monte_carlo(q.root());
  EXPECT_EQ(t.mc.dispersions.altitude_m, 40.0);
  EXPECT_EQ(t.mc.dispersions.speed_mps, 2.0);
}

// The TEI scenario's first keys (name, kind, case, epoch and the Moon-centred initial state).
constexpr const char* kTeiHead = R"(name: tei
problem: two_level_targeter
case: trans_earth_injection
epoch: 2024-04-04T15:30:00 TDT
initial_state:
  center: moon
  position_km: [-1236.797, 1268.114, 468.383]
  velocity_kmps: [0.0329, 0.5893, -1.5281]
)";

TEST(KindSpecs, TargeterTransEarthInjection) {
  const auto p = parse(std::string(kTeiHead) + R"(vehicle: {mass_kg: 21000, isp_s: 316}
maneuvers: {count: 3, tei1_delay_min: 25, intermediate_apoapsis_km: 15000}
return: {tof_days: 3.0}
constraints:
  entry_interface: {altitude_km: 121.92, longitude_deg: 175.6, azimuth_deg: 49.3,
                    flight_path_angle_deg: -5.86}
  delta_v_sum_max_kmps: 1.5
output: {samples_per_arc: 12}
)");
  const auto s = io::parse_trans_earth_injection(p.root(), p.epoch);
  const auto& m = s.mission;
  EXPECT_EQ(m.epoch, p.epoch);
  EXPECT_EQ(m.initial_state_moon[0], -1236797.0);
  EXPECT_EQ(m.initial_state_moon[5], -1528.1);
  EXPECT_EQ(m.initial_mass_kg, 21000.0);
  EXPECT_EQ(m.isp_s, 316.0);
  EXPECT_EQ(m.tei1_delay_s, 1500.0);
  EXPECT_EQ(m.intermediate_apoapsis_radius_m, 15000e3);
  EXPECT_EQ(m.return_tof_s, 3.0 * 86400.0);
  EXPECT_NEAR(m.entry.altitude_m, 121920.0, 1e-9);
  EXPECT_NEAR(m.entry.flight_path_angle_rad, -5.86 * kDeg, 1e-15);
  EXPECT_EQ(m.max_delta_v_sum_mps, 1500.0);
  EXPECT_EQ(s.samples_per_arc, 12);
  EXPECT_FALSE(m.finite.has_value());
  ASSERT_TRUE(s.ephemeris);  // the analytic ephemeris without a model block
  // no model or solver block: the library's model, integrator and targeter settings
  const targeting::TeiMission d;
  EXPECT_EQ(m.central, d.central);
  EXPECT_EQ(m.integrator.rel_tol, d.integrator.rel_tol);
  EXPECT_EQ(m.integrator.abs_tol, d.integrator.abs_tol);
  EXPECT_EQ(m.targeter.max_iterations, d.targeter.max_iterations);
  EXPECT_EQ(m.targeter.velocity_tolerance, d.targeter.velocity_tolerance);
  // entry tolerances, search window, return points and the propellant budget left out: the
  // library's mission and entry targets
  EXPECT_NEAR(m.entry.angle_tolerance_rad, d.entry.angle_tolerance_rad, 1e-22);
  EXPECT_EQ(m.entry.altitude_tolerance_m, d.entry.altitude_tolerance_m);
  EXPECT_EQ(m.tei1_search_s, d.tei1_search_s);
  EXPECT_EQ(m.departure_leg_s, d.departure_leg_s);
  EXPECT_EQ(m.return_points, d.return_points);
  EXPECT_EQ(m.propellant_budget_kg, d.propellant_budget_kg);
  // a solver block with only one key keeps the library's other settings
  const auto q = parse(std::string(kTeiHead) + R"(maneuvers: {count: 3}
constraints:
  entry_interface: {altitude_km: 121.92, longitude_deg: 175.6, azimuth_deg: 49.3,
                    flight_path_angle_deg: -5.86}
solver: {max_iterations: 7}
)");
  const auto t = io::parse_trans_earth_injection(q.root(), q.epoch);
  EXPECT_EQ(t.mission.targeter.max_iterations, 7);
  EXPECT_EQ(t.mission.targeter.stall_iterations, d.targeter.stall_iterations);
  EXPECT_EQ(t.mission.targeter.max_backtracks, d.targeter.max_backtracks);
  EXPECT_EQ(t.mission.targeter.weighting, d.targeter.weighting);
  EXPECT_EQ(t.mission.targeter.level1.max_iterations, d.targeter.level1.max_iterations);
  EXPECT_EQ(t.mission.initial_mass_kg, d.initial_mass_kg);
  EXPECT_EQ(t.mission.max_delta_v_sum_mps, d.max_delta_v_sum_mps);
  EXPECT_EQ(t.samples_per_arc, io::TeiSpec{}.samples_per_arc);
}

TEST(KindSpecs, TargeterL1L2LowThrust) {
  const auto p = parse(R"(name: lt
problem: two_level_targeter
case: l1_l2_low_thrust
vehicle: {mass_kg: 1200, isp_s: 2500, thrust_N: 0.3}
guess: {patch_points: 40, bridge_arcs: 20}
solver: {max_iterations: 33, velocity_tolerance_nd: 1.0e-7}
output: {samples_per_arc: 8}
)");
  const auto s = io::parse_l1_l2_low_thrust(p.root(), p.epoch);
  const targeting::LowThrustTransferOptions d;
  EXPECT_EQ(s.options.mass_kg, 1200.0);
  EXPECT_EQ(s.options.isp_s, 2500.0);
  EXPECT_EQ(s.options.thrust_n, 0.3);
  EXPECT_EQ(s.options.patch_points, 40);
  EXPECT_EQ(s.options.bridge_arcs, 20);
  EXPECT_EQ(s.options.targeter.max_iterations, 33);
  EXPECT_EQ(s.options.targeter.velocity_tolerance, 1e-7);
  EXPECT_EQ(s.samples_per_arc, 8);
  // left out: the library's
  EXPECT_EQ(s.options.jacobi_l1, d.jacobi_l1);
  EXPECT_EQ(s.options.jacobi_l2, d.jacobi_l2);
  EXPECT_EQ(s.options.system.mu, d.system.mu);
  EXPECT_EQ(s.options.g0_mps2, d.g0_mps2);
}

TEST(KindSpecs, TargeterDroMission) {
  const auto p = parse(R"(name: dro
problem: two_level_targeter
case: dro_mission
vehicle: {mass_kg: 24000, thrust_N: 20000}
mission: {dro_x_km: 65000, flyby_altitude_km: 120}
output: {samples_per_arc: 10}
)");
  const auto s = io::parse_dro_mission(p.root(), p.epoch);
  const targeting::DroMissionOptions d;
  EXPECT_EQ(s.options.mass_kg, 24000.0);
  EXPECT_EQ(s.options.thrust_n, 20000.0);
  EXPECT_EQ(s.options.dro_x_km, 65000.0);
  EXPECT_EQ(s.options.flyby_altitude_km, 120.0);
  EXPECT_EQ(s.samples_per_arc, 10);
  EXPECT_FALSE(s.continuation.has_value());
  EXPECT_EQ(s.options.tli_altitude_km, d.tli_altitude_km);  // left out: the library's
  EXPECT_EQ(s.options.isp_s, d.isp_s);
}

TEST(KindSpecs, TargeterCustom) {
  const auto p = parse(R"(name: custom
problem: two_level_targeter
case: custom
epoch: 2025-03-20T00:00:00 UTC
model: {type: two_body_j2, central_body: earth, abs_tol_m: 1.0e-5}
vehicle: {mass_kg: 2000, isp_s: 320}
patch_points:
  - {name: LEO, t_s: 0, position_km: [6678.137, 0, 0], velocity_kmps: [0, 7.72576, 0],
     hold: [position, epoch]}
  - {name: burn, t_s: 1200, position_km: [1212.321404, 6567.175238, 0],
     velocity_kmps: [-7.597391, 1.402503, 0], maneuver: true,
     velocity_out_kmps: [-9.982819, 1.84286, 0]}
  - {name: coast, t_s: 2013.432, position_km: [-6435.163823, 5488.23515, 0],
     velocity_kmps: [-8.016204, -3.698158, 0]}
constraints:
  - {type: fixed_velocity, point: 0}
  - {type: delta_v_sum, max_kmps: 4.0}
solver: {max_iterations: 17}
output: {samples_per_arc: 6}
)");
  const auto s = io::parse_custom_targeting(p.root(), p.epoch);
  const auto& pb = s.problem;
  EXPECT_EQ(pb.model.type, targeting::CustomModelSpec::Type::TwoBodyJ2);
  EXPECT_EQ(pb.model.central, Body::Earth);
  EXPECT_EQ(pb.model.integrator.abs_tol, 1e-5);
  ASSERT_EQ(pb.points.size(), 3U);
  EXPECT_EQ(pb.points[1].name, "burn");
  EXPECT_EQ(pb.constraints.size(), 2U);
  EXPECT_EQ(pb.targeter.max_iterations, 17);
  EXPECT_EQ(s.samples_per_arc, 6);
  EXPECT_EQ(s.epoch_tdb_s, p.epoch.tdb_seconds());
  // level1_max_iterations left out: the library's TargeterOptions
  const targeting::TargeterOptions d;
  EXPECT_EQ(pb.targeter.level1.max_iterations, d.level1.max_iterations);
  EXPECT_EQ(pb.targeter.max_backtracks, d.max_backtracks);
}

}  // namespace

TEST(KindSpecs, Propagate) {
  const auto p = parse(R"(name: prop
problem: propagate
epoch: 2024-04-04T15:30:00 TDB
model: {type: ephemeris, central_body: moon, third_bodies: [earth, sun], j2: true}
initial_state:
  frame: icrf
  position_km: [-1236.8, 1268.1, 468.4]
  velocity_kmps: [0.0329, 0.5893, -1.5281]
duration_s: 86400
stm: true
events: [{type: periapsis}, {type: altitude, altitude_km: 50, terminal: true}]
integrator: {rel_tol: 1.0e-11}
)");
  const auto s = io::parse_propagate(p.root(), p.epoch);
  const auto& m = s.model;
  EXPECT_EQ(m.type, propagation::ModelType::Ephemeris);
  EXPECT_EQ(m.central, Body::Moon);
  EXPECT_TRUE(m.j2);
  ASSERT_EQ(m.third_bodies.size(), 2u);
  EXPECT_EQ(m.third_bodies[0], Body::Earth);
  EXPECT_EQ(m.third_bodies[1], Body::Sun);
  ASSERT_NE(m.ephemeris, nullptr);  // the analytic ephemeris, behind the default cache
  // km, km/s -> m, m/s
  EXPECT_LT(
      (s.x0 - (Vec6() << -1236.8e3, 1268.1e3, 468.4e3, 32.9, 589.3, -1528.1).finished()).norm(),
      1e-9);
  EXPECT_EQ(s.duration, 86400.0);
  EXPECT_TRUE(s.stm);
  ASSERT_EQ(s.events.size(), 2u);
  EXPECT_EQ(s.events[0].type, propagation::EventType::Periapsis);
  EXPECT_FALSE(s.events[0].terminal);
  EXPECT_EQ(s.events[1].type, propagation::EventType::Altitude);
  EXPECT_EQ(s.events[1].altitude_m, 50e3);
  EXPECT_TRUE(s.events[1].terminal);
  EXPECT_EQ(s.integrator.rel_tol, 1e-11);
  // abs_tol and samples left out: the library's integrator options and the spec's default
  EXPECT_EQ(s.integrator.abs_tol, propagation::IntegratorOptions{}.abs_tol);
  EXPECT_EQ(s.samples, io::PropagateSpec{}.samples);

  const auto r = parse(
      "name: c\nproblem: propagate\nmodel: {type: cr3bp, system: earth-moon}\n"
      "initial_state: {position_nd: [0.8, 0, 0], velocity_nd: [0, 0.1, 0]}\nduration_nd: 2\n");
  const auto c = io::parse_propagate(r.root(), r.epoch);
  EXPECT_EQ(c.model.type, propagation::ModelType::Cr3bp);
  EXPECT_EQ(c.model.cr3bp_mu, dynamics::cr3bp_system("earth-moon").mu);
  EXPECT_EQ(c.cr3bp_system, "earth-moon");
  EXPECT_EQ(c.integrator.rel_tol, propagation::IntegratorOptions{}.rel_tol);
  EXPECT_TRUE(c.events.empty());
}

// Every landing and Monte Carlo key left out takes the library's default option objects'
// value (sim::LandingConfig{}, sim::MonteCarloOptions{}, descent::DescentProblem{}): blocks
// present but empty, so that each key's own fallback is the one read.
TEST(KindSpecs, LandingKeysOmittedAreTheLibraryDefaults) {
  const auto p = parse(R"(name: mc
problem: landing_monte_carlo
initial_state: {}
divert: {}
vehicle: {}
guidance: {}
simulation: {}
tolerance: {}
monte_carlo: {dispersions: {}}
)");
  const auto s = io::parse_landing_monte_carlo(p.root());
  const sim::LandingConfig d;
  const auto& c = s.config;
  EXPECT_EQ(c.initial.range_north_m, d.initial.range_north_m);
  EXPECT_EQ(c.initial.range_east_m, d.initial.range_east_m);
  EXPECT_EQ(c.initial.altitude_m, d.initial.altitude_m);
  EXPECT_EQ(c.initial.speed_mps, d.initial.speed_mps);
  EXPECT_EQ(c.initial.flight_path_deg, d.initial.flight_path_deg);
  EXPECT_EQ(c.initial.azimuth_deg, d.initial.azimuth_deg);
  EXPECT_EQ(c.convention, d.convention);
  EXPECT_EQ(c.redesignation_range_m, d.redesignation_range_m);
  EXPECT_EQ(c.accel.max, d.accel.max);
  EXPECT_EQ(c.accel.min, d.accel.min);
  EXPECT_EQ(c.guidance_gravity_mps2, d.guidance_gravity_mps2);
  EXPECT_EQ(c.centripetal_correction, d.centripetal_correction);
  EXPECT_EQ(c.guidance_period_s, d.guidance_period_s);
  EXPECT_EQ(c.open_loop_tgo_s, d.open_loop_tgo_s);
  EXPECT_EQ(c.guidance_frame, d.guidance_frame);
  EXPECT_EQ(c.step_s, d.step_s);
  EXPECT_EQ(c.max_time_s, d.max_time_s);
  const sim::MonteCarloOptions o;
  EXPECT_EQ(s.position_tol, o.position_tolerance_m);
  EXPECT_EQ(s.velocity_tol, o.velocity_tolerance_mps);
  EXPECT_EQ(s.mc.runs, o.runs);
  EXPECT_EQ(s.mc.seed, o.seed);
  EXPECT_EQ(s.mc.threads, o.threads);
  EXPECT_EQ(s.mc.progress_interval_s, o.progress_interval_s);
  EXPECT_EQ(s.mc.dispersions.range_north_m, o.dispersions.range_north_m);
  EXPECT_EQ(s.mc.dispersions.range_east_m, o.dispersions.range_east_m);
  EXPECT_EQ(s.mc.dispersions.altitude_m, o.dispersions.altitude_m);
  EXPECT_EQ(s.mc.dispersions.speed_mps, o.dispersions.speed_mps);
  EXPECT_EQ(s.mc.dispersions.flight_path_deg, o.dispersions.flight_path_deg);
  EXPECT_EQ(s.mc.dispersions.azimuth_deg, o.dispersions.azimuth_deg);
  EXPECT_EQ(s.mass_kg, 0.0);  // no propellant column unless the vehicle says
  EXPECT_FALSE(s.warm_start);
  EXPECT_FALSE(s.epoch.has_value());

  const auto q = parse(R"(name: pd
problem: powered_descent
initial_state: {position_m: [-21000, 3000, 6000], velocity_mps: [330, -80, -110]}
target: {position_m: [0, 0, 100], velocity_mps: [0, 0, -5]}
)");
  const auto t = io::parse_powered_descent(q.root());
  const descent::DescentProblem dp;
  EXPECT_EQ(t.problem.gravity, dp.gravity);
  EXPECT_EQ(t.problem.accel.max, dp.accel.max);
  EXPECT_EQ(t.problem.surface_z, dp.surface_z);
  EXPECT_EQ(t.samples, io::PoweredDescentSpec{}.samples);
}
