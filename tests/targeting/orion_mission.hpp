#pragma once
// The Orion TEI mission of Scarritt, Marchand & Weeks, sec. IV (initial state, epoch, vehicle,
// entry targets; ΔV-sum limit 1.40 km/s), shared by the targeter and optimizer tests.
#include "targetkit/core/constants.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/targeting/tei.hpp"
#include "targetkit/targeting/trajectory_optimization.hpp"

namespace targetkit::targeting::test {

inline TeiMission orion_mission() {
  constexpr double kDeg = constants::kDegToRad;
  TeiMission m;
  m.epoch = parse_epoch("2024-04-04T15:30:00 TDT");
  // Section IV, "State (J2000 Moon-centered inertial frame)" [km, km/s].
  m.initial_state_moon << -1236.7970783385588e3, 1268.1142350088496e3, 468.38317094160635e3,
      0.0329108058365355e3, 0.589269803607714e3, -1.528058717568413e3;
  m.initial_mass_kg = 20339.9;
  m.isp_s = 326.0;
  // Section IV terminal targets.
  m.entry.altitude_m = 121.92e3;
  m.entry.longitude_rad = 175.6365 * kDeg;
  m.entry.azimuth_rad = 49.3291 * kDeg;
  m.entry.flight_path_angle_rad = -5.86 * kDeg;
  m.entry.velocity = EntryVelocity::Inertial;
  m.max_delta_v_sum_mps = 1400.0;
  return m;
}

/// The optimization settings of scenarios/orion-tei-impulsive-optimal.yaml (use with a 300 s
/// ephemeris cache; docs/methods-optimization.md, "Status").
inline TrajectoryOptimizationOptions orion_optimum_options() {
  TrajectoryOptimizationOptions o;
  o.max_iterations = 1000;
  o.tolerance = 1e-4;
  o.dual_tolerance = 1e-4;
  o.constraint_tolerance = 0.1;
  o.fix_coast_epochs = true;
  o.epoch_separation = 600.0;
  o.respreads = 5;
  o.min_lunar_altitude = 90e3;
  return o;
}

}  // namespace targetkit::targeting::test
