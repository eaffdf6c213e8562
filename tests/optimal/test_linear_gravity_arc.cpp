// Closed-form omega thrust arc (OPBURN, NASA TN D-7882 eqs 23-29) against an independent
// numerical integration of Rddot = -w^2 R + (T/m) P/|P|, Pddot = -w^2 P, mdot = -T/c, and its
// partial derivatives against central finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "derivative_check.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/optimal/linear_gravity_arc.hpp"

namespace to = targetkit::optimal;
using targetkit::VecN;
using Z = to::ArcState;

namespace {

// Right-hand side of the thrusting linear-gravity system (the differential equations 3-5,
// 17-18 of OPBURN with G = -w^2 R), written independently of the closed form.
Z rhs(double omega, double thrust, double c, const Z& z) {
  Z dz;
  const Eigen::Vector3d P = z.segment<3>(6);
  dz.segment<3>(0) = z.segment<3>(3);
  dz.segment<3>(3) = -omega * omega * z.segment<3>(0) + (thrust / z[12]) * P / P.norm();
  dz.segment<3>(6) = z.segment<3>(9);
  dz.segment<3>(9) = -omega * omega * P;
  dz[12] = -thrust / c;
  return dz;
}

// Classical fourth-order Runge-Kutta with a fixed small step (test-local reference); with
// 40000 steps over omega*tau ~ 1 its truncation error is ~1e-17 relative.
Z rk4(double omega, double thrust, double c, Z z, double tau, int steps) {
  const double h = tau / steps;
  for (int i = 0; i < steps; ++i) {
    const Z k1 = rhs(omega, thrust, c, z);
    const Z k2 = rhs(omega, thrust, c, z + 0.5 * h * k1);
    const Z k3 = rhs(omega, thrust, c, z + 0.5 * h * k2);
    const Z k4 = rhs(omega, thrust, c, z + h * k3);
    z += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return z;
}

// A low-Earth-orbit-like burn: R = 6 656 km, V = 7.74 km/s, T/W = 0.3, Isp 420 s (OPBURN
// Table IV vehicle), primer with a rotating direction.
Z sample_state() {
  Z z;
  z << 6655965.0, 1000.0, -2000.0, 10.0, 7738.64, 150.0,  // R [m], V [m/s]
      0.3, 0.9, 0.1,                                      // P [-]
      -4e-4, 2e-4, 1e-4,                                  // Pdot [1/s]
      45360.0;                                            // m [kg]
  return z;
}

constexpr double kMu = 3.986004415e14;

}  // namespace

TEST(LinearGravityArc, AgreesWithNumericalIntegration) {
  const Z z0 = sample_state();
  const double omega = to::schuler_frequency(kMu, z0.head<3>());
  const double thrust = 133447.0, c = 420.0 * 9.80665;
  for (double tau : {50.0, 635.0, 1200.0, -300.0}) {
    const auto arc = to::linear_gravity_arc(omega, thrust, c, z0, tau);
    const Z ref = rk4(omega, thrust, c, z0, tau, 40000);
    for (int i = 0; i < 13; ++i) {
      const double scale = std::max(1.0, std::abs(ref[i]));
      EXPECT_NEAR(arc.z[i], ref[i], 1e-10 * scale) << "component " << i << " tau " << tau;
    }
    // dz/dtau is the right-hand side at the end point.
    const Z f = rhs(omega, thrust, c, arc.z);
    for (int i = 0; i < 13; ++i) {
      EXPECT_NEAR(arc.dz_dtau[i], f[i], 1e-12 * std::max(1.0, std::abs(f[i])));
    }
  }
}

TEST(LinearGravityArc, CoastLimitIsHarmonicOscillator) {
  // With T = 0, eq 25 reduces to x = Psi x0 (eq 27): R = R0 cos wt + V0 sin(wt)/w.
  const Z z0 = sample_state();
  const double omega = 1.1e-3, tau = 700.0;
  const auto arc = to::linear_gravity_arc(omega, 0.0, 3000.0, z0, tau);
  const Eigen::Vector3d r =
      z0.head<3>() * std::cos(omega * tau) + z0.segment<3>(3) * std::sin(omega * tau) / omega;
  EXPECT_LT((arc.z.head<3>() - r).norm(), 1e-8 * r.norm());
  EXPECT_DOUBLE_EQ(arc.z[12], z0[12]);
}

TEST(LinearGravityArc, PartialsMatchCentralDifferences) {
  const Z z0 = sample_state();
  const double omega = to::schuler_frequency(kMu, z0.head<3>());
  const double thrust = 133447.0, c = 420.0 * 9.80665, tau = 635.0;
  const auto arc = to::linear_gravity_arc(omega, thrust, c, z0, tau);
  // Inputs: z0 (13), tau, omega; scale steps to each variable's magnitude.
  VecN<15> x;
  x << z0, tau, omega;
  Eigen::Matrix<double, 13, 15> analytic;
  analytic << arc.dz_dz0, arc.dz_dtau, arc.dz_domega;
  targetkit::test_support::DerivativeCheckOptions opt;
  opt.rel_tol = 2e-6;
  opt.abs_tol = 1e-9;
  opt.steps = Eigen::VectorXd(15);
  for (int j = 0; j < 15; ++j) {
    const double floor = (j >= 6 && j < 12) ? 1e-4 : (j == 14 ? 1e-4 : 1.0);
    opt.steps[j] = 1e-5 * std::max(std::abs(x[j]), floor);
  }
  const auto rep = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
        return to::linear_gravity_arc(y[14], thrust, c, Z(y.head<13>()), y[13]).z;
      },
      Eigen::VectorXd(x), Eigen::MatrixXd(analytic), opt);
  EXPECT_TRUE(rep.ok) << rep.text;
}

TEST(LinearGravityArc, RejectsBadInput) {
  const Z z0 = sample_state();
  try {
    (void)to::linear_gravity_arc(-1.0, 1.0, 3000.0, z0, 10.0);
    FAIL() << "expected InputError";
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(), "linear_gravity_arc: omega [rad/s] must be > 0 and finite, got -1");
  }
  // Burning longer than the propellant allows.
  EXPECT_THROW((void)to::linear_gravity_arc(1e-3, 1e6, 1000.0, z0, 100.0), targetkit::InputError);
  Z zp = z0;
  zp.segment<3>(6).setZero();
  EXPECT_THROW((void)to::linear_gravity_arc(1e-3, 1.0, 1000.0, zp, 10.0), targetkit::InputError);
}
