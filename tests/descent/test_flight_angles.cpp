// Flight angles in a local (east, north, up) frame and the sampled descent solution
// (descent/flight_angles.hpp). Expected angles are those of hand-picked directions.
#include <gtest/gtest.h>

#include <cmath>

#include "descent_cases.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/flight_angles.hpp"
#include "targetkit/descent/report.hpp"

using namespace targetkit;
using namespace targetkit::descent;

namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(FlightAngles, PitchAndAzimuthOfHandPickedDirections) {
  struct Case {
    Vec3 d;
    double pitch_deg, azimuth_deg;
  };
  const Case cases[] = {
      {{1.0, 1.0, std::sqrt(2.0)}, 45.0, 45.0},  // north-east, 45 deg up
      {{0.0, 2.0, 0.0}, 0.0, 0.0},               // north
      {{3.0, 0.0, 0.0}, 0.0, 90.0},              // east
      {{0.0, -1.0, -1.0}, -45.0, 180.0},         // south, 45 deg down
      {{-1.0, 0.0, std::sqrt(3.0)}, 60.0, 270.0},
      {{-1.0, 1.0, 0.0}, 0.0, 315.0},
      {{0.0, 0.0, -4.0}, -90.0, 0.0},  // vertical: azimuth 0 by convention
  };
  for (const auto& c : cases) {
    const auto a = enu_direction_angles(c.d);
    EXPECT_NEAR(a.pitch_rad * 180.0 / kPi, c.pitch_deg, 1e-12) << c.d.transpose();
    EXPECT_NEAR(a.azimuth_rad * 180.0 / kPi, c.azimuth_deg, 1e-12) << c.d.transpose();
  }
  const auto zero = enu_direction_angles(Vec3::Zero());
  EXPECT_EQ(zero.pitch_rad, 0.0);
  EXPECT_EQ(zero.azimuth_rad, 0.0);
  // a horizontal part below 1e-12 of the length is vertical
  EXPECT_EQ(enu_direction_angles(Vec3(1e-14, 0.0, -1.0)).azimuth_rad, 0.0);
}

TEST(FlightAngles, AngleOfAttackAgainstTheVelocity) {
  const Vec3 v(100.0, 0.0, -20.0);
  EXPECT_NEAR(angle_of_attack_rad(-2.0 * v, v), 0.0, 1e-7);  // thrust straight against v
  EXPECT_NEAR(angle_of_attack_rad(v, v), kPi, 1e-7);         // thrust along v
  EXPECT_NEAR(angle_of_attack_rad(Vec3(0.2, 0.0, 1.0), v), kPi / 2, 1e-12);  // perpendicular
  EXPECT_NEAR(angle_of_attack_rad(Vec3(0.0, 0.0, 5.0), Vec3(0.0, -3.0, -3.0)), kPi / 4, 1e-12);
  EXPECT_EQ(angle_of_attack_rad(Vec3::Zero(), v), 0.0);
  EXPECT_EQ(angle_of_attack_rad(v, Vec3::Zero()), 0.0);
}

TEST(FlightAngles, FlatSamplesOfTheTable1Descent) {
  const auto p = descent_cases::table1();
  const auto sol = solve_constant_acceleration(p);
  ASSERT_TRUE(sol.ok());
  const auto samples = flat_samples(sol, 5);
  ASSERT_EQ(samples.size(), 5U);
  const auto& s0 = samples.front();
  EXPECT_EQ(s0.t_s, 0.0);
  EXPECT_EQ(samples.back().t_s, sol.time_of_flight);
  EXPECT_EQ(samples.back().time_to_go_s, 0.0);
  EXPECT_NEAR((s0.position_m - p.position).norm(), 0.0, 1e-9);
  // Table 1: speed 350 m/s, flight-path angle -18.65 deg, range hypot(3100, 21120) m
  EXPECT_NEAR(s0.speed_mps, 350.0, 1e-9);
  EXPECT_NEAR(s0.flight_path_angle_deg, -18.65, 1e-9);
  EXPECT_NEAR(s0.range_m, std::hypot(3100.0, 21120.0), 1e-6);
  for (const auto& s : samples) {
    EXPECT_NEAR(s.thrust_accel_mps2, 5.5, 1e-12);  // constant thrust acceleration
    EXPECT_GE(s.thrust_azimuth_deg, 0.0);
    EXPECT_LT(s.thrust_azimuth_deg, 360.0);
  }
  // the row has the columns' order
  const auto row = to_row(samples[2]);
  ASSERT_EQ(row.size(), flat_sample_columns().size());
  EXPECT_EQ(flat_sample_columns()[9], "angle_of_attack_deg");
  EXPECT_EQ(row[9], samples[2].angle_of_attack_deg);
  EXPECT_EQ(row[14], samples[2].velocity_mps.z());
  EXPECT_THROW(flat_samples(sol, 1), InputError);
}

}  // namespace

namespace {

// The powered_descent kind's solve and report: Table 1 state (east range as printed), Table 2
// target, Table 3 gravity and thrust acceleration.
TEST(PoweredDescentReport, Table1DescentAndAnInfeasibleOne) {
  const auto p = descent_cases::table1();
  const auto rep = solve_powered_descent(p, 21);
  ASSERT_TRUE(rep.solution.ok());
  const auto& r = rep.result;
  EXPECT_EQ(r.status, SolveStatus::Converged);
  EXPECT_EQ(r.iterations, rep.solution.function_evaluations + rep.solution.dual_iterations);
  EXPECT_EQ(r.trajectory.rows.size(), 21U);
  EXPECT_EQ(r.trajectory.columns, flat_sample_columns());
  ASSERT_EQ(r.constraints.size(), 3U);
  for (const auto& c : r.constraints) EXPECT_TRUE(c.satisfied) << c.name;
  EXPECT_EQ(r.constraints[2].target, p.surface_z);
  ASSERT_EQ(r.maneuvers.size(), 1U);
  EXPECT_EQ(r.maneuvers[0].duration_s, rep.solution.time_of_flight);
  EXPECT_EQ(r.maneuvers[0].dv_mps, rep.solution.performance_index);
  EXPECT_LT((rep.final_state.position - p.target_position).norm(), 1e-3);
  EXPECT_LT((rep.final_state.velocity - p.target_velocity).norm(), 1e-5);
  // a thrust acceleration below lunar gravity cannot stop the descent
  auto weak = p;
  weak.accel = {1.0, 1.0};
  const auto bad = solve_powered_descent(weak, 21);
  EXPECT_EQ(bad.result.status, SolveStatus::Infeasible);
  EXPECT_EQ(bad.result.message.rfind("infeasible: ", 0), 0U) << bad.result.message;
  EXPECT_TRUE(bad.result.trajectory.rows.empty());
  EXPECT_TRUE(bad.result.maneuvers.empty());
}

}  // namespace
