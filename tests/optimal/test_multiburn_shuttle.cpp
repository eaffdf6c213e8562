// Shuttle abort-once-around (OPBURN, NASA TN D-7882 Table I; Tables II and III).
// Inputs per /work/shared/papers/ERRATA.md: final radius 6 490 941 m (the English column of
// Table I), initial flight-path angle 0.2 deg. The errata also gives an independent
// direct-shooting solution with these inputs: switch times 88.9 / 168.7 / 2718.2 / 2778.5 s,
// dV 38.9 + 29.7 = 68.6 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "opburn_cases.hpp"
#include "optimality_certificate.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace to = targetkit::optimal;

namespace {

const to::MultiburnResult& example1() {
  static const to::MultiburnResult kResult = to::solve_multiburn(opburn_cases::shuttle_aoa(1));
  return kResult;
}

const to::StageReport& stage(const to::MultiburnResult& r, to::Stage s) {
  for (const auto& st : r.stages) {
    if (st.stage == s) return st;
  }
  throw std::runtime_error("stage missing");
}

}  // namespace

// Table II, "Initial estimate" column: the costate produced by the estimation routine (eqs
// 47-59, Figure 1) from the planner's times (1, 95, 2413, 2460 s; posigrade then retrograde)
// and the burns it gives. The costate is printed to 3 decimals in the paper's units
// (length = Earth radius, |P(t1)| = 1).
TEST(MultiburnShuttle, CostateEstimateReproducesTableIIInitialColumn) {
  const auto& est = stage(example1(), to::Stage::CostateEstimate);
  const double paper[6] = {-0.226, 0.974, 0.0, -0.385, -0.127, 0.0};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(est.costate[i], paper[i], 1.5e-3) << "lambda " << i + 1;
  ASSERT_EQ(est.burns.size(), 2u);
  EXPECT_NEAR(est.burns[0].dv_mps, 45.8, 0.3);
  EXPECT_NEAR(est.burns[1].dv_mps, 23.1, 0.3);
  EXPECT_NEAR(est.total_dv_mps, 69.0, 0.3);
  ASSERT_EQ(est.intermediate_orbits.size(), 1u);
  EXPECT_NEAR(est.intermediate_orbits[0].perigee_altitude_km, 89.3, 1.0);
  // Measured 196.7 km against the printed 197.8 km (the only estimate figure off by > 1 km).
  EXPECT_NEAR(est.intermediate_orbits[0].apogee_altitude_km, 197.8, 1.5);
}

// Table II, omega and inverse-square columns: costate, intermediate orbit.
TEST(MultiburnShuttle, OmegaAndInverseSquareCostateAndOrbitMatchTableII) {
  const auto& r = example1();
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged) << r.solve.message;
  const double paper[6] = {-0.271, 0.854, 0.0, -0.443, -0.033, 0.0};  // both columns
  for (auto s : {to::Stage::Omega, to::Stage::InverseSquare}) {
    const auto& st = stage(r, s);
    EXPECT_EQ(st.solve.status, targetkit::SolveStatus::Converged) << st.solve.message;
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(st.costate[i], paper[i], 1.5e-3) << to::to_string(s) << " lambda " << i + 1;
    }
    ASSERT_EQ(st.intermediate_orbits.size(), 1u);
    EXPECT_NEAR(st.intermediate_orbits[0].perigee_altitude_km, 91.3, 1.0);
    EXPECT_NEAR(st.intermediate_orbits[0].apogee_altitude_km, s == to::Stage::Omega ? 171.1 : 171.3,
                1.0);
    // Iterations: the paper needed 13 (omega) and 11 (conjugate gradient, inverse square);
    // reported in docs/validation, bounded here.
    EXPECT_LE(st.solve.iterations, 30);
  }
}

// The inverse-square solution against the errata's independent direct-shooting solution.
TEST(MultiburnShuttle, InverseSquareMatchesIndependentSolution) {
  const auto& st = stage(example1(), to::Stage::InverseSquare);
  const double t[4] = {88.9, 168.7, 2718.2, 2778.5};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(st.switch_times_s[k + 1], t[k], 1.0) << "t" << k + 1;
  EXPECT_NEAR(st.burns[0].dv_mps, 38.9, 0.3);
  EXPECT_NEAR(st.burns[1].dv_mps, 29.7, 0.3);
  EXPECT_NEAR(st.total_dv_mps, 68.6, 0.3);
}

// Table II's switch times and burn ΔV are not reproduced with the corrected metric inputs
// (t1 88.99 vs 87.8 s, t3 2718.3 vs 2711.6 s, dV1 38.88 vs 38.5 m/s), nor by the errata's
// independent solution: docs/validation.md, "AOA, inverse square, metric".

// Table I gives the speeds in both units; the metric column (7833, 7818 m/s) is the English one
// (25 700, 25 650 ft/s) rounded to 1 m/s, and the paper computed in English units. With the
// English speeds both programs reproduce Table II's dV within the 0.3 m/s and its
// intermediate orbit within 1 km. The switch times stay off: t1, t2 by 1.0 s, t3, t4 by 6.3 s
// (docs/validation.md).
TEST(MultiburnShuttle, EnglishUnitSpeedsReproduceTableIIDv) {
  const auto r = to::solve_multiburn(opburn_cases::shuttle_aoa(1, true));
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged) << r.solve.message;
  for (auto s : {to::Stage::Omega, to::Stage::InverseSquare}) {
    const auto& st = stage(r, s);
    ASSERT_EQ(st.burns.size(), 2u);
    EXPECT_NEAR(st.burns[0].dv_mps, 38.5, 0.3) << to::to_string(s);
    EXPECT_NEAR(st.burns[1].dv_mps, s == to::Stage::Omega ? 29.6 : 29.7, 0.3) << to::to_string(s);
    EXPECT_NEAR(st.total_dv_mps, 68.2, 0.3) << to::to_string(s);
    ASSERT_EQ(st.intermediate_orbits.size(), 1u);
    EXPECT_NEAR(st.intermediate_orbits[0].perigee_altitude_km, 91.3, 1.0) << to::to_string(s);
    EXPECT_NEAR(st.intermediate_orbits[0].apogee_altitude_km, s == to::Stage::Omega ? 171.1 : 171.3,
                1.0)
        << to::to_string(s);
  }
}

// Optimality by an independent path: the switching function S (eq 34, with the mass
// multiplier integrated separately along the samples) is zero at every switch, positive on
// burns and negative on coasts; H (eq 32) is constant (= 0) along the converged
// inverse-square trajectory.
TEST(MultiburnShuttle, SwitchingFunctionAndHamiltonianCertifyOptimality) {
  opburn_cases::expect_optimality_certificate(example1(), 1e-6, 1e-8);
}

// Segmented omega arcs (beyond the paper, its recommendation 1): re-initializing the gravity
// approximation along each burn moves the omega solution onto the inverse-square one.
TEST(MultiburnShuttle, SegmentedOmegaApproachesInverseSquare) {
  to::MultiburnProblem p = opburn_cases::shuttle_aoa(1);
  p.stages = {to::Stage::CostateEstimate, to::Stage::Omega};
  to::MultiburnOptions o;
  o.omega_segments = 8;
  const auto seg = to::solve_multiburn(p, o);
  ASSERT_EQ(seg.solve.status, targetkit::SolveStatus::Converged);
  const auto& is = stage(example1(), to::Stage::InverseSquare);
  const auto& one = stage(example1(), to::Stage::Omega);
  for (std::size_t k = 1; k < 5; ++k) {
    EXPECT_NEAR(seg.switch_times_s[k], is.switch_times_s[k], 1.0);
    EXPECT_LT(std::abs(seg.switch_times_s[k] - is.switch_times_s[k]),
              std::abs(one.switch_times_s[k] - is.switch_times_s[k]));
  }
}

// Table I second final state (Table III withheld in our copy): unconstrained, the initial coast
// comes out negative; with the penalty of eq A1 on the initial coast it is nonnegative and the
// total dV is higher.
TEST(MultiburnShuttle, InitialCoastConstraintOfTableIII) {
  const auto free_r = to::solve_multiburn(opburn_cases::shuttle_aoa(2));
  ASSERT_EQ(free_r.solve.status, targetkit::SolveStatus::Converged) << free_r.solve.message;
  EXPECT_LT(free_r.switch_times_s[1], -10.0);
  to::MultiburnProblem p = opburn_cases::shuttle_aoa(2);
  p.nonnegative_arcs = {0};
  const auto con = to::solve_multiburn(p);
  ASSERT_EQ(con.solve.status, targetkit::SolveStatus::Converged) << con.solve.message;
  EXPECT_GE(con.switch_times_s[1], 0.0);
  EXPECT_LT(con.switch_times_s[1], 1.0);  // k = 2501: "minimum arc duration of less than 1 s"
  EXPECT_GT(con.total_dv_mps, free_r.total_dv_mps + 0.1);
  for (auto s : {to::Stage::Omega, to::Stage::InverseSquare}) {
    EXPECT_GE(stage(con, s).switch_times_s[1], 0.0) << to::to_string(s);
  }
}

TEST(MultiburnShuttle, InvalidProblemsAreRejectedWithTheirValues) {
  to::MultiburnProblem p = opburn_cases::shuttle_aoa(1);
  p.thrust_N = -5.0;
  try {
    (void)to::solve_multiburn(p);
    FAIL() << "expected InputError";
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(), "multiburn problem: thrust_N must be > 0, got -5");
  }
  p = opburn_cases::shuttle_aoa(1);
  p.burns[1].cutoff_s = 2000.0;
  try {
    (void)to::solve_multiburn(p);
    FAIL() << "expected InputError";
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "multiburn problem: burns[1].cutoff_estimate_s must be > ignition_estimate_s = "
                 "2413, got 2000");
  }
  p = opburn_cases::shuttle_aoa(1);
  p.nonnegative_arcs = {7};
  EXPECT_THROW((void)to::solve_multiburn(p), targetkit::InputError);
  EXPECT_THROW((void)to::burn_direction_from_string("prograde"), targetkit::InputError);
}
