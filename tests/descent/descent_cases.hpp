#pragma once
// The paper's powered-descent problem (Rea & Bishop Tables 1-3) as a test input.
#include "targetkit/descent/problem.hpp"

namespace descent_cases {

inline constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Table 1 initial state with a chosen east range (printed -21 120 m; the ERRATA's -11 120 m),
/// Table 2 target (100 m, -5 m/s altitude rate, no horizontal velocity), Table 3 gravity
/// 1.635 m/s^2 and thrust acceleration bounds [a_min, 5.5] m/s^2 (a_min = 0: constant 5.5).
inline targetkit::descent::DescentProblem table1(double east_m = -21120.0, double amin = 0.0) {
  using targetkit::Vec3;
  const targetkit::Vec6 x = targetkit::descent::topocentric_state(3100.0, east_m, 6000.0, 350.0,
                                                                  -18.65 * kDeg, 104.0 * kDeg);
  targetkit::descent::DescentProblem p;
  p.position = x.head<3>();
  p.velocity = x.tail<3>();
  p.target_position = Vec3(0.0, 0.0, 100.0);
  p.target_velocity = Vec3(0.0, 0.0, -5.0);
  p.gravity = Vec3(0.0, 0.0, -1.635);
  p.accel = {amin, 5.5};
  return p;
}

}  // namespace descent_cases
