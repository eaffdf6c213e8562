// Acceptance tests of issue 3 for state and STM propagation: conservation laws, an independent
// Kepler closed form, STM composition, STM against finite differences, Liouville and
// symplecticity in the CR3BP, Jacobi-constant conservation on a JPL catalog orbit.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/propagation/events.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace td = targetkit::dynamics;
namespace tp = targetkit::propagation;
namespace tc = targetkit::constants;
using targetkit::Mat3;
using targetkit::Mat6;
using targetkit::Vec3;
using targetkit::Vec6;

namespace {

/// Independent closed form: Keplerian elements -> Cartesian state at time t, Kepler's equation
/// M = E - e sin E solved by Newton's method (Vallado, Fundamentals of Astrodynamics, alg. 2 and
/// eqs 2-57/2-58 for the perifocal position and velocity).
struct Orbit {
  double a = 0.0, e = 0.0, inc = 0.0, raan = 0.0, argp = 0.0, m0 = 0.0;  // m, -, rad, rad, rad, rad
};

Vec6 kepler_state(double gm, const Orbit& orbit, double t) {
  const auto [a, e, inc, raan, argp, m0] = orbit;
  const double n = std::sqrt(gm / (a * a * a));
  const double m = m0 + n * t;
  double ea = e < 0.8 ? m : tc::kPi;
  for (int i = 0; i < 50; ++i) {
    const double d = (ea - e * std::sin(ea) - m) / (1.0 - e * std::cos(ea));
    ea -= d;
    if (std::abs(d) < 1e-16) break;
  }
  const double b = std::sqrt(1.0 - e * e);
  const double r = a * (1.0 - e * std::cos(ea));
  const Vec3 rp(a * (std::cos(ea) - e), a * b * std::sin(ea), 0.0);
  const Vec3 vp = std::sqrt(gm * a) / r * Vec3(-std::sin(ea), b * std::cos(ea), 0.0);
  auto rz = [](double th) {
    Mat3 m3;
    m3 << std::cos(th), -std::sin(th), 0, std::sin(th), std::cos(th), 0, 0, 0, 1;
    return m3;
  };
  Mat3 rx;
  rx << 1, 0, 0, 0, std::cos(inc), -std::sin(inc), 0, std::sin(inc), std::cos(inc);
  const Mat3 q = rz(raan) * rx * rz(argp);
  Vec6 x;
  x << q * rp, q * vp;
  return x;
}

tp::IntegratorOptions tight(double tol) {
  tp::IntegratorOptions o;
  o.rel_tol = tol;
  o.abs_tol = tol;
  return o;
}

/// JPL Three-Body Periodic Orbits catalog (ssd-api.jpl.nasa.gov/periodic_orbits.api,
/// sys=earth-moon&family=lyapunov&libr=1), the member with x0 = 0.8116690587446858:
/// vy0 = 0.2546441964253769, Jacobi constant 3.13011415452537, period 2.942459730873401,
/// stability index 769.4. (y, vx, vz are zero to the catalog's precision, ~1e-15.)
struct CatalogOrbit {
  Vec6 x0;
  double jacobi = 0.0;
  double period = 0.0;
};
CatalogOrbit jpl_l1_lyapunov() {
  CatalogOrbit o;
  o.x0 << 0.8116690587446858, 0.0, 0.0, 0.0, 0.2546441964253769, 0.0;
  o.jacobi = 3.13011415452537;
  o.period = 2.942459730873401;
  return o;
}

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / b.norm();
}

}  // namespace

// Issue 3: "Two-body energy and angular momentum conserved to 1e-11 relative over 100 orbits at
// tight tolerance." Energy and angular momentum are first integrals of the two-body problem.
TEST(StateStm, TwoBodyEnergyAndAngularMomentumOver100Orbits) {
  const td::TwoBody model(tc::kGmEarth);
  const double a = 8000e3, e = 0.1;
  const Vec6 x0 =
      kepler_state(tc::kGmEarth, {.a = a, .e = e, .inc = 0.5, .raan = 0.3, .argp = 1.1}, 0.0);
  const double period = 2.0 * tc::kPi * std::sqrt(a * a * a / tc::kGmEarth);
  const auto r = tp::propagate(model, 0.0, x0, 100.0 * period, tight(1e-13), false);
  const double e0 = model.energy(x0), e1 = model.energy(r.x);
  const Vec3 h0 = x0.head<3>().cross(x0.tail<3>());
  const Vec3 h1 = r.x.head<3>().cross(r.x.tail<3>());
  EXPECT_LT(std::abs(e1 - e0) / std::abs(e0), 1e-11);
  EXPECT_LT((h1 - h0).norm() / h0.norm(), 1e-11);
}

// Issue 3: "numerical two-body against the Kepler closed form to 1e-9 relative in position".
TEST(StateStm, TwoBodyMatchesKeplerClosedForm) {
  const td::TwoBody model(tc::kGmEarth);
  struct Case {
    Orbit orbit;
    double orbits = 0.0;
  };
  for (const Case& c : {Case{{7000e3, 0.001, 0.9, 0.2, 0.0, 0.0}, 10.0},
                        Case{{24400e3, 0.73, 0.1, 1.0, 2.0, 0.3}, 10.0},
                        Case{{42164e3, 0.0, 0.0, 0.0, 0.0, 0.0}, 3.0}}) {
    const double a = c.orbit.a;
    const double period = 2.0 * tc::kPi * std::sqrt(a * a * a / tc::kGmEarth);
    const double t1 = c.orbits * period + 0.37 * period;
    const Vec6 x0 = kepler_state(tc::kGmEarth, c.orbit, 0.0);
    const Vec6 x1 = kepler_state(tc::kGmEarth, c.orbit, t1);
    const auto r = tp::propagate(model, 0.0, x0, t1, tight(1e-13), false);
    EXPECT_LT((r.x.head<3>() - x1.head<3>()).norm() / x1.head<3>().norm(), 1e-9)
        << "a = " << c.orbit.a << ", e = " << c.orbit.e;
    // Backward from the end returns to the start.
    const auto b = tp::propagate(model, t1, r.x, 0.0, tight(1e-13), false);
    EXPECT_LT((b.x.head<3>() - x0.head<3>()).norm() / x0.head<3>().norm(), 1e-9);
  }
}

// Issue 3: "STM composition Phi(t2,t0) = Phi(t2,t1) Phi(t1,t0) to 1e-10" (the STM is the
// flow's derivative, so the chain rule of the flow property gives this identity).
TEST(StateStm, CompositionTwoBodyJ2AndCr3bp) {
  {
    const td::TwoBody model(tc::kGmEarth, tc::kEarthJ2, tc::kEarthEquatorialRadius);
    const Vec6 x0 =
        kepler_state(tc::kGmEarth,
                     {.a = 9000e3, .e = 0.2, .inc = 1.0, .raan = 0.4, .argp = 0.2, .m0 = 0.1}, 0.0);
    const double t1 = 5000.0, t2 = 13000.0;
    const auto full = tp::propagate(model, 0.0, x0, t2, tight(1e-13));
    const auto a = tp::propagate(model, 0.0, x0, t1, tight(1e-13));
    const auto b = tp::propagate(model, t1, a.x, t2, tight(1e-13));
    EXPECT_LT(rel_diff(b.stm * a.stm, full.stm), 1e-10);
    EXPECT_LT((b.x - full.x).norm() / full.x.norm(), 1e-12);
  }
  {
    const td::Cr3bp model(td::earth_moon());
    const auto orbit = jpl_l1_lyapunov();
    const double t1 = 0.4 * orbit.period, t2 = orbit.period;
    const auto full = tp::propagate(model, 0.0, orbit.x0, t2, tight(1e-13));
    const auto a = tp::propagate(model, 0.0, orbit.x0, t1, tight(1e-13));
    const auto b = tp::propagate(model, t1, a.x, t2, tight(1e-13));
    EXPECT_LT(rel_diff(b.stm * a.stm, full.stm), 1e-10);
    // Backward: Phi(t0, t2) = Phi(t2, t0)^-1; the product's rounding scales with
    // |Phi(t0,t2)| |Phi(t2,t0)|, so the residual is measured against that.
    const auto back = tp::propagate(model, t2, full.x, 0.0, tight(1e-13));
    EXPECT_LT((back.stm * full.stm - Mat6::Identity()).norm() / (back.stm.norm() * full.stm.norm()),
              1e-10);
  }
}

// STM against central differences of the propagated state (shared derivative checker).
TEST(StateStm, StmMatchesFiniteDifferencesTwoBodyAndThrust) {
  {
    const td::TwoBody model(tc::kGmEarth, tc::kEarthJ2, tc::kEarthEquatorialRadius);
    const Vec6 x0 = kepler_state(tc::kGmEarth, {.a = 7500e3, .e = 0.05, .inc = 0.7}, 0.0);
    const double t1 = 4000.0;
    auto f = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(tp::propagate(model, 0.0, Vec6(x), t1, tight(1e-13), false).x);
    };
    const auto r = tp::propagate(model, 0.0, x0, t1, tight(1e-13));
    targetkit::test_support::DerivativeCheckOptions o;
    o.rel_tol = 1e-6;
    o.abs_tol = 1e-9;
    o.steps = Eigen::VectorXd(6);
    o.steps << 10.0, 10.0, 10.0, 1e-2, 1e-2, 1e-2;  // 10 m, 1 cm/s
    const auto rep =
        targetkit::test_support::check_jacobian(f, Eigen::VectorXd(x0), Eigen::MatrixXd(r.stm), o);
    EXPECT_TRUE(rep.ok) << rep.text;
  }
  {
    // Finite burn in VNB axes (Scarritt et al. engine): the STM carries mass and direction
    // partials (10 x 10).
    using Model = td::FiniteThrustVector<td::TwoBody>;
    td::ThrustAxesOptions ax;
    ax.axes = td::ThrustAxes::Vnb;
    const Model model(td::TwoBody(tc::kGmEarth), td::EngineParameters::from_si(33361.6621, 326.0),
                      ax);
    Model::State x0;
    x0 << kepler_state(tc::kGmEarth, {.a = 6700e3, .e = 0.01, .inc = 0.5}, 0.0), 25000.0, 0.9, 0.3,
        0.1;
    const double t1 = 377.6462;  // burn duration of Scarritt et al. Table 2, first burn [s]
    auto f = [&](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(tp::propagate(model, 0.0, Model::State(x), t1, tight(1e-13), false).x);
    };
    const auto r = tp::propagate(model, 0.0, x0, t1, tight(1e-13));
    targetkit::test_support::DerivativeCheckOptions o;
    o.rel_tol = 1e-6;
    // The mass row is exactly 0 against the other inputs; its difference quotients carry the
    // rounding of a 25 t mass (~1e-11 kg) over a 1e-4 step, ~1e-7. Every non-zero entry here
    // exceeds 1e-2, so this floor hides nothing at the 1e-6 relative level.
    o.abs_tol = 1e-6;
    o.steps = Eigen::VectorXd(10);
    o.steps << 10.0, 10.0, 10.0, 1e-2, 1e-2, 1e-2, 1.0, 1e-4, 1e-4, 1e-4;  // m, m/s, kg, -
    const auto rep =
        targetkit::test_support::check_jacobian(f, Eigen::VectorXd(x0), Eigen::MatrixXd(r.stm), o);
    EXPECT_TRUE(rep.ok) << rep.text;
    // Mass after the burn: m0 - T/(Isp g0) t (constant flow).
    EXPECT_NEAR(r.x[6], 25000.0 - 33361.6621 / (326.0 * tc::kG0) * t1, 1e-9);
  }
}

// Issue 3: "det Phi = 1 and symplecticity for ballistic CR3BP to 1e-9". Liouville: the CR3BP
// vector field is divergence-free, so det Phi = 1. Symplecticity: in canonical coordinates
// q = r, p = v + (-y, x, 0) the flow is symplectic; in (r, v) this reads
// Phi^T W Phi = W with W = M^T J M = [[2S, I], [-I, 0]], S = [[0,-1,0],[1,0,0],[0,0,0]]
// (Koon, Lo, Marsden & Ross, "Dynamical Systems, the Three-Body Problem and Space Mission
// Design", 2.3). Residuals are scaled by |Phi|^2 (the size of the products that cancel).
TEST(StateStm, Cr3bpLiouvilleAndSymplecticity) {
  const td::Cr3bp model(td::earth_moon());
  Mat6 w = Mat6::Zero();
  w.block<3, 3>(0, 3).setIdentity();
  w.block<3, 3>(3, 0) = -Mat3::Identity();
  w(0, 1) = -2.0;
  w(1, 0) = 2.0;
  const auto orbit = jpl_l1_lyapunov();
  Vec6 spatial;  // an out-of-plane state too
  spatial << 0.84, 0.02, 0.05, 0.01, 0.2, 0.03;
  for (const Vec6& x0 : {orbit.x0, spatial}) {
    for (double t : {0.3 * orbit.period, orbit.period}) {
      const auto r = tp::propagate(model, 0.0, x0, t, tight(1e-13));
      const double n2 = r.stm.squaredNorm();
      EXPECT_LT(std::abs(r.stm.determinant() - 1.0), 1e-9) << "t = " << t;
      EXPECT_LT((r.stm.transpose() * w * r.stm - w).norm() / n2, 1e-9) << "t = " << t;
    }
  }
}

// Issue 3: "Jacobi constant conserved to 1e-12 over ten periods", started on the JPL catalog
// L1 Lyapunov orbit; the catalog's own Jacobi constant and period are reproduced as well.
// The orbit is unstable (stability index 769: perturbations grow ~1500x per period), so any
// double-precision trajectory leaves it after about four periods; the Jacobi constant is still
// an integral of the motion, checked every T/20 over ten periods. After leaving, the path may
// hit the Moon or the Earth: terminal events at their surfaces end the trajectory there (a
// point mass has no surface, and C means nothing inside one).
TEST(StateStm, Cr3bpJacobiConstantTenPeriodsOnCatalogOrbit) {
  const td::Cr3bpSystem sys = td::earth_moon();
  const td::Cr3bp model(sys);
  const auto orbit = jpl_l1_lyapunov();
  const double c0 = model.jacobi_constant(orbit.x0);
  EXPECT_NEAR(c0, orbit.jacobi, 1e-13);  // catalog value, 15 digits
  // One period closes the orbit to the precision the instability allows.
  const auto one = tp::propagate(model, 0.0, orbit.x0, orbit.period, tight(1e-13), false);
  EXPECT_LT((one.x - orbit.x0).norm(), 1e-9);
  const double moon_r = tc::kMoonMeanRadius / sys.length_m;
  const double earth_r = tc::kEarthEquatorialRadius / sys.length_m;
  const Vec3 p1 = model.primary_position(1), p2 = model.primary_position(2);
  const double tp20 = orbit.period / 20.0;
  std::vector<tp::Event<td::Cr3bp>> events = {
      {"checkpoint", [&](double t, const Vec6&) { return std::sin(tc::kPi * t / tp20); },
       tp::EventDirection::Any, false},
      {"moon_surface", [&](double, const Vec6& x) { return (x.head<3>() - p2).norm() - moon_r; },
       tp::EventDirection::Decreasing, true},
      {"earth_surface", [&](double, const Vec6& x) { return (x.head<3>() - p1).norm() - earth_r; },
       tp::EventDirection::Decreasing, true}};
  const auto r = tp::propagate_with_events(model, 0.0, orbit.x0, 10.0 * orbit.period, events,
                                           tight(1e-14), false);
  double worst = std::abs(model.jacobi_constant(r.final.x) - c0) / c0;
  int checkpoints = 0;
  for (const auto& occ : r.occurrences) {
    worst = std::max(worst, std::abs(model.jacobi_constant(occ.x) - c0) / c0);
    if (occ.index == 0) ++checkpoints;
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_GE(checkpoints, 60);  // at least three periods were checked before any impact
}
