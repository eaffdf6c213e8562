// Coast arc of state and primer costate (OPBURN, NASA TN D-7882 eqs 21-22): against the
// propagation module's independent Kepler solution and STM, and its partials against central
// finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/optimal/coast_arc.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace to = targetkit::optimal;
namespace tp = targetkit::propagation;
using targetkit::Vec6;
using Z = to::ArcState;
using targetkit::constants::kPi;

namespace {
Z transfer_orbit_state() {
  // Canonical units (mu = 1): a GEO-transfer-like ellipse, inclined, with a general primer.
  Z z;
  z << 1.0, 0.05, 0.01, -0.02, 1.35, 0.2, 0.7, 0.2, -0.05, 0.17, 0.65, -0.17, 0.9;
  return z;
}
}  // namespace

TEST(KeplerCoastArc, MatchesKeplerModuleStateAndCostate) {
  const Z z0 = transfer_orbit_state();
  for (double tau : {0.3, 3.0, 22.0, -1.7}) {
    const auto arc = to::kepler_coast_arc(1.0, z0, tau);
    const auto ref = tp::kepler_propagate_with_stm(1.0, z0.head<6>(), tau);
    const Vec6 lam = ref.stm * z0.segment<6>(6);
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(arc.z[i], ref.x[i], 1e-11 * std::max(1.0, std::abs(ref.x[i]))) << i;
      EXPECT_NEAR(arc.z[6 + i], lam[i], 1e-9 * std::max(1.0, std::abs(lam[i]))) << i;
    }
    EXPECT_EQ(arc.z[12], z0[12]);
    const auto plain = to::kepler_coast_arc(1.0, z0, tau, false);
    EXPECT_LT((plain.z - arc.z).norm(), 1e-12 * arc.z.norm());
  }
}

TEST(KeplerCoastArc, HyperbolicArcMatchesKeplerModule) {
  Z z0 = transfer_orbit_state();
  z0.segment<3>(3) << 0.1, 1.6, 0.0;  // v^2 > 2/r
  const auto arc = to::kepler_coast_arc(1.0, z0, 2.5);
  const auto ref = tp::kepler_propagate_with_stm(1.0, z0.head<6>(), 2.5);
  EXPECT_LT((arc.z.head<6>() - ref.x).norm(), 1e-10 * ref.x.norm());
  EXPECT_LT((arc.z.segment<6>(6) - ref.stm * z0.segment<6>(6)).norm(), 1e-9);
}

TEST(KeplerCoastArc, PartialsMatchCentralDifferences) {
  const Z z0 = transfer_orbit_state();
  const double tau = 5.3;
  const auto arc = to::kepler_coast_arc(1.0, z0, tau);
  Eigen::Matrix<double, 13, 14> analytic;
  analytic << arc.dz_dz0, arc.dz_dtau;
  Eigen::VectorXd x(14);
  x << z0, tau;
  targetkit::test_support::DerivativeCheckOptions opt;
  opt.rel_tol = 1e-6;
  opt.abs_tol = 1e-6;
  opt.step = 1e-6;
  const auto rep = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
        return to::kepler_coast_arc(1.0, Z(y.head<13>()), y[13], false).z;
      },
      x, Eigen::MatrixXd(analytic), opt);
  EXPECT_TRUE(rep.ok) << rep.text;
}

TEST(KeplerCoastArc, ZeroDurationOnHyperbolaAndEllipseIsIdentity) {
  // A zero-length final coast on an escape orbit occurs while OPBURN iterates from a rough
  // estimate; it must give the start state, the identity and the state rate.
  Z hyper = transfer_orbit_state();
  hyper.segment<3>(3) << 0.1, 1.6, 0.0;
  for (const Z& z0 : {transfer_orbit_state(), hyper}) {
    const auto arc = to::kepler_coast_arc(1.0, z0, 0.0);
    EXPECT_LT((arc.z - z0).norm(), 1e-15);
    EXPECT_LT((arc.dz_dz0 - Eigen::Matrix<double, 13, 13>::Identity()).norm(), 1e-12);
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.rel_tol = 1e-7;
    opt.abs_tol = 1e-7;
    opt.step = 1e-6;
    const auto rep = targetkit::test_support::check_jacobian(
        [&](const Eigen::VectorXd& t) -> Eigen::VectorXd {
          return to::kepler_coast_arc(1.0, z0, t[0], false).z;
        },
        Eigen::VectorXd::Zero(1), Eigen::MatrixXd(arc.dz_dtau), opt);
    EXPECT_TRUE(rep.ok) << rep.text;
  }
}

// Eccentric coasts of about 36 revolutions started near apoapsis (the GEO sweep's 100 kN member
// reached one, alpha = 4.358, dt = 25.11): Newton on the value cycled there ("Kepler's equation
// did not converge"). The end state against Kepler's equation in the mean anomaly, solved by
// bisection here.
TEST(KeplerCoastArc, ManyRevolutionEccentricCoastsMatchTheMeanAnomaly) {
  const double alpha = 4.358004813561076, dt = 25.111924251981428;
  const double a = 1.0 / alpha, n = std::sqrt(alpha * alpha * alpha);
  int cases = 0;
  for (double e = 0.80; e < 0.95; e += 0.0237) {
    for (double nu0 = 3.0; nu0 < 3.9; nu0 += 0.0865) {
      const double p = a * (1.0 - e * e);
      const auto state = [&](double nu) {
        const double r = p / (1.0 + e * std::cos(nu));
        const double vr = std::sqrt(1.0 / p) * e * std::sin(nu);
        const double vt = std::sqrt(1.0 / p) * (1.0 + e * std::cos(nu));
        Vec6 x;
        x << r * std::cos(nu), r * std::sin(nu), 0.0, vr * std::cos(nu) - vt * std::sin(nu),
            vr * std::sin(nu) + vt * std::cos(nu), 0.0;
        return x;
      };
      Z z0 = Z::Zero();
      z0.head<6>() = state(nu0);
      z0[12] = 1.0;
      // mean anomaly at the end, reduced to [0, 2 pi), and E by bisection on E - e sin E = M
      const double e0 = 2.0 * std::atan(std::sqrt((1.0 - e) / (1.0 + e)) * std::tan(0.5 * nu0));
      const double m1 = std::fmod(e0 - e * std::sin(e0) + n * dt, 2.0 * kPi);
      const double mm = m1 < 0.0 ? m1 + 2.0 * kPi : m1;
      double lo = 0.0, hi = 2.0 * kPi;
      for (int i = 0; i < 200; ++i) {
        const double mid = 0.5 * (lo + hi);
        (mid - e * std::sin(mid) < mm ? lo : hi) = mid;
      }
      const double e1 = 0.5 * (lo + hi);
      const double nu1 = 2.0 * std::atan2(std::sqrt(1.0 + e) * std::sin(0.5 * e1),
                                          std::sqrt(1.0 - e) * std::cos(0.5 * e1));
      const Vec6 expected = state(nu1);
      const auto arc = to::kepler_coast_arc(1.0, z0, dt, true);
      // 36 revolutions: the mean motion's rounding alone moves the phase by ~1e-13
      EXPECT_LT((arc.z.head<3>() - expected.head<3>()).norm(), 1e-9 * a) << e << " " << nu0;
      EXPECT_LT((arc.z.segment<3>(3) - expected.tail<3>()).norm(), 1e-8) << e << " " << nu0;
      ++cases;
    }
  }
  EXPECT_GT(cases, 50);
}
