// Coast arc of state and primer costate (OPBURN, NASA TN D-7882 eqs 21-22): against the
// propagation module's independent Kepler solution and STM, and its partials against central
// finite differences.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/optimal/coast_arc.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace to = targetkit::optimal;
namespace tp = targetkit::propagation;
using targetkit::Vec6;
using Z = to::ArcState;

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
  for (int j = 0; j < 14; ++j) {
    const double h = 1e-6;
    Z zp = z0, zm = z0;
    double tp_ = tau, tm = tau;
    if (j < 13) {
      zp[j] += h;
      zm[j] -= h;
    } else {
      tp_ += h;
      tm -= h;
    }
    const Z num =
        (to::kepler_coast_arc(1.0, zp, tp_, false).z - to::kepler_coast_arc(1.0, zm, tm, false).z) /
        (2.0 * h);
    for (int i = 0; i < 13; ++i) {
      EXPECT_NEAR(analytic(i, j), num[i], 1e-6 * std::max(1.0, std::abs(num[i])))
          << "row " << i << " col " << j;
    }
  }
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
    const double h = 1e-6;
    const auto ap = to::kepler_coast_arc(1.0, z0, h, false);
    const auto am = to::kepler_coast_arc(1.0, z0, -h, false);
    const Z rate = (ap.z - am.z) / (2.0 * h);
    EXPECT_LT((arc.dz_dtau - rate).norm(), 1e-7 * std::max(1.0, rate.norm()));
  }
}
