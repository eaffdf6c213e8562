// A targeting problem written from scratch (issue 12, "targeting problems written by the user"):
// a two-burn LEO-to-GEO transfer in the two-body + J2 Earth model with apse, altitude and ΔV-sum
// constraints, built as the scenario `leo-geo-two-burn-j2.yaml` describes it. Checked: its Level
// II Jacobian against differences through Level I, the solve, and the answer re-flown.
#include <gtest/gtest.h>

#include <cmath>

#include "design_vector.hpp"
#include "targetkit/core/body.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/custom_problem.hpp"

namespace {
using namespace targetkit;
using namespace targetkit::targeting;

// Hohmann sketch (two-body, equatorial): LEO 300 km, burn 1 at 1200 s, two points on the
// ellipse, burn 2 at apogee, two points a quarter and a half GEO period later.
CustomProblemSpec leo_geo() {
  const double gm = body_data(Body::Earth).gm, re = body_data(Body::Earth).radius;
  const double r0 = re + 300e3, rg = 42164.17e3;
  const double v0 = std::sqrt(gm / r0), n0 = v0 / r0;
  const double a = 0.5 * (r0 + rg), e = (rg - r0) / (rg + r0), p = a * (1 - e * e);
  const double h = std::sqrt(gm / p), nt = std::sqrt(gm / (a * a * a));
  const double vg = std::sqrt(gm / rg), ng = vg / rg;
  const double t1 = 1200.0, th1 = n0 * t1;
  auto circle = [](double r, double v, double th) {
    Vec6 x;
    x << r * std::cos(th), r * std::sin(th), 0, -v * std::sin(th), v * std::cos(th), 0;
    return x;
  };
  auto ellipse = [&](double nu, double& t) {
    const double r = p / (1 + e * std::cos(nu)), th = th1 + nu;
    const double vr = h * e * std::sin(nu), vt = h * (1 + e * std::cos(nu));
    const double big_e =
        nu < M_PI ? 2 * std::atan(std::sqrt((1 - e) / (1 + e)) * std::tan(nu / 2)) : M_PI;
    t = t1 + (big_e - e * std::sin(big_e)) / nt;
    Vec6 x;
    x << r * std::cos(th), r * std::sin(th), 0, vr * std::cos(th) - vt * std::sin(th),
        vr * std::sin(th) + vt * std::cos(th), 0;
    return x;
  };
  CustomProblemSpec s;
  s.model.type = CustomModelSpec::Type::TwoBodyJ2;
  s.model.central = Body::Earth;
  auto add = [&](const char* name, double t, const Vec6& x) {
    PatchPoint q;
    q.name = name;
    q.t = t;
    q.r = x.head<3>();
    q.v_minus = q.v_plus = x.tail<3>();
    s.points.push_back(q);
  };
  add("LEO", 0.0, circle(r0, v0, 0.0));
  add("burn-1", t1, circle(r0, v0, th1));
  double t = 0.0;
  s.points.back().maneuver = true;
  s.points.back().v_plus = ellipse(0.0, t).tail<3>();
  Vec6 x = ellipse(M_PI / 3, t);
  add("transfer-1", t, x);
  x = ellipse(2 * M_PI / 3, t);
  add("transfer-2", t, x);
  x = ellipse(M_PI, t);
  const double ta = t;
  add("burn-2", ta, x);
  s.points.back().maneuver = true;
  s.points.back().v_plus = circle(rg, vg, th1 + M_PI).tail<3>();
  const double pg = 2 * M_PI / ng;
  add("geo-1", ta + 0.25 * pg, circle(rg, vg, th1 + M_PI + 0.5 * M_PI));
  add("geo-2", ta + 0.5 * pg, circle(rg, vg, th1 + 2 * M_PI));
  s.points.front().free_position = {false, false, false};
  s.points.front().free_epoch = false;
  s.points.front().mass = 2000.0;
  using T = CustomConstraintSpec::Type;
  CustomConstraintSpec c;
  c.type = T::FixedVelocity;
  c.point = 0;
  c.velocity = s.points.front().v_plus;
  c.tolerance = 1e-4;
  s.constraints.push_back(c);
  c = {};
  c.type = T::Apse;
  c.point = 4;
  c.tolerance = 1e-3;
  s.constraints.push_back(c);
  c.point = 6;
  s.constraints.push_back(c);
  c = {};
  c.type = T::MinimumAltitude;
  c.point = 6;
  c.value = 35786e3;
  c.tolerance = 1.0;
  s.constraints.push_back(c);
  c = {};
  c.type = T::DeltaVSum;
  c.value = 4000.0;
  c.tolerance = 1e-4;
  s.constraints.push_back(c);
  s.targeter.velocity_tolerance = 1e-4;
  s.targeter.level1.position_tolerance = 1e-3;
  s.targeter.impulsive_isp_s = 320.0;
  s.targeter.time_scale = 100.0;  // as the scenario: 100 s of epoch weigh as 1 km
  return s;
}

TEST(CustomProblem, LeoGeoJacobianMatchesFiniteDifferencesThroughLevelOne) {
  CustomProblemSpec spec = leo_geo();
  // Level I converged far below the difference steps, so that its residual is not the noise.
  spec.targeter.level1.position_tolerance = 1e-7;
  spec.targeter.level1.max_iterations = 60;
  const TwoLevelTargeter tlt = make_custom_targeter(spec);
  auto base = spec.points;
  const auto l1 = tlt.level1(base);
  ASSERT_TRUE(l1.converged) << l1.message;
  VecX slacks = tlt.initial_slacks(base);
  slacks.setConstant(0.3);  // away from the slack's zero derivative
  const Level2System sys = tlt.level2_system(base, l1.ends, slacks);
  const auto& lay = sys.layout;
  const VecX x = level2_fd::design_vector(lay, base, slacks, 1e3);
  VecX scale = VecX::Ones(lay.design_size());
  for (int i = 0; i < lay.point_count(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (lay.design_r(i, k) >= 0) scale[lay.design_r(i, k)] = 1e3;
    }
  }
  const auto fun = level2_fd::errors_through_level1(tlt, base, slacks, lay, 1e3);
  targetkit::test_support::DerivativeCheckOptions co;
  co.rel_tol = 1e-4;
  co.abs_tol = 1e-6;
  co.steps = VecX::Constant(x.size(), 1e-3);  // 1 m, 1 ms
  const auto rep = targetkit::test_support::check_jacobian(fun, x, sys.df * scale.asDiagonal(), co);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// The solve meets every constraint, lands near the Hohmann ΔV (3.8926 km/s two-body; J2 moves
// it by about a metre per second), and one continuous propagation through the answer with the
// two impulses meets every patch point.
TEST(CustomProblem, LeoGeoConvergesAndTheAnswerReflies) {
  const CustomProblemSpec spec = leo_geo();
  const CustomSolution sol = solve_custom_problem(spec);
  ASSERT_EQ(sol.solved.result.status, SolveStatus::Converged) << sol.solved.result.message;
  EXPECT_LE(sol.solved.result.iterations, 10);
  for (const auto& c : sol.solved.result.constraints) EXPECT_TRUE(c.satisfied) << c.name;
  const auto& q = sol.solved.points;
  EXPECT_NEAR(DeltaVSumLimit::delta_v_sum(q), 3892.6, 5.0);
  // Final orbit: apses at burn 2 and half a revolution later, radius >= GEO - 1 m.
  const double rg = body_data(Body::Earth).radius + 35786e3;
  EXPECT_GE(q[6].r.norm(), rg - 1.0);
  EXPECT_LT(std::abs(q[4].r.dot(q[4].v_plus)) / (q[4].r.norm() * q[4].v_plus.norm()), 1e-9);
  EXPECT_LT(std::abs(q[6].r.dot(q[6].v_minus)) / (q[6].r.norm() * q[6].v_minus.norm()), 1e-9);
  EXPECT_LT(sol.reflight.max_position_gap, 1.0);
  EXPECT_LT(sol.reflight.max_velocity_gap, 1e-3);
  // The report: two impulsive maneuvers with rocket-equation propellant on the mass chain.
  const SolveResult r = custom_problem_report(spec, sol, 0.0, 10);
  ASSERT_EQ(r.maneuvers.size(), 2u);
  const double c = 320.0 * constants::kG0;
  EXPECT_NEAR(r.maneuvers[0].propellant_kg, 2000.0 * (1 - std::exp(-r.maneuvers[0].dv_mps / c)),
              1e-9);
  EXPECT_EQ(r.trajectory.rows.size(), 6u * 9u + 1u);
}

}  // namespace
