// The OPBURN chain from the planner's estimates alone (costate estimate -> omega -> inverse
// square) on the geosynchronous transfer of NASA TN D-7882 Tables IV-V, and the continuation in
// thrust that goes beyond the paper (T/W 0.1 with three burns; T/W 3 and 10 towards the
// impulsive bound).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "opburn_cases.hpp"
#include "optimality_certificate.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace to = targetkit::optimal;
using targetkit::SolveStatus;

namespace {
constexpr double kImpulsiveBound = 4249.9;  // issue 5: Hohmann with a 2.22 / 26.78 deg split

// Table V's two-burn estimate with t2 = 1650 s (see opburn_cases::geo_transfer_estimate).
to::MultiburnProblem two_burn_estimate(double thrust_N = 133447.0) {
  return opburn_cases::geo_transfer_estimate(2, thrust_N);
}

to::MultiburnOptions options() {
  to::MultiburnOptions o;
  o.max_iterations = 1000;
  return o;
}

const to::StageReport& stage(const to::MultiburnResult& r, to::Stage s) {
  for (const auto& st : r.stages) {
    if (st.stage == s) return st;
  }
  throw std::runtime_error("stage missing");
}

}  // namespace

// Table V "initial estimate" columns: with t2 = 1650 s the costate-estimate trajectory gives
// burn dV 3163 / 2329 m/s and an intermediate orbit of 420 x 126 725 km.
TEST(MultiburnChain, TwoBurnEstimateMatchesTableVEstimateColumn) {
  auto p = two_burn_estimate();
  p.stages = {to::Stage::CostateEstimate};
  const auto r = to::solve_multiburn(p);
  const auto& st = r.stages.at(0);
  ASSERT_EQ(st.burns.size(), 2u);
  EXPECT_NEAR(st.burns[0].dv_mps, 3163.0, 10.0);
  EXPECT_NEAR(st.burns[1].dv_mps, 2329.0, 10.0);
  ASSERT_EQ(st.intermediate_orbits.size(), 1u);
  EXPECT_NEAR(st.intermediate_orbits[0].perigee_altitude_km, 420.0, 10.0);
  // The apogee of a near-escape orbit is sensitive: 121 570 km against 126 725 km (4 %).
  EXPECT_NEAR(st.intermediate_orbits[0].apogee_altitude_km, 126725.0, 0.05 * 126725.0);
}

// Table V, two burns: the full chain from the planner's estimate reproduces the inverse-square
// column (dV 4269 m/s, split 2.15 / 26.85 deg, first burn 1005-1637 s).
TEST(MultiburnChain, TwoBurnConvergesFromThePlannersEstimate) {
  // 200 samples per arc: the certificate integrates the mass multiplier along the samples, and
  // with 40 its quadrature error (~3e-8 of H on these 600 s burns) is above the 1e-8 test.
  auto o = options();
  o.samples_per_arc = 200;
  const auto r = to::solve_multiburn(two_burn_estimate(), o);
  ASSERT_EQ(r.solve.status, SolveStatus::Converged) << r.solve.message;
  EXPECT_EQ(stage(r, to::Stage::Omega).solve.status, SolveStatus::Converged);
  EXPECT_NEAR(stage(r, to::Stage::Omega).total_dv_mps, 4283.0, 3.0);
  EXPECT_NEAR(r.total_dv_mps, 4269.0, 3.0);
  ASSERT_EQ(r.burns.size(), 2u);
  EXPECT_NEAR(r.burns[0].inclination_change_deg, 2.15, 0.1);
  EXPECT_NEAR(r.burns[1].inclination_change_deg, 26.85, 0.1);
  EXPECT_NEAR(r.switch_times_s[1], 1005.0, 10.0);
  EXPECT_NEAR(r.switch_times_s[2], 1637.0, 10.0);
  EXPECT_GT(r.total_dv_mps, kImpulsiveBound);
  opburn_cases::expect_optimality_certificate(r, 1e-5, 1e-8);
}

// With the printed t2 = 1050 s (a 150 s first burn, apogee 2 166 km) the chain does not reach
// the solution; it must say so, with its history, and not claim convergence.
TEST(MultiburnChain, PrintedTwoBurnEstimateReportsNonConvergence) {
  auto p = opburn_cases::geo_transfer(2);
  to::MultiburnOptions o;
  o.max_iterations = 100;
  const auto r = to::solve_multiburn(p, o);
  EXPECT_NE(r.solve.status, SolveStatus::Converged);
  EXPECT_FALSE(r.solve.history.empty());
  EXPECT_NE(r.solve.message.find("max |f|"), std::string::npos) << r.solve.message;
}

// Table V, three burns, from the planner's estimate: dV 4255 m/s and the 1.17 / 1.03 / 26.8 deg
// split.
TEST(MultiburnChain, ThreeBurnConvergesFromThePlannersEstimate) {
  const auto r = to::solve_multiburn(opburn_cases::geo_transfer(3), options());
  ASSERT_EQ(r.solve.status, SolveStatus::Converged) << r.solve.message;
  EXPECT_NEAR(r.total_dv_mps, 4255.0, 3.0);
  ASSERT_EQ(r.burns.size(), 3u);
  EXPECT_NEAR(r.burns[0].inclination_change_deg, 1.17, 0.1);
  EXPECT_NEAR(r.burns[1].inclination_change_deg, 1.03, 0.1);
  EXPECT_NEAR(r.burns[2].inclination_change_deg, 26.8, 0.1);
  EXPECT_GT(r.total_dv_mps, kImpulsiveBound);
}

// The split of the perigee dV between the first two burns is nearly free: J' has a long curved
// valley there, along which the plain step of eq A12 creeps (318 iterations of the omega stage).
// With the geodesic acceleration the omega stage from the planner's three-burn estimate needs a
// fraction of that and reaches the same extremal; every accelerated step met the
// 2 |a| <= 0.75 |v| criterion, and without the option no step is accelerated.
TEST(MultiburnChain, GeodesicAccelerationFollowsTheNearlyFreePerigeeSplit) {
  auto p = opburn_cases::geo_transfer(3);
  p.stages = {to::Stage::CostateEstimate, to::Stage::Omega};
  auto o = options();
  const auto fast = to::solve_multiburn(p, o);
  o.geodesic_acceleration = false;
  const auto plain = to::solve_multiburn(p, o);
  ASSERT_EQ(fast.solve.status, SolveStatus::Converged) << fast.solve.message;
  ASSERT_EQ(plain.solve.status, SolveStatus::Converged) << plain.solve.message;
  const int n_fast = stage(fast, to::Stage::Omega).solve.iterations;
  const int n_plain = stage(plain, to::Stage::Omega).solve.iterations;
  EXPECT_LE(n_fast, 60);
  EXPECT_LE(4 * n_fast, n_plain);
  EXPECT_NEAR(fast.total_dv_mps, plain.total_dv_mps, 1e-6);
  ASSERT_EQ(fast.switch_times_s.size(), plain.switch_times_s.size());
  for (std::size_t k = 0; k < fast.switch_times_s.size(); ++k) {
    EXPECT_NEAR(fast.switch_times_s[k], plain.switch_times_s[k], 0.01) << "t" << k;
  }
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(fast.costate[i], plain.costate[i], 1e-6) << i;
  auto value = [](const targetkit::IterationRecord& h, const std::string& name) {
    for (const auto& [key, v] : h.values) {
      if (key == name) return v;
    }
    throw std::runtime_error("history value missing: " + name);
  };
  int accelerated = 0;
  for (const auto& h : fast.solve.history) {
    if (h.note != "omega" || value(h, "accelerated") == 0.0) continue;
    ++accelerated;
    EXPECT_LE(value(h, "acceleration_ratio"), 0.75) << "iteration " << h.iteration;
  }
  EXPECT_GT(accelerated, n_fast / 2);
  for (const auto& h : plain.solve.history) {
    if (h.note == "omega") EXPECT_EQ(value(h, "accelerated"), 0.0);
  }
}

// Beyond the paper (CONCLUSIONS, recommendation 3): the three-burn case at T/W 0.1 with the
// inverse-square program, by continuation in thrust from the T/W 0.3 chain. Every solve
// converges, dV rises monotonically as thrust falls and stays above the impulsive bound, and
// the T/W 0.1 answer passes the optimality certificate.
TEST(MultiburnChain, ThreeBurnAtThrustToWeightPointOneByContinuation) {
  auto p = opburn_cases::geo_transfer(3, 44482.0);
  p.thrust_continuation = to::ThrustContinuation{133447.0, 0.85};
  const auto r = to::solve_multiburn(p, options());
  ASSERT_EQ(r.solve.status, SolveStatus::Converged) << r.solve.message;
  ASSERT_GE(r.continuation.size(), 2u);
  EXPECT_NEAR(r.continuation.front().thrust_to_weight, 0.3, 1e-3);
  EXPECT_NEAR(r.continuation.back().thrust_to_weight, 0.1, 1e-3);
  double previous = 0.0;
  for (const auto& c : r.continuation) {
    if (c.status != SolveStatus::Converged) continue;
    EXPECT_GT(c.total_dv_mps, previous) << "T = " << c.thrust_N;
    previous = c.total_dv_mps;
  }
  EXPECT_EQ(r.stages.back().stage, to::Stage::InverseSquare);
  EXPECT_GT(r.total_dv_mps, 4255.0);
  ASSERT_EQ(r.burns.size(), 3u);
  EXPECT_NEAR(r.burns[0].inclination_change_deg + r.burns[1].inclination_change_deg +
                  r.burns[2].inclination_change_deg,
              29.0, 0.01);
  opburn_cases::expect_optimality_certificate(r, 1e-5, 1e-8);
}

// Segmented omega (beyond the paper, its recommendation 1: "segment thrust arcs in the omega
// program ... reinitializing the gravity approximation"), with the correction kicks of
// omega_segment: on the three-burn T/W 0.1 case, where the single-segment omega solution is
// 55 m/s off and no starting iterate for the inverse-square program, the segmented omega
// solution converges to the inverse-square one at second order in the segment length.
TEST(MultiburnChain, SegmentedOmegaConvergesToTheInverseSquareSolutionAtLowThrust) {
  auto p = opburn_cases::geo_transfer(3, 44482.0);
  p.thrust_continuation = to::ThrustContinuation{133447.0, 0.85};
  const auto is = to::solve_multiburn(p, options());
  ASSERT_EQ(is.solve.status, SolveStatus::Converged) << is.solve.message;
  double gap[2];
  for (int i = 0; i < 2; ++i) {
    auto q = opburn_cases::geo_transfer(3, 44482.0);
    q.stages = {to::Stage::Omega};
    q.initial_costate = is.costate;
    q.initial_switch_times_s.assign(is.switch_times_s.begin() + 1, is.switch_times_s.end());
    auto o = options();
    o.omega_segments = 8 << i;  // 8, 16
    const auto om = to::solve_multiburn(q, o);
    ASSERT_EQ(om.solve.status, SolveStatus::Converged) << om.solve.message;
    gap[i] = std::abs(om.total_dv_mps - is.total_dv_mps);
  }
  EXPECT_GT(gap[0] / gap[1], 3.0) << gap[0] << " " << gap[1];
  EXPECT_LT(gap[1], 1.5);
}

// Issue 5, beyond the paper 3 (segmented omega seeding): at T/W 0.1 the plain chain from Table
// V's estimates stretched by the thrust ratio, with 16 omega segments, converges with the
// inverse-square program for two and three burns, to the solutions the continuation in thrust
// reaches (scenarios/geo-transfer-low-thrust-segmented.yaml). With the paper's single-segment
// omega the three-burn inverse-square stage does not converge from the omega solution, as the
// paper reports.
TEST(MultiburnChain, SegmentedOmegaSeedsTheInverseSquareProgramAtThrustToWeightPointOne) {
  for (int burns : {2, 3}) {
    auto cont = opburn_cases::geo_transfer_estimate(burns, 44482.0);
    cont.thrust_continuation = to::ThrustContinuation{133447.0, 0.85};
    const auto rc = to::solve_multiburn(cont, options());
    ASSERT_EQ(rc.solve.status, SolveStatus::Converged) << rc.solve.message;
    auto p = opburn_cases::geo_transfer_estimate(burns, 44482.0);
    opburn_cases::stretch_burns(p, 3.0);  // estimates for T/W 0.3
    auto o = options();
    o.omega_segments = 16;
    const auto r = to::solve_multiburn(p, o);
    ASSERT_EQ(r.solve.status, SolveStatus::Converged) << burns << " burns: " << r.solve.message;
    EXPECT_NEAR(r.total_dv_mps, rc.total_dv_mps, 1e-3) << burns << " burns";
    for (std::size_t k = 1; k + 1 < r.switch_times_s.size(); ++k) {
      EXPECT_NEAR(r.switch_times_s[k], rc.switch_times_s[k], 0.05) << burns << " burns, t" << k;
    }
    EXPECT_LT(std::abs(stage(r, to::Stage::Omega).total_dv_mps - r.total_dv_mps), 10.0);
    if (burns == 3) {
      // The paper's chain (one omega segment, no fallback) fails in the inverse-square stage;
      // with the default segmented fallback the same chain recovers the solution.
      o.omega_segments = 1;
      o.omega_fallback_segments = 0;
      const auto one = to::solve_multiburn(p, o);
      EXPECT_EQ(stage(one, to::Stage::Omega).solve.status, SolveStatus::Converged);
      EXPECT_NE(one.solve.status, SolveStatus::Converged);
      o.omega_fallback_segments = 16;
      const auto fallback = to::solve_multiburn(p, o);
      ASSERT_EQ(fallback.solve.status, SolveStatus::Converged) << fallback.solve.message;
      EXPECT_NEAR(fallback.total_dv_mps, rc.total_dv_mps, 1e-3);
      EXPECT_NE(fallback.solve.message.find("16 segments"), std::string::npos)
          << fallback.solve.message;
    }
  }
}

// Issue 5: at T/W 3 and 10 the two-burn finite solution approaches the impulsive optimum
// (4249.9 m/s, 2.22 deg at perigee) from above.
TEST(MultiburnChain, TwoBurnApproachesTheImpulsiveBoundAtHighThrust) {
  const double weight = 45360.0 * 9.80665;
  double split = 0.0;
  const double bound =
      to::impulsive_hohmann_plane_change(opburn_cases::kMu, 6655965.0, 42164047.0, 29.0, &split);
  double previous_gap = 1e9;
  for (double tw : {0.3, 3.0, 10.0}) {
    auto p = two_burn_estimate(tw * weight);
    p.burns = two_burn_estimate().burns;  // the planner's estimate is for T/W 0.3
    if (tw != 0.3) p.thrust_continuation = to::ThrustContinuation{133447.0, 0.85};
    const auto r = to::solve_multiburn(p, options());
    ASSERT_EQ(r.solve.status, SolveStatus::Converged) << "T/W " << tw << ": " << r.solve.message;
    const double gap = r.total_dv_mps - bound;
    EXPECT_GT(gap, 0.0) << "T/W " << tw;
    EXPECT_LT(gap, previous_gap) << "T/W " << tw;
    previous_gap = gap;
    if (tw == 10.0) {
      EXPECT_LT(gap, 0.2);
      EXPECT_NEAR(r.burns[0].inclination_change_deg, split, 0.02);
    }
  }
}

// The omega program traced down in thrust (thrust_continuation.stage = omega; the omega columns
// of Tables VI and VII, withheld in our copy): at T/W 0.2 with three burns the omega solution
// reached by continuation from T/W 0.3 is the one the chain reaches from the planner's
// estimates stretched to that thrust, two different paths. Its dV lies above the inverse-square
// optimum at that thrust (4260.96 m/s), by more than at T/W 0.3 (the omega gravity error grows
// with the burn length), and it still splits the plane change 1.1 / 1.1 / 26.8 deg.
TEST(MultiburnChain, OmegaContinuationReachesTheOmegaSolutionOfTheStretchedEstimate) {
  auto cont = opburn_cases::geo_transfer(3, 88964.0);
  to::ThrustContinuation tc{133447.0, 0.85};
  tc.stage = to::Stage::Omega;
  cont.thrust_continuation = tc;
  const auto rc = to::solve_multiburn(cont, options());
  ASSERT_EQ(rc.solve.status, SolveStatus::Converged) << rc.solve.message;
  EXPECT_EQ(rc.stages.back().stage, to::Stage::Omega);
  auto direct = opburn_cases::geo_transfer(3, 88964.0);
  direct.stages = {to::Stage::CostateEstimate, to::Stage::Omega};
  opburn_cases::stretch_burns(direct, 1.5);  // Table V's estimate, stretched by 0.3 / 0.2
  const auto rd = to::solve_multiburn(direct, options());
  ASSERT_EQ(rd.solve.status, SolveStatus::Converged) << rd.solve.message;
  EXPECT_NEAR(rc.total_dv_mps, rd.total_dv_mps, 1e-6);
  for (std::size_t k = 1; k < rc.switch_times_s.size() - 1; ++k) {
    EXPECT_NEAR(rc.switch_times_s[k], rd.switch_times_s[k], 1e-3) << k;
  }
  EXPECT_GT(rc.total_dv_mps, 4260.96 + 1.0);
  ASSERT_EQ(rc.burns.size(), 3u);
  EXPECT_NEAR(rc.burns[2].inclination_change_deg, 26.8, 0.1);
}

TEST(MultiburnChain, InvalidContinuationIsRejectedWithItsValue) {
  auto p = opburn_cases::geo_transfer(3, 44482.0);
  p.thrust_continuation = to::ThrustContinuation{133447.0, 1.2};
  try {
    (void)to::solve_multiburn(p);
    FAIL() << "expected InputError";
  } catch (const targetkit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("step_ratio must be in (0, 1), got 1.2"),
              std::string::npos)
        << e.what();
  }
  p.thrust_continuation = to::ThrustContinuation{-1.0, 0.85};
  EXPECT_THROW((void)to::solve_multiburn(p), targetkit::InputError);
  to::ThrustContinuation estimate_stage{133447.0, 0.85};
  estimate_stage.stage = to::Stage::CostateEstimate;
  p.thrust_continuation = estimate_stage;
  EXPECT_THROW((void)to::solve_multiburn(p), targetkit::InputError);
}
