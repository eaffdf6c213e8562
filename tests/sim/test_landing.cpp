// Closed-loop lunar landing (Rea & Bishop section XII): acceptance against the paper's
// accuracy claims and independent invariants.
//
// Expected values: the targets of Table 2; the 1 m / 0.5 m/s acceptance of the descent issue;
// and, for the guidance-gravity mismatch that Rea & Bishop's own set-up contains (Table 3's
// g_o = 1.635 m/s^2 in guidance against the inverse-square field of Table 4, ERRATA.md), the
// kinematic prediction of the final open-loop phase: after the last call at time-to-go T the
// vertical acceleration error dg is constant, so the miss is dz = dg T^2 / 2, dv = dg T.
// That model is first order: it leaves out the decay of the eq 109 centripetal term during the
// open-loop phase, Coriolis, the altitude variation of GM/r^2 and the flat-frame curvature,
// which together stay below 10% of dz for these flights (kPredictionShare).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "corrected_config.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/landing.hpp"

using namespace targetkit;
using namespace targetkit::sim;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

/// Final altitude and altitude rate predicted from the last guidance call (see the header).
struct OpenLoopPrediction {
  double altitude_m, altitude_rate_mps, open_loop_s;
};
OpenLoopPrediction predict_open_loop(const LandingConfig& c, const LandingResult& r) {
  const GuidanceCallRecord* last = nullptr;
  for (const auto& k : r.calls)
    if (k.ok) last = &k;
  const double T = last->time_to_go_s;
  const double r_end = c.planet.radius + c.primary.altitude_m;
  const double dg = -c.planet.gm / (r_end * r_end) - last->gravity.z();
  return {c.primary.altitude_m + 0.5 * dg * T * T, c.primary.altitude_rate_mps + dg * T, T};
}

constexpr double kPredictionShare = 0.10;

void expect_no_nan(const LandingOutcome& o) {
  EXPECT_TRUE(std::isfinite(o.time_of_flight_s));
  EXPECT_TRUE(std::isfinite(o.performance_index_mps));
  EXPECT_TRUE(o.final_topocentric.allFinite());
  EXPECT_TRUE(std::isfinite(o.final.position_error_m));
  EXPECT_TRUE(std::isfinite(o.final.velocity_error_mps));
}

}  // namespace

TEST(Landing, NominalCorrectedEastReachesPrimaryTarget) {
  const LandingConfig c = corrected_config();
  const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
  const LandingOutcome& o = r.outcome;
  ASSERT_EQ(o.status, LandingStatus::Completed);
  EXPECT_EQ(o.guidance_failures, 0);
  // acceptance: within 1 m and 0.5 m/s of the Table 2 primary target
  EXPECT_LT(o.final.position_error_m, 1.0);
  EXPECT_LT(o.final.velocity_error_mps, 0.5);
  EXPECT_LT(o.final.range_m, 1.0);
  EXPECT_LT(o.final.horizontal_speed_mps, 0.5);
  // the altitude / rate miss is the open-loop gravity mismatch, nothing else
  const auto pred = predict_open_loop(c, r);
  EXPECT_GE(pred.open_loop_s, c.open_loop_tgo_s);
  EXPECT_LT(pred.open_loop_s, c.open_loop_tgo_s + c.guidance_period_s);
  EXPECT_NEAR(o.final.altitude_m, pred.altitude_m,
              kPredictionShare * std::abs(pred.altitude_m - 100.0));
  EXPECT_NEAR(o.final.altitude_rate_mps, pred.altitude_rate_mps,
              kPredictionShare * std::abs(pred.altitude_rate_mps + 5.0));
  // constant thrust acceleration: J = a_T t_f (Table 6: 414.4443 / 75.3535 = 5.5)
  EXPECT_NEAR(o.performance_index_mps, 5.5 * o.time_of_flight_s, 1e-9 * o.time_of_flight_s);
  expect_no_nan(o);
  // guidance every 10 s: the record has one call per period until the open-loop phase
  ASSERT_GE(r.calls.size(), 2u);
  for (std::size_t i = 1; i < r.calls.size(); ++i)
    EXPECT_NEAR(r.calls[i].t_s - r.calls[i - 1].t_s, 10.0, 1e-9);
}

TEST(Landing, NominalPrintedEastReachesPrimaryTarget) {
  // Table 1 as printed (east -21 120 m): about 96.7 s of flight (ERRATA.md), not 75.35 s.
  LandingConfig c = corrected_config();
  c.initial.range_east_m = -21120.0;
  const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
  const LandingOutcome& o = r.outcome;
  expect_no_nan(o);
  ASSERT_EQ(o.status, LandingStatus::Completed) << "guidance failures: " << o.guidance_failures;
  EXPECT_LT(o.final.range_m, 1.0);
  EXPECT_LT(o.final.horizontal_speed_mps, 0.5);
  EXPECT_NEAR(o.first_time_to_go_s, 96.7, 1.5);
  const auto pred = predict_open_loop(c, r);
  EXPECT_NEAR(o.final.altitude_m, pred.altitude_m,
              kPredictionShare * std::abs(pred.altitude_m - 100.0));
}

TEST(Landing, DivertRedesignatesAtTwoKilometres) {
  LandingConfig c = corrected_config();
  c.divert = rea_bishop_divert_target();
  const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
  const LandingOutcome& o = r.outcome;
  ASSERT_EQ(o.status, LandingStatus::Completed);
  ASSERT_TRUE(o.redesignated);
  EXPECT_EQ(o.guidance_failures, 0);
  // the redesignation call happens at 2 km total range to the primary target (section XII.C)
  const GuidanceCallRecord* at = nullptr;
  for (const auto& k : r.calls)
    if (k.target == 1 && !at) at = &k;
  ASSERT_NE(at, nullptr);
  EXPECT_NEAR(at->t_s, o.redesignation_time_s, 1e-12);
  // the final state is measured at the divert site (lat/lon of Table 2)
  // 1 m on the surface: 1 / (R pi/180) deg of latitude, / cos(lat) for longitude
  const double one_m_deg = 1.0 / (c.planet.radius * 3.14159265358979 / 180.0);
  EXPECT_NEAR(o.final_latitude_deg, 58.91649, one_m_deg);
  EXPECT_NEAR(o.final_longitude_deg, 146.76298,
              one_m_deg / std::cos(58.91649 * 3.14159265358979 / 180.0));
  EXPECT_LT(o.final.range_m, 1.0);
  EXPECT_LT(o.final.horizontal_speed_mps, 0.5);
  EXPECT_LT(o.final.velocity_error_mps, 0.5);
  const auto pred = predict_open_loop(c, r);
  EXPECT_NEAR(o.final.altitude_m, pred.altitude_m,
              kPredictionShare * std::abs(pred.altitude_m - 100.0));
  expect_no_nan(o);
}

TEST(Landing, RedesignationRangeIsExact) {
  // The range to the primary at the redesignation instant is the threshold (event located
  // inside the RK4 step), checked on the recorded call state in the primary frame.
  LandingConfig c = corrected_config();
  c.divert = rea_bishop_divert_target();
  c.redesignation_range_m = 3000.0;
  LandingConfig primary_only = c;
  primary_only.divert.reset();
  const LandingResult with = simulate_landing(c, constant_acceleration_guidance());
  const LandingResult without = simulate_landing(primary_only, constant_acceleration_guidance());
  ASSERT_TRUE(with.outcome.redesignated);
  // until redesignation both flights are the same; the primary-only trajectory crosses
  // 3 km range at the same time (linear interpolation of its 1 s samples)
  double t_cross = -1.0;
  for (std::size_t i = 1; i < without.trajectory.size(); ++i) {
    const auto& a = without.trajectory[i - 1];
    const auto& b = without.trajectory[i];
    if (a.range_m > 3000.0 && b.range_m <= 3000.0) {
      t_cross = a.t_s + (a.range_m - 3000.0) / (a.range_m - b.range_m) * (b.t_s - a.t_s);
      break;
    }
  }
  EXPECT_NEAR(with.outcome.redesignation_time_s, t_cross, 0.01);
}

TEST(Landing, ConsistentGuidanceGravityMeetsToleranceTightly) {
  // With the guidance surface gravity set to GM/R^2 of the simulated Moon (Table 4), the
  // open-loop mismatch nearly vanishes: primary and divert land within 1 m and 0.5 m/s.
  for (bool divert : {false, true}) {
    LandingConfig c = corrected_config();
    c.guidance_gravity_mps2 = c.planet.surface_gravity();
    if (divert) c.divert = rea_bishop_divert_target();
    const LandingOutcome o = simulate_landing(c, constant_acceleration_guidance()).outcome;
    ASSERT_EQ(o.status, LandingStatus::Completed);
    EXPECT_LT(o.final.position_error_m, 1.0) << "divert " << divert;
    EXPECT_LT(o.final.velocity_error_mps, 0.5) << "divert " << divert;
  }
}

TEST(Landing, BoundedThrustGuidanceLands) {
  // Bounded thrust acceleration 1 <= a_T <= 5.5 m/s^2 (Rea & Bishop section IX; Table 6's
  // optimizer column is the bounded problem): the closed loop with the bounded guidance law
  // lands on the primary and the divert site within 1 m and 0.5 m/s (guidance gravity GM/R^2),
  // never commands outside the bounds, and uses no more delta-V than the constant-5.5 loop.
  for (bool divert : {false, true}) {
    LandingConfig c = corrected_config();
    c.guidance_gravity_mps2 = c.planet.surface_gravity();
    c.guidance_frame = GuidanceFrame::VehicleCurvilinear;
    if (divert) c.divert = rea_bishop_divert_target();
    const LandingOutcome k = simulate_landing(c, constant_acceleration_guidance()).outcome;
    c.accel = {1.0, 5.5};
    c.sample_interval_s = 0.5;
    const LandingResult r = simulate_landing(c, bounded_acceleration_guidance());
    const LandingOutcome& o = r.outcome;
    ASSERT_EQ(o.status, LandingStatus::Completed) << "divert " << divert;
    EXPECT_EQ(o.guidance_failures, 0);
    EXPECT_LT(o.final.position_error_m, 1.0) << "divert " << divert;
    EXPECT_LT(o.final.velocity_error_mps, 0.5) << "divert " << divert;
    EXPECT_LE(o.performance_index_mps, k.performance_index_mps + 1e-6) << "divert " << divert;
    bool below_max = false;
    for (const LandingSample& smp : r.trajectory) {
      EXPECT_GE(smp.thrust_accel_mps2, 1.0 - 1e-9);
      EXPECT_LE(smp.thrust_accel_mps2, 5.5 + 1e-9);
      if (smp.thrust_accel_mps2 < 5.0) below_max = true;
    }
    EXPECT_TRUE(below_max) << "no throttled phase was flown";
  }
}

TEST(Landing, WarmStartedGuidanceFliesTheSameLanding) {
  // Warm start from the previous call (primer unchanged in time-to-go, time of flight minus the
  // elapsed time; kept only when certified): the same flights, printed and corrected east,
  // primary and divert, both guidance frames.
  for (const double east : {-21120.0, -11120.0}) {
    for (const bool divert : {false, true}) {
      for (const GuidanceFrame fr :
           {GuidanceFrame::TargetTopocentric, GuidanceFrame::VehicleCurvilinear}) {
        LandingConfig c = corrected_config();
        c.initial.range_east_m = east;
        c.guidance_frame = fr;
        if (divert) c.divert = rea_bishop_divert_target();
        const LandingOutcome cold = simulate_landing(c, constant_acceleration_guidance()).outcome;
        const LandingOutcome warm =
            simulate_landing(
                c, constant_acceleration_guidance(descent::guidance_default_options(), true))
                .outcome;
        ASSERT_EQ(warm.status, cold.status);
        EXPECT_EQ(warm.guidance_calls, cold.guidance_calls);
        EXPECT_NEAR(warm.time_of_flight_s, cold.time_of_flight_s, 1e-6) << east << " " << divert;
        EXPECT_NEAR(warm.final.position_error_m, cold.final.position_error_m, 1e-6);
        EXPECT_NEAR(warm.performance_index_mps, cold.performance_index_mps, 1e-5);
      }
    }
  }
}

TEST(Landing, StepSizeConvergence) {
  // RK4 with the command evaluated at each stage: halving the step changes the end state by
  // far less than the acceptance tolerance.
  LandingConfig a = corrected_config();
  a.sample_interval_s = 0.0;
  LandingConfig b = a;
  b.step_s = a.step_s / 2.0;
  const auto oa = simulate_landing(a, constant_acceleration_guidance()).outcome;
  const auto ob = simulate_landing(b, constant_acceleration_guidance()).outcome;
  ASSERT_TRUE(oa.completed() && ob.completed());
  EXPECT_LT((oa.final_topocentric - ob.final_topocentric).head<3>().norm(), 1e-3);
  EXPECT_LT((oa.final_topocentric - ob.final_topocentric).tail<3>().norm(), 1e-4);
}

TEST(Landing, BadInputsGiveClearErrors) {
  const auto g = constant_acceleration_guidance();
  LandingConfig c = corrected_config();
  c.initial.speed_mps = std::nan("");
  EXPECT_EQ(error_of([&] { simulate_landing(c, g); }),
            "initial state speed_mps must be finite; received nan");
  c = corrected_config();
  c.accel = {0.0, 0.0};
  EXPECT_EQ(error_of([&] { simulate_landing(c, g); }),
            "thrust acceleration maximum must be finite and > 0 m/s^2; received 0");
  c.accel = {-1.0, 5.5};
  EXPECT_EQ(error_of([&] { simulate_landing(c, g); }),
            "thrust acceleration minimum must be finite and >= 0 m/s^2; received -1");
  c = corrected_config();
  c.primary.latitude_deg = 95.0;
  EXPECT_EQ(error_of([&] { simulate_landing(c, g); }),
            "primary.latitude_deg must be finite and in (-90, 90); received 95");
  c = corrected_config();
  c.step_s = 0.0;
  EXPECT_EQ(error_of([&] { simulate_landing(c, g); }),
            "step_s must be finite and in (0, guidance_period_s = 10] s; received 0");
  EXPECT_EQ(error_of([&] { simulate_landing(corrected_config(), GuidanceLaw{}); }),
            "guidance law must be set (received an empty function)");
}

TEST(Landing, TargetAboveVehicleWithoutThrustIsInfeasible) {
  // A target 20 km above the vehicle with a_T = 1 m/s^2 < g: guidance reports infeasible, the
  // flight ends with GuidanceFailed and the reason, and nothing is NaN.
  LandingConfig c = corrected_config();
  c.primary.altitude_m = 26000.0;
  c.accel = {1.0, 1.0};
  const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
  EXPECT_EQ(r.outcome.status, LandingStatus::GuidanceFailed);
  EXPECT_NE(r.outcome.failure_reason, descent::InfeasibleReason::None);
  EXPECT_EQ(r.outcome.guidance_failures, 1);
  expect_no_nan(r.outcome);
  for (const auto& s : r.trajectory) EXPECT_TRUE(std::isfinite(s.thrust_accel_mps2));
}

TEST(Landing, FailingGuidanceNeverFliesNaN) {
  // A law that returns NaN coefficients after its first call: the sim keeps the last good
  // command, counts the failures, and the flight ends without a NaN anywhere.
  const auto good = constant_acceleration_guidance();
  int calls = 0;
  GuidanceLaw bad = [&](const descent::DescentProblem& p, const GuidanceContext&) {
    descent::DescentSolution s = good(p, GuidanceContext{});
    if (++calls > 1) s.c_v = Vec3::Constant(std::nan(""));
    return s;
  };
  const LandingResult r = simulate_landing(corrected_config(), bad);
  EXPECT_GT(r.outcome.guidance_failures, 0);
  expect_no_nan(r.outcome);
  for (const auto& s : r.trajectory) {
    EXPECT_TRUE(std::isfinite(s.thrust_accel_mps2));
    EXPECT_TRUE(std::isfinite(s.thrust_pitch_deg));
  }
}

TEST(Landing, VehicleCurvilinearGuidanceFrameReachesTargets) {
  // The eq 109 reading in which the topocentric frame moves with the vehicle (curvilinear
  // range / altitude coordinates): primary and divert reached horizontally within 1 m and
  // 0.5 m/s, the vertical miss bounded by the open-loop gravity mismatch.
  for (bool divert : {false, true}) {
    LandingConfig c = corrected_config();
    c.guidance_frame = GuidanceFrame::VehicleCurvilinear;
    if (divert) c.divert = rea_bishop_divert_target();
    const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
    const LandingOutcome& o = r.outcome;
    ASSERT_EQ(o.status, LandingStatus::Completed) << "divert " << divert;
    EXPECT_EQ(o.guidance_failures, 0);
    EXPECT_EQ(o.redesignated, divert);
    EXPECT_LT(o.final.range_m, 1.0);
    EXPECT_LT(o.final.horizontal_speed_mps, 0.5);
    EXPECT_LT(o.final.velocity_error_mps, 0.5);
    // vertical miss: above the target and below the open-loop bound dg T^2 / 2 with
    // dg = 1.635 - GM/(R + 100 m)^2 and the longest open-loop phase T = 20 s
    const double rr = c.planet.radius + 100.0;
    const double dg = 1.635 - c.planet.gm / (rr * rr);
    const double T = c.open_loop_tgo_s + c.guidance_period_s;
    EXPECT_GT(o.final.altitude_m, 100.0);
    EXPECT_LT(o.final.altitude_m - 100.0, 0.5 * dg * T * T);
    // first call: the vehicle sits at the Table 1 geocentric altitude in this frame
    ASSERT_FALSE(r.calls.empty());
    EXPECT_NEAR(r.calls.front().position.z(), 6000.0, 1e-6);
  }
}
