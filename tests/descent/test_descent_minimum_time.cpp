// Certified minimum time for constant thrust acceleration (Rea & Bishop section X problem):
// partial derivatives of the closed-form final state against central differences, the
// support-function separation against an independent midpoint quadrature, the principle of
// optimality along the Table 1 arcs, and targets next to the constant-direction arc of the
// lower bound (eqs 84-94).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "derivative_check.hpp"
#include "descent_cases.hpp"
#include "targetkit/descent/bounds.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/descent/minimum_time.hpp"
#include "targetkit/descent/thrust_plane.hpp"

using namespace targetkit;
using namespace targetkit::descent;

namespace {

using descent_cases::kDeg;
using descent_cases::table1;

// phi(tau) by a 200 000-point midpoint rule on |lambda_V + lambda_R s| (independent of the
// closed-form integrals).
double brute_phi(const DescentProblem& p, double a, const Vec3& lv, const Vec3& lr, double tau) {
  const TildeVectors tv =
      tilde_vectors(p.position, p.velocity, p.target_position, p.target_velocity, p.gravity, tau);
  const int n = 200000;
  double sig = 0.0;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) * tau / n;
    sig += (lv + lr * s).norm() * tau / n;
  }
  return lv.dot(tv.v_tilde) + lr.dot(tv.r_tilde) - a * sig;
}

}  // namespace

TEST(DescentMinimumTime, FinalStateJacobianMatchesCentralDifferences) {
  // generic primer (closed-form partials), nearly constant direction (quadrature), C_R nearly
  // antiparallel to C_V (primer close to zero inside the arc)
  const DescentProblem p = table1(-21120.0);
  const double a = 5.5, tau = 80.0;
  const struct {
    Vec3 cv, cr;
  } cases[] = {{Vec3(0.8, -0.2, -0.5), Vec3(-0.01, 0.004, 0.012)},
               {Vec3(0.8, -0.2, -0.5), Vec3(1e-4, -2e-4, 3e-4)},
               {Vec3(0.8, -0.2, -0.5), Vec3(-0.8, 0.21, 0.5) / 40.0}};
  for (const auto& c : cases) {
    Eigen::VectorXd x(7);
    x << c.cv, c.cr, tau;
    auto f = [&](const Eigen::VectorXd& z) {
      const FinalStateJacobian j = final_state_jacobian(p, a, z.head<3>(), z.segment<3>(3), z[6]);
      Eigen::VectorXd out(6);
      out << j.position, j.velocity;
      return out;
    };
    const FinalStateJacobian j = final_state_jacobian(p, a, c.cv, c.cr, tau);
    Eigen::MatrixXd an(6, 7);
    an.block<3, 3>(0, 0) = j.dr_dcv;
    an.block<3, 3>(0, 3) = j.dr_dcr;
    an.block<3, 1>(0, 6) = j.dr_dtau;
    an.block<3, 3>(3, 0) = j.dv_dcv;
    an.block<3, 3>(3, 3) = j.dv_dcr;
    an.block<3, 1>(3, 6) = j.dv_dtau;
    targetkit::test_support::DerivativeCheckOptions o;
    o.rel_tol = 1e-6;
    o.abs_tol = 1e-6;
    o.steps = Eigen::VectorXd(7);
    o.steps << 1e-6, 1e-6, 1e-6, 1e-8, 1e-8, 1e-8, 1e-5;
    const targetkit::test_support::DerivativeCheckReport r =
        targetkit::test_support::check_jacobian(f, x, an, o);
    EXPECT_TRUE(r.ok) << r.text;
  }
}

TEST(DescentMinimumTime, SeparationAgreesWithMidpointQuadratureAndItsDerivative) {
  const DescentProblem p = table1(-11120.0);
  const Vec3 lv(-0.7, 0.2, 0.6), lr(0.01, -0.003, 0.02);
  const VelocityOnlySolution vo =
      velocity_only_constant(p.target_velocity - p.velocity, p.gravity, 5.5);
  for (const double tau : {40.0, 75.0, 110.0}) {
    const Separation s = separation(p, 5.5, lv, lr, tau);
    EXPECT_NEAR(s.phi, brute_phi(p, 5.5, lv, lr, tau), 1e-6 * s.scale);
    // the same phi with the lower-bound reference direction
    EXPECT_NEAR(separation(p, 5.5, lv, lr, tau, vo.direction).phi, s.phi, 1e-10 * s.scale);
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.rel_tol = 1e-6;
    opt.abs_tol = 1e-8;
    opt.step = 1e-4;
    const auto rep = targetkit::test_support::check_jacobian(
        [&](const Eigen::VectorXd& t) {
          return Eigen::VectorXd::Constant(1, separation(p, 5.5, lv, lr, t[0]).phi);
        },
        Eigen::VectorXd::Constant(1, tau), Eigen::MatrixXd::Constant(1, 1, s.dphi), opt);
    EXPECT_TRUE(rep.ok) << "dphi/dtau at tau " << tau << ": " << rep.text;
  }
}

TEST(DescentMinimumTime, Table1AnswersAreCertifiedAndPhiIsPositiveBelowThem) {
  // Rea & Bishop Table 1 as printed and with the ERRATA east range: the certified solver and
  // the section X search give the same tau (96.66 s / 75.05 s, ERRATA); phi of the solution's
  // own direction is positive below tau_o (independent quadrature) and zero at tau_o.
  for (const double east : {-21120.0, -11120.0}) {
    const DescentProblem p = table1(east);
    const DescentSolution s = solve_constant_acceleration(p);
    ConstantAccelOptions o;
    o.method = ConstantAccelMethod::SectionX;
    const DescentSolution x = solve_constant_acceleration(p, o);
    ASSERT_TRUE(s.ok() && x.ok());
    EXPECT_TRUE(s.certified_minimum);
    EXPECT_TRUE(x.certified_minimum);
    EXPECT_NEAR(s.time_of_flight, x.time_of_flight, 1e-8);
    EXPECT_LT(s.position_miss, 1e-3);
    const Vec3 lv = -s.c_v, lr = -s.c_r;
    const double scale = separation(p, 5.5, lv, lr, s.time_of_flight).scale;
    EXPECT_NEAR(brute_phi(p, 5.5, lv, lr, s.time_of_flight), 0.0, 1e-6 * scale);
    EXPECT_LT(separation(p, 5.5, lv, lr, s.time_of_flight).dphi, 0.0);
    // the proof is the union of the Eaton intervals; at least phi of a separating direction
    // found by reachability_margin is positive at a few times below tau_o
    for (const double f : {0.999, 0.99, 0.95}) {
      const double t = f * s.time_of_flight;
      if (t < s.tau_lower_bound) continue;
      const ReachabilityMargin m = reachability_margin(p, 5.5, t, lv, lr);
      EXPECT_GT(m.margin, 0.0) << t;
      EXPECT_GT(brute_phi(p, 5.5, m.lambda_v, m.lambda_r, t), 0.0) << t;
    }
  }
}

TEST(DescentMinimumTime, PrincipleOfOptimalityEverySecondDownToTwoSecondsToGo) {
  // From the state reached t seconds along the minimum-time arc, the minimum time is
  // tau_o - t (uniform gravity, constant a_T). Both Table 1 east ranges, every second.
  for (const double east : {-21120.0, -11120.0}) {
    const DescentProblem p = table1(east);
    const GuidanceTarget tgt{p.target_position, p.target_velocity};
    const DescentSolution s = descent_guidance(p.position, p.velocity, tgt, p.gravity, p.accel);
    ASSERT_TRUE(s.ok());
    int n = 0;
    for (double t = 1.0; s.time_of_flight - t >= 2.0; t += 1.0, ++n) {
      const DescentSample x = s.state_at(t);
      const DescentSolution r = descent_guidance(x.position, x.velocity, tgt, p.gravity, p.accel);
      ASSERT_TRUE(r.ok()) << east << " t=" << t;
      EXPECT_NEAR(r.time_of_flight, s.time_of_flight - t, 1e-3) << east << " t=" << t;
      EXPECT_TRUE(r.certified_minimum) << east << " t=" << t;
      EXPECT_LT(r.position_miss, 1e-3);
    }
    EXPECT_GT(n, 70);
  }
}

TEST(DescentMinimumTime, WarmStartFromTheShiftedPreviousSolution) {
  const DescentProblem p = table1(-11120.0);
  const GuidanceTarget tgt{p.target_position, p.target_velocity};
  const DescentSolution s = descent_guidance(p.position, p.velocity, tgt, p.gravity, p.accel);
  ASSERT_TRUE(s.ok());
  const DescentSample x = s.state_at(30.0);
  ConstantAccelOptions o = guidance_default_options();
  o.warm_start = true;
  o.warm_c_v = s.c_v;
  o.warm_c_r = s.c_r;
  o.warm_time_of_flight = s.time_of_flight - 30.0 + 0.3;  // deliberately off by 0.3 s
  const DescentSolution w = descent_guidance(x.position, x.velocity, tgt, p.gravity, p.accel, o);
  ASSERT_TRUE(w.ok());
  EXPECT_TRUE(w.certified_minimum);
  EXPECT_NEAR(w.time_of_flight, s.time_of_flight - 30.0, 1e-6);
  EXPECT_EQ(w.dual_iterations, 0);  // answered by the warm start
}

TEST(DescentMinimumTime, TargetsNextToTheConstantDirectionArc) {
  // Targets displaced by 0.01-10 m from the end of the lower-bound arc (constant direction u,
  // tau_lb, eqs 84-94). Moving the target against u (u.d < 0) costs little time; moving it
  // along u (u.d > 0) cannot be done near tau_lb, because no arc of duration tau gets further
  // along u than the free motion plus a tau^2 / 2: the minimum time is at least the next root
  // of u.(R~(tau)) = a tau^2 / 2 (computed here from the quadratic, independent of the solver).
  DescentProblem p = table1(-11120.0);
  const double a = 5.5;
  const VelocityOnlySolution vo =
      velocity_only_constant(p.target_velocity - p.velocity, p.gravity, a);
  const Vec3 u = vo.direction;
  const double tlb = vo.tau;
  const Vec3 end =
      p.position + p.velocity * tlb + 0.5 * p.gravity * tlb * tlb + 0.5 * a * tlb * tlb * u;
  for (const double d : {0.01, 0.1, 1.0, 10.0}) {
    for (int k = 0; k < 3; ++k) {
      for (const double sg : {1.0, -1.0}) {
        Vec3 off = Vec3::Zero();
        off[k] = sg * d;
        p.target_position = end + off;
        const DescentSolution s = solve_constant_acceleration(p);
        ASSERT_TRUE(s.ok()) << d << " " << k << " " << sg;
        EXPECT_TRUE(s.certified_minimum) << d << " " << k << " " << sg;
        EXPECT_LT(s.position_miss, 1e-3);
        EXPECT_GE(s.time_of_flight, tlb - 1e-9);
        if (u.dot(off) < 0.0) {
          EXPECT_LT(s.time_of_flight, tlb + 0.05) << d << " " << k << " " << sg;
        } else {
          // F(tau) = u.(R_f - R_o - V_o tau - g tau^2/2) - a tau^2/2: F(tau_lb) = u.off > 0
          const double c2 = -0.5 * u.dot(p.gravity) - 0.5 * a, c1 = -u.dot(p.velocity),
                       c0 = u.dot(p.target_position - p.position);
          const double disc = c1 * c1 - 4 * c2 * c0;
          ASSERT_GT(disc, 0.0);
          const double r1 = (-c1 + std::sqrt(disc)) / (2 * c2),
                       r2 = (-c1 - std::sqrt(disc)) / (2 * c2);
          const double next = std::max(r1, r2);  // F < 0 beyond it: the bound is lifted there
          EXPECT_GE(s.time_of_flight, next - 1e-6) << d << " " << k << " " << sg;
        }
      }
    }
  }
}

TEST(DescentMinimumTime, CertificateStepsNeverSkipAZeroOfPhi) {
  // certify_unreachable stops at (not beyond) the first zero of phi: checked against a dense
  // scan of phi for a direction whose phi has two zeros in the range.
  const DescentProblem p = table1(-21120.0);
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok());
  const Vec3 lv = -s.c_v, lr = -s.c_r;
  const double t_end = 1.5 * s.time_of_flight;
  const double t0 = s.tau_lower_bound;
  const double tz =
      certify_unreachable(p, 5.5, lv, lr, {.t0 = t0, .t_end = t_end, .max_steps = 500});
  double first = t_end;
  for (double t = t0; t < t_end; t += 1e-3) {
    if (separation(p, 5.5, lv, lr, t).phi <= 0.0) {
      first = t;
      break;
    }
  }
  EXPECT_LE(tz, first + 1e-3);
  EXPECT_GT(tz, first - 1e-3);
}

TEST(DescentMinimumTime, CertifiedAnswerIsNeverLongerThanTheSectionXSearch) {
  // 1000 seeded states over a wide box around Table 1 (north +-3 km, east -22..-2 km, altitude
  // 0.1-5.9 km, speed 150-350 m/s, flight-path -35..-5 deg, azimuth 70..130 deg): the certified
  // solver answers every one with a certificate, and the independent section X search never
  // finds a verified arc that is shorter (it may find a longer extremal or none).
  constexpr double kD = 3.14159265358979323846 / 180.0;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> un(-1.0, 1.0);
  int certified = 0, sx_found = 0;
  for (int i = 0; i < 1000; ++i) {
    const double north = 3000 * un(rng), east = -12000 + 10000 * un(rng),
                 alt = 3000 + 2900 * un(rng), speed = 150 + 200 * (0.5 + 0.5 * un(rng));
    const double fpa = (-20 + 15 * un(rng)) * kD, az = (100 + 30 * un(rng)) * kD;
    const Vec6 x = topocentric_state(north, east, alt, speed, fpa, az);
    DescentProblem p = table1(-11120.0);
    p.position = x.head<3>();
    p.velocity = x.tail<3>();
    const DescentSolution s = solve_constant_acceleration(p);
    ConstantAccelOptions o;
    o.method = ConstantAccelMethod::SectionX;
    const DescentSolution q = solve_constant_acceleration(p, o);
    ASSERT_TRUE(s.ok()) << "state " << i;
    EXPECT_LT(s.position_miss, 1e-3);
    if (s.certified_minimum) ++certified;
    if (q.ok()) {
      ++sx_found;
      EXPECT_GE(q.time_of_flight, s.time_of_flight - 1e-6) << "state " << i;
    }
  }
  EXPECT_EQ(certified, 1000);
  EXPECT_GT(sx_found, 990);
}
