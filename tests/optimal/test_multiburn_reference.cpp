// Independent check of the OPBURN optimum by direct shooting (src/optimal/reference): a
// transcription that uses no primer-vector condition, solved with Ipopt. Cases: Table I (Shuttle
// AOA, example 1) and Table IV/V (GEO transfer, two burns, T/W 0.3). Inputs per
// /work/shared/papers/ERRATA.md (final radius 6 490 941 m, initial flight-path angle 0.2 deg).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ipopt_options_file.hpp"
#include "opburn_cases.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/optimal/multiburn.hpp"
#include "targetkit/optimal/reference/direct_multiburn.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace to = targetkit::optimal;
namespace tr = targetkit::optimal::reference;

namespace {

void print(const char* tag, const tr::DirectMultiburnResult& d) {
  std::printf("  %-34s %s, %d Ipopt iterations, sum dV %.5f m/s, t1..t2n+1 [s]:", tag,
              d.converged ? "converged" : "NOT converged", d.iterations, d.total_dv_mps);
  for (std::size_t i = 1; i < d.switch_times_s.size(); ++i) {
    std::printf(" %.3f", d.switch_times_s[i]);
  }
  std::printf("\n");
}

const to::MultiburnResult& shuttle_opburn(bool english) {
  static const to::MultiburnResult kEnglish =
      to::solve_multiburn(opburn_cases::shuttle_aoa(1, true));
  static const to::MultiburnResult kMetric =
      to::solve_multiburn(opburn_cases::shuttle_aoa(1, false));
  return english ? kEnglish : kMetric;
}

to::MultiburnProblem geo_problem() { return opburn_cases::geo_transfer_estimate(2); }

const to::MultiburnResult& geo_opburn() {
  static const to::MultiburnResult kResult = to::solve_multiburn(geo_problem());
  return kResult;
}

const tr::DirectMultiburnResult& geo_direct_free() {
  static const tr::DirectMultiburnResult kResult =
      tr::solve_direct(geo_problem(), tr::start_from(geo_opburn()));
  return kResult;
}

}  // namespace

// With no burning (every burn of zero length) the transcription is one Kepler coast from t0 to
// t2n+1: the residual is the Kepler state minus the target, in canonical units.
TEST(DirectShooting, ZeroLengthBurnsReduceToOneKeplerCoast) {
  const auto p = opburn_cases::shuttle_aoa(1, true);
  tr::DirectMultiburnOptions o;
  o.steering_degree = 2;
  const double L = p.initial_state.head<3>().norm();
  const double T = std::sqrt(L * L * L / p.mu);
  std::vector<double> x = {0.3, 0.3, 0.9, 0.9, 1.7};  // t1 .. t5, canonical
  x.resize(5 + 2 * 2 * 3, 0.2);                       // arbitrary steering
  const targetkit::Vec6 res = tr::direct_final_residual(p, o, x);
  const targetkit::Vec6 kep =
      targetkit::propagation::kepler_propagate(p.mu, p.initial_state, 1.7 * T);
  targetkit::Vec6 expect;
  expect << (kep.head<3>() - p.final_state.head<3>()) / L,
      (kep.tail<3>() - p.final_state.tail<3>()) / (L / T);
  EXPECT_LT((res - expect).norm(), 1e-12);
}

TEST(DirectShooting, InvalidStartAndOptionsAreNamed) {
  const auto p = opburn_cases::shuttle_aoa(1, true);
  tr::DirectMultiburnStart s;
  s.switch_times_s = {1.0, 2.0, 3.0};
  EXPECT_THROW(
      {
        try {
          tr::solve_direct(p, s);
        } catch (const targetkit::InputError& e) {
          EXPECT_NE(std::string(e.what()).find("5 switch times"), std::string::npos) << e.what();
          throw;
        }
      },
      targetkit::InputError);
  s = tr::start_from(shuttle_opburn(true));
  tr::DirectMultiburnOptions o;
  o.fixed_switch_times = {{5, 10.0}};
  EXPECT_THROW(tr::solve_direct(p, s, o), targetkit::InputError);
  o = {};
  o.steps_per_burn = 2;
  EXPECT_THROW(tr::solve_direct(p, s, o), targetkit::InputError);
}

// Table II (English-column speeds): started either from OPBURN's inverse-square solution or from
// Table II's printed switch times, the direct solution lands on the inverse-square solution.
TEST(DirectShooting, ShuttleDirectOptimumIsTheInverseSquareSolution) {
  const auto p = opburn_cases::shuttle_aoa(1, true);
  const auto& r = shuttle_opburn(true);
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged);
  std::printf("  OPBURN inverse square: sum dV %.5f m/s, t1..t5:", r.total_dv_mps);
  for (std::size_t i = 1; i < r.switch_times_s.size(); ++i) {
    std::printf(" %.3f", r.switch_times_s[i]);
  }
  std::printf("\n");
  auto from_paper = tr::start_from(r);
  from_paper.switch_times_s = {87.8, 166.9, 2711.6, 2771.8, r.switch_times_s[5]};
  const tr::DirectMultiburnStart starts[2] = {tr::start_from(r), from_paper};
  for (int i = 0; i < 2; ++i) {
    const auto d = tr::solve_direct(p, starts[i]);
    print(i == 1 ? "direct, from Table II's times" : "direct, from OPBURN", d);
    ASSERT_TRUE(d.converged);
    EXPECT_LT(d.final_position_error_m, 1e-3);
    EXPECT_LT(d.final_velocity_error_mps, 1e-6);
    EXPECT_NEAR(d.total_dv_mps, r.total_dv_mps, 1e-4);
    for (int k = 1; k <= 4; ++k) EXPECT_NEAR(d.switch_times_s[k], r.switch_times_s[k], 0.05) << k;
  }
}

// The ERRATA's independent direct-shooting solution (metric-column speeds 7833 / 7818 m/s):
// 88.9 / 168.7 / 2718.2 / 2778.5 s, 68.6 m/s, printed to 0.1 s.
TEST(DirectShooting, ShuttleMetricSpeedsReproduceTheErrataDirectShooting) {
  const auto p = opburn_cases::shuttle_aoa(1, false);
  const auto d = tr::solve_direct(p, tr::start_from(shuttle_opburn(false)));
  print("direct, metric speeds", d);
  ASSERT_TRUE(d.converged);
  const double errata[4] = {88.9, 168.7, 2718.2, 2778.5};
  for (int k = 1; k <= 4; ++k) EXPECT_NEAR(d.switch_times_s[k], errata[k - 1], 0.25) << k;
  EXPECT_NEAR(d.total_dv_mps, 68.6, 0.05);
}

// Table II's printed ignitions (87.8 and 2711.6 s) held fixed, everything else optimized: the
// cost above the free optimum is what the printed times leave on the table. Along the second
// ignition the cost is a parabola: moving t3 by 6 s costs under a millimetre per second.
TEST(DirectShooting, ShuttleTableIIIgnitionsCostMillimetresPerSecond) {
  const auto p = opburn_cases::shuttle_aoa(1, true);
  const auto& r = shuttle_opburn(true);
  const auto start = tr::start_from(r);
  tr::DirectMultiburnOptions o;
  o.fixed_switch_times = {{1, 87.8}, {3, 2711.6}};
  const auto d = tr::solve_direct(p, start, o);
  print("direct, t1 t3 fixed at Table II", d);
  ASSERT_TRUE(d.converged);
  const double penalty = d.total_dv_mps - r.total_dv_mps;
  std::printf("  cost of Table II's ignitions: %.2f mm/s\n", 1e3 * penalty);
  EXPECT_GT(penalty, 0.0);
  EXPECT_LT(penalty, 5e-3);
  double dv[3];
  for (int i = 0; i < 3; ++i) {
    o.fixed_switch_times = {{3, r.switch_times_s[3] + 6.0 * (i - 1)}};
    const auto di = tr::solve_direct(p, start, o);
    ASSERT_TRUE(di.converged);
    dv[i] = di.total_dv_mps;
  }
  const double curvature = (dv[0] - 2.0 * dv[1] + dv[2]) / 36.0;  // d2(sum dV)/dt3^2
  const double vertex = r.switch_times_s[3] - 6.0 * (dv[2] - dv[0]) / (2.0 * 36.0 * curvature);
  std::printf("  sum dV(t3): vertex %.3f s, curvature %.3g m/s per s^2 (6 s: %.2f mm/s)\n", vertex,
              curvature, 1e3 * curvature * 18.0);
  EXPECT_NEAR(vertex, r.switch_times_s[3], 0.1);
  EXPECT_GT(curvature, 0.0);
}

// Table V, two burns, T/W 0.3: the direct solution, from OPBURN's solution or from Table V's
// printed inverse-square times, is OPBURN's; the printed second burn (22 s later) costs a few
// millimetres per second.
TEST(DirectShooting, GeoTwoBurnDirectOptimumIsTheInverseSquareSolution) {
  const auto& r = geo_opburn();
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged);
  const auto& d = geo_direct_free();
  print("direct, from OPBURN", d);
  auto from_paper = tr::start_from(r);
  from_paper.switch_times_s = {1005.0, 1637.0, 20250.0, 20521.0, r.switch_times_s[5]};
  const auto dp = tr::solve_direct(geo_problem(), from_paper);
  print("direct, from Table V's times", dp);
  for (const auto* x : {&d, &dp}) {
    ASSERT_TRUE(x->converged);
    EXPECT_LT(x->final_position_error_m, 1e-2);
    EXPECT_NEAR(x->total_dv_mps, r.total_dv_mps, 1e-3);
    for (int k = 1; k <= 4; ++k) EXPECT_NEAR(x->switch_times_s[k], r.switch_times_s[k], 0.1) << k;
  }
}

TEST(DirectShooting, GeoTwoBurnTableVSecondBurnCostsMillimetresPerSecond) {
  const auto& r = geo_opburn();
  tr::DirectMultiburnOptions o;
  tr::DirectMultiburnStart start = tr::start_from(r);
  start.steering = geo_direct_free().steering;
  o.fixed_switch_times = {{3, 20250.0}};
  // Beside an ipopt.opt that would stop the solve after one iteration: it is not read.
  const targetkit::test_support::IpoptOptionsFileDirectory cwd("targetkit-ipopt-opt-direct",
                                                               "max_iter 1\n");
  const auto d = tr::solve_direct(geo_problem(), start, o);
  print("direct, t3 fixed at Table V", d);
  ASSERT_TRUE(d.converged);
  const double penalty = d.total_dv_mps - r.total_dv_mps;
  std::printf("  cost of Table V's t3 = 20250 s: %.2f mm/s\n", 1e3 * penalty);
  EXPECT_GT(penalty, 0.0);
  EXPECT_LT(penalty, 1e-2);
}

// Table V, three burns, T/W 0.3. With the second burn's ignition t3 held at OPBURN's value the
// direct solution is OPBURN's; walked to Table V's t3 = 10 654 s it reproduces Table V's t1, t2
// and t4, at a cost of millimetres per second: the split of the perigee dV between burns 1 and 2
// is nearly free, which is why our t3 ... t6 differ from Table V's by 100-180 s.
TEST(DirectShooting, GeoThreeBurnTableVTimesLieAlongANearlyFreeSplit) {
  const auto p = opburn_cases::geo_transfer(3);
  const auto r = to::solve_multiburn(p);
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged);
  tr::DirectMultiburnOptions o;
  o.steering_degree = 4;
  const auto d0 = tr::walk_switch_time(p, tr::start_from(r), 3, r.switch_times_s[3], 30.0, o);
  print("direct, t3 fixed at OPBURN's", d0);
  ASSERT_TRUE(d0.converged) << d0.message;
  EXPECT_NEAR(d0.total_dv_mps, r.total_dv_mps, 1e-3);
  for (int k = 1; k <= 6; ++k) EXPECT_NEAR(d0.switch_times_s[k], r.switch_times_s[k], 1.0) << k;
  tr::DirectMultiburnStart s;
  s.switch_times_s.assign(d0.switch_times_s.begin() + 1, d0.switch_times_s.end());
  s.steering = d0.steering;
  const auto dp = tr::walk_switch_time(p, s, 3, 10654.0, 30.0, o);
  print("direct, walked to Table V's t3", dp);
  ASSERT_TRUE(dp.converged) << dp.message;
  const double penalty = dp.total_dv_mps - r.total_dv_mps;
  std::printf("  cost of Table V's t3 = 10654 s: %.2f mm/s\n", 1e3 * penalty);
  EXPECT_GT(penalty, 0.0);
  EXPECT_LT(penalty, 2e-2);
  const double table_v[4] = {1175.0, 1514.0, 10654.0, 10944.0};  // inverse-square t1 ... t4
  for (int k = 1; k <= 4; ++k) EXPECT_NEAR(dp.switch_times_s[k], table_v[k - 1], 3.0) << k;
}

// T/W 0.1 (Table VII withheld; the paper has no inverse-square three-burn solution): the
// inverse-square solutions reached by continuation in thrust are the direct optimum too, two
// burns with every time free, three burns with the second ignition held at ours.
TEST(DirectShooting, GeoLowThrustInverseSquareSolutionsAreTheDirectOptimum) {
  for (int burns : {2, 3}) {
    auto p = opburn_cases::geo_transfer_estimate(burns, 44482.0);
    p.thrust_continuation = to::ThrustContinuation{133447.0, 0.85};
    to::MultiburnOptions mo;
    mo.max_iterations = 1000;
    const auto r = to::solve_multiburn(p, mo);
    ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged) << r.solve.message;
    const auto d = burns == 2
                       ? tr::solve_direct(p, tr::start_from(r))
                       : tr::walk_switch_time(p, tr::start_from(r), 3, r.switch_times_s[3], 30.0);
    print(burns == 2 ? "direct, T/W 0.1, 2 burns" : "direct, T/W 0.1, 3 burns (t3 held)", d);
    ASSERT_TRUE(d.converged) << d.message;
    EXPECT_NEAR(d.total_dv_mps, r.total_dv_mps, 1e-3) << burns;
    for (int k = 1; k <= 2 * burns; ++k) {
      EXPECT_NEAR(d.switch_times_s[k], r.switch_times_s[k], 0.1) << burns << " burns, t" << k;
    }
  }
}
