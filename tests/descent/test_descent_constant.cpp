// Constant thrust acceleration (Rea & Bishop section X) and its building blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "descent_cases.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/polynomial.hpp"
#include "targetkit/descent/thrust_plane.hpp"

using namespace targetkit;
using namespace targetkit::descent;

namespace {

using descent_cases::kDeg;
using descent_cases::table1;

/// Independent path: fixed-step RK4 of eq 1 with the commanded thrust acceleration.
Vec6 integrate_commands(const DescentSolution& s, int steps) {
  Vec6 x;
  x << s.initial_position, s.initial_velocity;
  const double h = s.time_of_flight / steps;
  auto f = [&](double t, const Vec6& y) {
    Vec6 d;
    d << y.tail<3>(), s.thrust_accel(t) + s.gravity;
    return d;
  };
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    const Vec6 k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
               k4 = f(t + h, x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  return x;
}

/// Brute-force composite Simpson of int u ds and int s u ds (u of eq 15).
PrimerIntegrals simpson(const Vec3& cv, const Vec3& cr, double s1, double s2, int n) {
  PrimerIntegrals out;
  const double h = (s2 - s1) / n;
  for (int i = 0; i <= n; ++i) {
    const double s = s1 + i * h;
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    const Vec3 u = -(cv + cr * s).normalized();
    out.first += w * h / 3 * u;
    out.second += w * h / 3 * s * u;
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------- polynomial root isolation

TEST(DescentPolynomial, FindsAllSimpleRootsInInterval) {
  // (x-1)(x-2)(x-3)(x-4)(x+5): roots 1..4 in [0, 10], -5 outside
  Polynomial<8> p = make_polynomial<8>(1.0);
  for (double r : {1.0, 2.0, 3.0, 4.0, -5.0}) p = p * make_polynomial<8>(-r, 1.0);
  std::array<double, 8> roots{};
  const int n = real_roots_in_interval(p, 0.0, 10.0, roots);
  ASSERT_EQ(n, 4);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(roots[i], i + 1.0, 1e-12);
}

TEST(DescentPolynomial, SeparatesCloseRootPairAndFindsTangency) {
  // close pair 1 and 1 + 1e-6 (sign change between them), tangency at -2 (double root; in
  // floating point it may come out once or as a pair within ~1e-8)
  Polynomial<8> p = make_polynomial<8>(-1.0, 1.0) * make_polynomial<8>(-(1.0 + 1e-6), 1.0);
  p = p * make_polynomial<8>(2.0, 1.0) * make_polynomial<8>(2.0, 1.0);
  std::array<double, 8> roots{};
  const int n = real_roots_in_interval(p, -3.0, 3.0, roots);
  ASSERT_GE(n, 3);
  ASSERT_LE(n, 4);
  EXPECT_NEAR(roots[0], -2.0, 1e-6);
  EXPECT_NEAR(roots[n - 3], -2.0, 1e-6);
  // conditioning: |p'| ~ 9e-6 at the pair, |p| rounding ~ 1e-16 * 14 -> ~1e-10 in x
  EXPECT_NEAR(roots[n - 2], 1.0, 1e-9);
  EXPECT_NEAR(roots[n - 1], 1.0 + 1e-6, 1e-9);
  // no root where there is none: (x^2 + 1)(x - 0.5) has one real root
  const Polynomial<8> q = make_polynomial<8>(1.0, 0.0, 1.0) * make_polynomial<8>(-0.5, 1.0);
  EXPECT_EQ(real_roots_in_interval(q, -10.0, 10.0, roots), 1);
  EXPECT_NEAR(roots[0], 0.5, 1e-14);
}

TEST(DescentPolynomial, RandomQuarticsAgainstKnownRoots) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    double r[4];
    for (double& x : r) x = u(rng);
    std::sort(r, r + 4);
    Polynomial<4> p = make_polynomial<4>(u(rng) + 2.0);  // nonzero leading factor
    for (double x : r) p = p * make_polynomial<4>(-x, 1.0);
    std::array<double, 4> roots{};
    const int n = real_roots_in_interval(p, -1.0, 1.0, roots);
    ASSERT_EQ(n, 4) << "trial " << trial;
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(roots[i], r[i], 1e-7) << "trial " << trial;
  }
}

// ---------------------------------------------------------------- closed-form integrals

TEST(DescentThrustPlane, ClosedFormIntegralsMatchQuadrature) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 100; ++trial) {
    const Vec3 cv(u(rng), u(rng), u(rng));
    const Vec3 cr = Vec3(u(rng), u(rng), u(rng)) * 0.05;
    const PrimerIntegrals a = integrate_thrust_direction(cv, cr, 3.0, 40.0);
    const PrimerIntegrals b = simpson(cv, cr, 3.0, 40.0, 20000);
    // the primer may pass close to zero: Simpson error is larger there, so compare loosely
    EXPECT_LT((a.first - b.first).norm(), 1e-5 * 40.0) << trial;
    EXPECT_LT((a.second - b.second).norm(), 1e-5 * 1600.0) << trial;
  }
}

TEST(DescentThrustPlane, NearlyConstantAndAntiparallelPrimers) {
  // |c_r| tau << |c_v|: quadrature branch; and c_r nearly antiparallel to c_v with the primer
  // staying away from zero (rationalized logarithm).
  const Vec3 cv(1.0, 0.2, -0.3);
  const Vec3 small = Vec3(0.3, -0.1, 0.2) * 1e-7;
  const PrimerIntegrals a = integrate_thrust_direction(cv, small, 0.0, 90.0);
  const PrimerIntegrals b = simpson(cv, small, 0.0, 90.0, 2000);
  EXPECT_LT((a.first - b.first).norm(), 1e-10);
  EXPECT_LT((a.second - b.second).norm(), 1e-8);
  const Vec3 anti = -cv * 0.005 + Vec3(0.0, 0.0, 1e-5);
  const PrimerIntegrals c = integrate_thrust_direction(cv, anti, 0.0, 150.0);
  const PrimerIntegrals d = simpson(cv, anti, 0.0, 150.0, 200000);
  EXPECT_LT((c.first - d.first).norm(), 1e-6);
  EXPECT_LT((c.second - d.second).norm(), 1e-4);
}

TEST(DescentThrustPlane, ParallelPrimerFlipsDirectionAtItsZero) {
  // w = (2 - s) e_z: u = -e_z for s < 2, +e_z for s > 2
  const PrimerIntegrals a = integrate_thrust_direction(Vec3(0, 0, 2), Vec3(0, 0, -1), 0.0, 5.0);
  EXPECT_NEAR(a.first.z(), -2.0 + 3.0, 1e-14);
  EXPECT_NEAR(a.second.z(), -0.5 * 4.0 + 0.5 * (25.0 - 4.0), 1e-13);
}

TEST(DescentThrustPlane, PaperEq27And33AgreeWithDirectIntegrals) {
  // eq 27 with the one-phase constants of eq 33 against the closed-form integrals
  // (V~ = a int u ds, R~ = a int s u ds over [0, tau_o]).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 cv(u(rng), u(rng), 0.0);
    const Vec3 cr = Vec3(u(rng), u(rng), 0.0) * 0.03;
    const double tau = 60.0, a = 5.5;
    const double CV = cv.norm(), CR = cr.norm(), phi = cv.dot(cr) / (CV * CR);
    const OnePhaseConstants k = one_phase_constants(CV, CR, phi, tau, a);
    const TildeVectors t = tilde_from_constants(k, cv, cr);
    const PrimerIntegrals in = integrate_thrust_direction(cv, cr, 0.0, tau);
    EXPECT_LT((t.v_tilde - a * in.first).norm(), 1e-9 * a * tau) << trial;
    EXPECT_LT((t.r_tilde - a * in.second).norm(), 1e-9 * a * tau * tau) << trial;
  }
}

// ---------------------------------------------------------------- section X reduction

TEST(DescentSectionX, CoefficientsWithoutSinFactorVanish) {
  // Rea & Bishop after eq 78 (reference 24): D_S0C3 = D_S0C2 = D_S0C1 = D_S0C0 = 0.
  const DescentProblem p = table1();
  for (double tau : {75.0, 85.0, 95.0, 120.0}) {
    const SectionXEvaluation e = evaluate_section_x(p.position, p.velocity, p.target_position,
                                                    p.target_velocity, p.gravity, 5.5, tau);
    double big = 0.0;
    for (int i = 0; i < 6; ++i) big = std::max(big, std::abs(e.d_coeffs[i]));
    for (int i = 6; i < 10; ++i) EXPECT_LT(std::abs(e.d_coeffs[i]), 1e-13 * big) << tau;
  }
}

TEST(DescentSectionX, CandidatesSatisfyQuarticAndEq80) {
  const DescentProblem p = table1();
  const SectionXEvaluation e = evaluate_section_x(p.position, p.velocity, p.target_position,
                                                  p.target_velocity, p.gravity, 5.5, 85.0);
  ASSERT_GT(e.count, 0);
  for (int i = 0; i < e.count; ++i) {
    const double s = std::sin(e.candidates[i].theta_cv);
    double q = 0.0, m = 0.0;
    for (int k = 4; k >= 0; --k) {
      q = q * s + e.quartic[k];
      m = m * std::abs(s) + std::abs(e.quartic[k]);
    }
    EXPECT_LT(std::abs(q), 1e-9 * m);
    EXPECT_GT(e.candidates[i].rho, 0.0);
  }
}

// ---------------------------------------------------------------- the Table 1 cases

TEST(DescentConstant, Table1PrintedStateGivesMinimumTimeNear96p7s) {
  // ERRATA (powered descent, Table 1): the printed state with a_T = 5.5 m/s^2 and
  // g = 1.635 m/s^2 has a minimum time of flight of about 96.7 s (independent SOCP check).
  const DescentProblem p = table1(-21120.0);
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok()) << to_string(s.reason);
  EXPECT_NEAR(s.time_of_flight, 96.7, 0.1);
  EXPECT_NEAR(s.performance_index, 5.5 * s.time_of_flight, 1e-9);
  EXPECT_LT(s.position_miss, 1e-3);
  EXPECT_LT(s.velocity_miss, 1e-5);
  EXPECT_GE(s.time_of_flight, s.tau_lower_bound);
  EXPECT_LE(s.time_of_flight, s.tau_upper_bound);
  EXPECT_FALSE(s.passes_below_surface);
}

TEST(DescentConstant, Table1EastVariantGivesAbout75s) {
  // ERRATA: an east range of about -11 120 m gives about 75 s (Table 6 lists 75.26-75.35 s).
  const DescentSolution s = solve_constant_acceleration(table1(-11120.0));
  ASSERT_TRUE(s.ok());
  EXPECT_NEAR(s.time_of_flight, 75.0, 0.5);
  EXPECT_LT(s.position_miss, 1e-3);
}

TEST(DescentConstant, CommandsFlownByRk4ReachTheTarget) {
  // Independent path: integrate eq 1 numerically with thrust_accel(t).
  for (double east : {-21120.0, -11120.0}) {
    const DescentProblem p = table1(east);
    const DescentSolution s = solve_constant_acceleration(p);
    ASSERT_TRUE(s.ok());
    const Vec6 xf = integrate_commands(s, 4000);
    EXPECT_LT((xf.head<3>() - p.target_position).norm(), 1e-3) << east;
    EXPECT_LT((xf.tail<3>() - p.target_velocity).norm(), 1e-5) << east;
    // state_at against the same integration at mid-arc
    const DescentSample mid = s.state_at(0.5 * s.time_of_flight);
    Vec6 x;
    x << s.initial_position, s.initial_velocity;
    const int n = 2000;
    const double h = 0.5 * s.time_of_flight / n;
    for (int i = 0; i < n; ++i) {
      auto f = [&](double t, const Vec6& y) {
        Vec6 d;
        d << y.tail<3>(), s.thrust_accel(t) + s.gravity;
        return d;
      };
      const double t = i * h;
      const Vec6 k1 = f(t, x), k2 = f(t + h / 2, x + h / 2 * k1), k3 = f(t + h / 2, x + h / 2 * k2),
                 k4 = f(t + h, x + h * k3);
      x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    EXPECT_LT((x.head<3>() - mid.position).norm(), 1e-4);
    EXPECT_LT((x.tail<3>() - mid.velocity).norm(), 1e-6);
  }
}

// ---------------------------------------------------------------- special cases

TEST(DescentConstant, NoFinalPositionConstraintIsConstantDirection) {
  // eqs 84-88: u = V~/|V~|, tau the positive root of (g.g - a^2) tau^2 - 2 dv.g tau + dv.dv.
  DescentProblem p = table1();
  p.sigma.position = {false, false, false};
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.structure, ThrustStructure::ConstantDirection);
  const Vec3 dv = p.target_velocity - p.velocity;
  const double A = p.gravity.squaredNorm() - 5.5 * 5.5, B = -2.0 * dv.dot(p.gravity),
               C = dv.squaredNorm();
  const double tau = (-B - std::sqrt(B * B - 4 * A * C)) / (2 * A);  // A < 0: the positive root
  EXPECT_NEAR(s.time_of_flight, tau, 1e-9 * tau);
  EXPECT_LT(s.velocity_miss, 1e-9);
  const Vec3 u = s.thrust_accel(10.0) / 5.5;
  EXPECT_LT((u - (dv - p.gravity * tau).normalized()).norm(), 1e-12);
}

TEST(DescentConstant, TargetOnTheConstantDirectionArcIsReachedAtTheLowerBound) {
  // Near-degenerate geometry (rho -> 0): put the target where the velocity-only constant
  // direction arc ends; then that arc is optimal and tau equals the eq 84-94 lower bound.
  DescentProblem p = table1();
  p.sigma.position = {false, false, false};
  const DescentSolution free = solve_constant_acceleration(p);
  ASSERT_TRUE(free.ok());
  p.sigma.position = {true, true, true};
  p.target_position = free.state_at(free.time_of_flight).position;
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok()) << to_string(s.reason);
  EXPECT_NEAR(s.time_of_flight, free.time_of_flight, 1e-6 * free.time_of_flight);
  EXPECT_LT(s.position_miss, 1e-3);
}

TEST(DescentConstant, VerticalDescentMatchesOneDimensionalMinimumTime) {
  // Hover-free vertical descent: 2000 m above the target, -40 m/s, target 0 m/s. Analytic
  // (bang-bang, Meditch): free fall with thrust down is not needed; with thrust up all the
  // way z(t) must meet the target -> check the one-dimensional answer by brute force.
  DescentProblem p;
  p.position = Vec3(0, 0, 2100);
  p.velocity = Vec3(0, 0, -40);
  p.target_position = Vec3(0, 0, 100);
  p.target_velocity = Vec3(0, 0, -5);
  p.accel = {0.0, 5.5};
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ(s.structure, ThrustStructure::Vertical);
  // brute force: thrust down for t1 then up for t2 (the only extremal order that brakes to
  // the target from above): scan t1 finely, solve t2 from the velocity condition.
  const double a = 5.5, g = 1.635;
  double best = 1e300;
  for (int i = 0; i <= 400000; ++i) {
    const double t1 = i * 1e-4;
    const double w1 = -40.0 + (-a - g) * t1, z1 = 2100 - 40.0 * t1 + 0.5 * (-a - g) * t1 * t1;
    const double t2 = (-5.0 - w1) / (a - g);
    if (t2 < 0) continue;
    const double z2 = z1 + w1 * t2 + 0.5 * (a - g) * t2 * t2;
    if (std::abs(z2 - 100.0) < 0.05) best = std::min(best, t1 + t2);
  }
  EXPECT_NEAR(s.time_of_flight, best, 2e-3);
  // closed-form final state against a direct kinematic evaluation of the two phases
  double lo = 0.0, hi = s.time_of_flight;  // the flip: thrust changes sign
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (lo + hi);
    (s.thrust_accel(m).z() < 0.0 ? lo : hi) = m;
  }
  const double t1 = lo, t2 = s.time_of_flight - lo;
  const double w1 = -40.0 + (-a - g) * t1, z1 = 2100 - 40.0 * t1 + 0.5 * (-a - g) * t1 * t1;
  EXPECT_NEAR(w1 + (a - g) * t2, -5.0, 1e-6);
  EXPECT_NEAR(z1 + w1 * t2 + 0.5 * (a - g) * t2 * t2, 100.0, 1e-5);
  EXPECT_LT(s.position_miss, 1e-6);
}

TEST(DescentConstant, NearlyVerticalGeometryIsContinuousWithVertical) {
  // A 0.5 m horizontal offset: the thrust plane exists but is nearly degenerate.
  DescentProblem p;
  p.position = Vec3(0.5, 0.0, 2100);
  p.velocity = Vec3(0, 0, -40);
  p.target_position = Vec3(0, 0, 100);
  p.target_velocity = Vec3(0, 0, -5);
  p.accel = {0.0, 5.5};
  DescentProblem v = p;
  v.position.x() = 0.0;
  const DescentSolution sv = solve_constant_acceleration(v);
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(sv.ok());
  ASSERT_TRUE(s.ok()) << to_string(s.reason);
  EXPECT_NEAR(s.time_of_flight, sv.time_of_flight, 0.05);
  EXPECT_LT(s.position_miss, 1e-3);
}

TEST(DescentConstant, AccelerationBelowEq94BoundIsInfeasible) {
  // eq 94: a_T^2 >= |g|^2 sin^2(theta_dVg). Horizontal velocity change of 50 m/s against
  // g = 1.635 with a_T = 1.0 < |g| sin(90 deg) and dv.g = 0: no positive root.
  DescentProblem p;
  p.position = Vec3(0, 0, 1000);
  p.velocity = Vec3(50, 0, 0);
  p.target_position = Vec3(1000, 0, 100);
  p.target_velocity = Vec3(0, 0, 0);
  p.accel = {0.0, 1.0};
  const DescentSolution s = solve_constant_acceleration(p);
  EXPECT_EQ(s.status, DescentStatus::Infeasible);
  EXPECT_EQ(s.reason, InfeasibleReason::VelocityUnreachable);
  EXPECT_EQ(s.thrust_accel(0.0), Vec3::Zero());
}

TEST(DescentConstant, TargetAboveWithoutEnoughThrustIsInfeasible) {
  // a_T = 1.0 < g: the vehicle cannot climb 500 m and stop there.
  DescentProblem p;
  p.position = Vec3(0, 0, 100);
  p.velocity = Vec3(0, 0, 0);
  p.target_position = Vec3(200, 0, 600);
  p.target_velocity = Vec3(0, 0, 0);
  p.accel = {0.0, 1.0};
  const DescentSolution s = solve_constant_acceleration(p);
  EXPECT_EQ(s.status, DescentStatus::Infeasible);
  const Vec3 cmd = s.thrust_accel(0.0);
  EXPECT_TRUE(cmd.allFinite());
}

TEST(DescentConstant, BelowSurfaceFlagMatchesSampledTrajectory) {
  // Low and fast toward the ground with a distant target: the arc dips below Z = 0.
  DescentProblem p;
  p.position = Vec3(0, 0, 150);
  p.velocity = Vec3(30, 0, -60);
  p.target_position = Vec3(2500, 0, 20);
  p.target_velocity = Vec3(0, 0, 0);
  p.accel = {0.0, 5.5};
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok());
  double zmin = 1e300;
  for (int i = 0; i <= 2000; ++i)
    zmin = std::min(zmin, s.state_at(s.time_of_flight * i / 2000).position.z());
  EXPECT_EQ(s.passes_below_surface, zmin < 0.0);
  EXPECT_TRUE(s.passes_below_surface);
}

TEST(DescentConstant, BadInputsThrowNamedErrors) {
  DescentProblem p = table1();
  p.position.y() = std::nan("");
  try {
    (void)solve_constant_acceleration(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "position[1] must be finite; received nan");
  }
  p = table1();
  p.accel.max = 0.0;
  try {
    (void)solve_constant_acceleration(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "accel.max (thrust acceleration a_Tmax) must be finite and > 0 m/s^2; received 0");
  }
  p.accel.max = -2.0;
  EXPECT_THROW((void)solve_constant_acceleration(p), InputError);
  p = table1();
  p.sigma.position = {false, false, false};
  p.sigma.velocity = {false, false, false};
  try {
    (void)solve_constant_acceleration(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "sigma (eq 6 switches): at least one final position or velocity component must be "
              "constrained; received position 000 velocity 000");
  }
}
