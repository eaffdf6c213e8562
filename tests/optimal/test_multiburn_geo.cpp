// Geosynchronous transfer (OPBURN, NASA TN D-7882 Table IV; Table V at T/W 0.3), and the
// impulsive bound of the issue (Hohmann with the 29 deg plane change split optimally).
#include <gtest/gtest.h>

#include "opburn_cases.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace to = targetkit::optimal;

namespace {
// Vis-viva, written out here independently of the library: two impulses between circular
// orbits r1, r2 with plane changes s (first) and 29 - s (second).
double hohmann_dv(double mu, double r1, double r2, double s_deg) {
  const double d2r = M_PI / 180.0, a = 0.5 * (r1 + r2);
  const double v1 = std::sqrt(mu / r1), v2 = std::sqrt(mu / r2);
  const double vp = std::sqrt(mu * (2.0 / r1 - 1.0 / a)), va = std::sqrt(mu * (2.0 / r2 - 1.0 / a));
  return std::sqrt(v1 * v1 + vp * vp - 2 * v1 * vp * std::cos(s_deg * d2r)) +
         std::sqrt(va * va + v2 * v2 - 2 * va * v2 * std::cos((29.0 - s_deg) * d2r));
}

const to::MultiburnResult& two_burn() {
  // The inverse-square program run alone from Table V's omega solution (its costate and switch
  // times, final coast ending at the last cutoff).
  static const to::MultiburnResult kResult = [] {
    auto p = opburn_cases::geo_transfer(2);
    targetkit::Vec6 lam;
    lam << 0.699, 0.185, -0.0007, 0.173, 0.651, -0.168;
    p.initial_costate = lam;
    p.initial_switch_times_s = {956, 1591, 20252, 20522, 20522};
    p.stages = {to::Stage::InverseSquare};
    return to::solve_multiburn(p);
  }();
  return kResult;
}

const to::MultiburnResult& three_burn() {
  static const to::MultiburnResult kResult = [] {
    auto p = opburn_cases::geo_transfer(3);
    targetkit::Vec6 lam;
    lam << 0.680, 0.211, 0.00023, 0.205, 0.638, -0.172;
    p.initial_costate = lam;
    p.initial_switch_times_s = {1180, 1518, 10662, 10953, 29656, 29928, 29928};
    // omega then inverse square, each within the default 150 iterations (about 20 each along
    // the nearly free dV split with the geodesic acceleration; 354 and 167 without it).
    p.stages = {to::Stage::Omega, to::Stage::InverseSquare};
    return to::solve_multiburn(p);
  }();
  return kResult;
}
}  // namespace

TEST(MultiburnGeo, ImpulsiveBoundFromVisViva) {
  const double mu = opburn_cases::kMu, r1 = 6655965.0, r2 = 42164047.0;
  // Issue 5: 4249.9 m/s with 2.22 deg at perigee, 26.78 deg at apogee.
  EXPECT_NEAR(hohmann_dv(mu, r1, r2, 2.22), 4249.9, 0.1);
  EXPECT_LT(hohmann_dv(mu, r1, r2, 2.22), hohmann_dv(mu, r1, r2, 2.0));
  EXPECT_LT(hohmann_dv(mu, r1, r2, 2.22), hohmann_dv(mu, r1, r2, 2.45));
  double split = 0.0;
  const double best = to::impulsive_hohmann_plane_change(mu, r1, r2, 29.0, &split);
  EXPECT_NEAR(best, 4249.9, 0.1);
  EXPECT_NEAR(split, 2.22, 0.02);
}

TEST(MultiburnGeo, TwoBurnInverseSquareReproducesTableV) {
  const auto& r = two_burn();
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged) << r.solve.message;
  EXPECT_NEAR(r.total_dv_mps, 4269.0, 3.0);
  ASSERT_EQ(r.burns.size(), 2u);
  EXPECT_NEAR(r.burns[0].inclination_change_deg, 2.15, 0.1);
  EXPECT_NEAR(r.burns[1].inclination_change_deg, 26.85, 0.1);
  EXPECT_NEAR(r.switch_times_s[1], 1005.0, 10.0);
  EXPECT_NEAR(r.switch_times_s[2], 1637.0, 10.0);
  const double lam[6] = {0.691, 0.202, 0.0021, 0.189, 0.647, -0.165};
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(r.costate[i], lam[i], 3e-3) << "lambda " << i + 1;
  ASSERT_EQ(r.intermediate_orbits.size(), 1u);
  EXPECT_NEAR(r.intermediate_orbits[0].perigee_altitude_km, 352.0, 2.0);
  EXPECT_NEAR(r.intermediate_orbits[0].apogee_altitude_km, 35784.0, 2.0);
  // Above the impulsive bound.
  EXPECT_GT(r.total_dv_mps, 4249.9);
}

// Table V's second-burn times (20 250 / 20 521 s) are not reproduced: 20 227.7 / 20 498.1 s
// (docs/validation.md, "GEO 2 burns, T/W 0.3", with the direct-shooting check of the gap).

TEST(MultiburnGeo, ThreeBurnInverseSquareReproducesTableVDvAndPlaneSplit) {
  const auto& r = three_burn();
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged) << r.solve.message;
  EXPECT_NEAR(r.total_dv_mps, 4255.0, 3.0);
  ASSERT_EQ(r.burns.size(), 3u);
  EXPECT_NEAR(r.burns[0].inclination_change_deg, 1.17, 0.1);
  EXPECT_NEAR(r.burns[1].inclination_change_deg, 1.03, 0.1);
  EXPECT_NEAR(r.burns[2].inclination_change_deg, 26.8, 0.1);
  EXPECT_NEAR(r.switch_times_s[1], 1175.0, 10.0);
  EXPECT_NEAR(r.switch_times_s[2], 1514.0, 10.0);
  EXPECT_GT(r.total_dv_mps, 4249.9);
  // Three burns beat two (Table V: 4255 < 4269).
  EXPECT_LT(r.total_dv_mps, two_burn().total_dv_mps);
}

// Table V's later three-burn times (10 654 / 10 944 / 29 756 / 29 848 s) are not reproduced:
// the split of the perigee ΔV between burns 1 and 2 is nearly free (docs/validation.md, "GEO 3
// burns, T/W 0.3").
