// Tests of the universal-variable Kepler propagator and its STM.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace tk = targetkit;
namespace tp = targetkit::propagation;
using tk::Mat6;
using tk::Vec3;
using tk::Vec6;

namespace {

std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

constexpr double kKm = 1000.0;

// Random conic of eccentricity e with periapsis radius rp, at true anomaly nu (inside the
// admissible range for hyperbolas), with a random orientation.
Vec6 make_conic(double gm, double rp, double e, double nu, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ang(0.0, tk::constants::kTwoPi);
  std::uniform_real_distribution<double> cosi(-1.0, 1.0);
  const double p = rp * (1.0 + e);
  const double r = p / (1.0 + e * std::cos(nu));
  const double vr = std::sqrt(gm / p) * e * std::sin(nu);
  const double vt = std::sqrt(gm / p) * (1.0 + e * std::cos(nu));
  Vec3 rpf(r * std::cos(nu), r * std::sin(nu), 0.0);
  Vec3 vpf(vr * std::cos(nu) - vt * std::sin(nu), vr * std::sin(nu) + vt * std::cos(nu), 0.0);
  const double raan = ang(rng), argp = ang(rng), inc = std::acos(cosi(rng));
  const Eigen::Matrix3d rot =
      (Eigen::AngleAxisd(raan, Vec3::UnitZ()) * Eigen::AngleAxisd(inc, Vec3::UnitX()) *
       Eigen::AngleAxisd(argp, Vec3::UnitZ()))
          .toRotationMatrix();
  Vec6 x;
  x << rot * rpf, rot * vpf;
  return x;
}

double energy(double gm, const Vec6& x) {
  return 0.5 * x.tail<3>().squaredNorm() - gm / x.head<3>().norm();
}
Vec3 ang_mom(const Vec6& x) { return x.head<3>().cross(x.tail<3>()); }
Vec3 ecc_vec(double gm, const Vec6& x) {
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  return v.cross(r.cross(v)) / gm - r / r.norm();
}

// Mean (elliptic) or hyperbolic mean anomaly of a state, from the classical anomalies
// (independent of the universal-variable code path).
double mean_anomaly(double gm, const Vec6& x) {
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  const double a = 1.0 / (2.0 / r.norm() - v.squaredNorm() / gm);
  const double e = ecc_vec(gm, x).norm();
  const double rn = r.norm();
  const double sigma = r.dot(v);
  if (a > 0.0) {
    const double ecos = 1.0 - rn / a;
    const double esin = sigma / std::sqrt(gm * a);
    const double ea = std::atan2(esin, ecos);
    return ea - e * std::sin(ea);
  }
  const double esinh = sigma / std::sqrt(-gm * a);
  const double h = std::asinh(esinh / e);
  return e * std::sinh(h) - h;
}

}  // namespace

// Vallado, Fundamentals of Astrodynamics and Applications, 4th ed. (2013), Example 2-4
// (algorithm 8, KEPLER), mu = 398600.4418 km^3/s^2, dt = 40 min. Published answer:
// r = -4219.7527 I + 4363.0292 J - 3958.7666 K km, v = 3.689866 I - 1.916735 J - 6.112511 K km/s.
TEST(Kepler, ValladoExample2_4) {
  const double gm = 398600.4418e9;
  Vec6 x0;
  x0 << 1131.340 * kKm, -2282.343 * kKm, 6672.423 * kKm, -5.64305 * kKm, 4.30333 * kKm,
      2.42879 * kKm;
  const Vec6 x = tp::kepler_propagate(gm, x0, 40.0 * 60.0);
  // Published to 1e-4 km and 1e-6 km/s: allow one unit in the last printed digit.
  EXPECT_NEAR(x[0], -4219.7527 * kKm, 0.1);
  EXPECT_NEAR(x[1], 4363.0292 * kKm, 0.1);
  EXPECT_NEAR(x[2], -3958.7666 * kKm, 0.1);
  EXPECT_NEAR(x[3], 3.689866 * kKm, 1e-3);
  EXPECT_NEAR(x[4], -1.916735 * kKm, 1e-3);
  EXPECT_NEAR(x[5], -6.112511 * kKm, 1e-3);
  // And back again.
  const Vec6 back = tp::kepler_propagate(gm, x, -40.0 * 60.0);
  EXPECT_LT((back.head<3>() - x0.head<3>()).norm(), 1e-6);
  EXPECT_LT((back.tail<3>() - x0.tail<3>()).norm(), 1e-9);
}

// Curtis, Orbital Mechanics for Engineering Students, 3rd ed. (2014), Example 3.7:
// mu = 398600 km^3/s^2, r0 = 7000 i - 12124 j km, v0 = 2.6679 i + 4.6210 j km/s, dt = 1 h.
// Published answer: r = -3297.8 i + 7413.4 j km, v = -8.2977 i - 0.96309 j km/s.
// The book forms v from Lagrange coefficients rounded to a few significant figures (fdot to
// two), which limits its v_y to about 1e-3 relative; only r and v_x are compared here (the
// full state is checked to the printed digits by Vallado Example 2-4 above).
TEST(Kepler, CurtisExample3_7) {
  const double gm = 398600e9;
  Vec6 x0;
  x0 << 7000 * kKm, -12124 * kKm, 0.0, 2.6679 * kKm, 4.6210 * kKm, 0.0;
  const Vec6 x = tp::kepler_propagate(gm, x0, 3600.0);
  EXPECT_NEAR(x[0], -3297.8 * kKm, 100.0);  // 0.1 km: one unit of the last printed digit
  EXPECT_NEAR(x[1], 7413.4 * kKm, 100.0);
  EXPECT_NEAR(x[2], 0.0, 1e-9);
  EXPECT_NEAR(x[3], -8.2977 * kKm, 0.1);
}

TEST(Kepler, ZeroTimeIsIdentity) {
  const double gm = tk::constants::kGmEarth;
  Vec6 x0;
  x0 << 7000e3, 100e3, -300e3, 10.0, 7500.0, 1000.0;
  const auto res = tp::kepler_propagate_with_stm(gm, x0, 0.0);
  EXPECT_EQ(res.x, x0);
  EXPECT_LT((res.stm - Mat6::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

// Invariants of the two-body problem (energy, angular momentum, Laplace-Runge-Lenz vector)
// and the classical mean-anomaly advance n*dt, over seeded random conics of every type and
// times of either sign. The mean anomaly comes from the eccentric/hyperbolic anomaly, an
// independent code path.
TEST(Kepler, InvariantsOverRandomConics) {
  const double gm = tk::constants::kGmEarth;
  std::mt19937_64 rng(20261214);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  int count = 0;
  for (int i = 0; i < 3000; ++i) {
    const int kind = i % 3;  // 0 ellipse, 1 hyperbola, 2 near-parabolic
    const double rp = (6600.0 + 30000.0 * uni(rng)) * kKm;
    double e, nu;
    if (kind == 0) {
      e = 0.9 * uni(rng);
      nu = tk::constants::kTwoPi * uni(rng);
    } else if (kind == 1) {
      e = 1.1 + 3.0 * uni(rng);
      const double nu_max = std::acos(-1.0 / e);
      nu = (2.0 * uni(rng) - 1.0) * 0.8 * nu_max;
    } else {
      e = 0.998 + 0.004 * uni(rng);
      nu = (2.0 * uni(rng) - 1.0) * 2.0;
    }
    const Vec6 x0 = make_conic(gm, rp, e, nu, rng);
    const double t_scale = 2.0 * tk::constants::kPi * std::sqrt(rp * rp * rp / gm);
    const double dt = (2.0 * uni(rng) - 1.0) * (kind == 0 ? 7.3 : 1.5) * t_scale;
    const Vec6 x = tp::kepler_propagate(gm, x0, dt);
    const double e0 = energy(gm, x0);
    EXPECT_NEAR(energy(gm, x), e0, 1e-12 * (gm / rp)) << "case " << i;
    const Vec3 h0 = ang_mom(x0);
    EXPECT_LT((ang_mom(x) - h0).norm(), 1e-12 * h0.norm()) << "case " << i;
    EXPECT_LT((ecc_vec(gm, x) - ecc_vec(gm, x0)).norm(), 1e-11) << "case " << i;
    if (kind != 2) {
      const double a = 1.0 / (2.0 / x0.head<3>().norm() - x0.tail<3>().squaredNorm() / gm);
      const double n = std::sqrt(gm / std::abs(a * a * a));
      double dm = mean_anomaly(gm, x) - mean_anomaly(gm, x0) - n * dt;
      if (a > 0.0) dm = std::remainder(dm, tk::constants::kTwoPi);
      EXPECT_LT(std::abs(dm), 1e-9 * std::max(1.0, std::abs(n * dt))) << "case " << i;
    }
    // Time reversal.
    const Vec6 back = tp::kepler_propagate(gm, x, -dt);
    EXPECT_LT((back.head<3>() - x0.head<3>()).norm(),
              1e-9 * x0.head<3>().norm() * std::max(1.0, std::abs(dt) / t_scale))
        << "case " << i;
    ++count;
  }
  EXPECT_EQ(count, 3000);
}

// The analytic STM against central finite differences of the propagator, over seeded random
// conics (elliptic with several revolutions, hyperbolic, near-parabolic), dt of both signs.
TEST(Kepler, StmMatchesCentralDifferences) {
  const double gm = tk::constants::kGmEarth;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 300; ++i) {
    const int kind = i % 3;
    const double rp = (6600.0 + 20000.0 * uni(rng)) * kKm;
    double e, nu;
    if (kind == 0) {
      e = 0.8 * uni(rng);
      nu = tk::constants::kTwoPi * uni(rng);
    } else if (kind == 1) {
      e = 1.2 + 2.0 * uni(rng);
      nu = (2.0 * uni(rng) - 1.0) * 0.5 * std::acos(-1.0 / e);
    } else {
      e = 0.999 + 0.002 * uni(rng);
      nu = (2.0 * uni(rng) - 1.0);
    }
    const Vec6 x0 = make_conic(gm, rp, e, nu, rng);
    const double t_scale = 2.0 * tk::constants::kPi * std::sqrt(rp * rp * rp / gm);
    const double dt = (2.0 * uni(rng) - 1.0) * (kind == 0 ? 3.0 : 0.7) * t_scale;
    const auto res = tp::kepler_propagate_with_stm(gm, x0, dt);
    EXPECT_LT((res.x - tp::kepler_propagate(gm, x0, dt)).norm(), 1e-9 * res.x.norm());
    // Inputs in units of |r0| and |v0|, outputs of |r| and |v|: every entry dimensionless.
    const double l_in = x0.head<3>().norm(), v_in = x0.tail<3>().norm();
    const double l_out = res.x.head<3>().norm(), v_out = res.x.tail<3>().norm();
    Eigen::VectorXd in(6), out(6);
    in << l_in, l_in, l_in, v_in, v_in, v_in;
    out << l_out, l_out, l_out, v_out, v_out, v_out;
    const double size = std::max(
        1.0, (out.cwiseInverse().asDiagonal() * res.stm * in.asDiagonal()).cwiseAbs().maxCoeff());
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.step = 1e-6;  // relative to |r0| and |v0|
    opt.rel_tol = 0.0;
    opt.abs_tol = 1e-7 * size;
    const auto f = [gm, dt](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(tp::kepler_propagate(gm, Vec6(x), dt));
    };
    const auto rep = targetkit::test_support::check_jacobian_scaled(
        f, Eigen::VectorXd(x0), Eigen::MatrixXd(res.stm), in, out, opt);
    worst = std::max(worst, rep.max_error * 1e-7);
    EXPECT_TRUE(rep.ok) << "case " << i << " kind " << kind << " e " << e << " dt " << dt << ": "
                        << rep.text;
  }
  RecordProperty("worst_scaled_fd_error", sci(worst));
}

// The same through the project's shared derivative checker (central differences with its own
// step selection and Richardson refinement), in canonical units (gm = 1) where position and
// velocity entries are of comparable size.
TEST(Kepler, StmPassesSharedDerivativeChecker) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const bool ellipse = i % 2 == 0;
    const double e = ellipse ? 0.8 * uni(rng) : 1.2 + 2.0 * uni(rng);
    const double nu = ellipse ? 6.28 * uni(rng) : (2.0 * uni(rng) - 1.0);
    const Vec6 x0 = make_conic(1.0, 1.0, e, nu, rng);
    const double dt = (2.0 * uni(rng) - 1.0) * (ellipse ? 25.0 : 4.0);
    const Mat6 phi = tp::kepler_propagate_with_stm(1.0, x0, dt).stm;
    const auto f = [dt](const Eigen::VectorXd& x) {
      return Eigen::VectorXd(tp::kepler_propagate(1.0, Vec6(x), dt));
    };
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.rel_tol = 1e-6;
    opt.abs_tol = 1e-8;
    const auto report =
        targetkit::test_support::check_jacobian(f, Eigen::VectorXd(x0), Eigen::MatrixXd(phi), opt);
    EXPECT_TRUE(report.ok) << "case " << i << ": " << report.text;
  }
}

// Phi^T J Phi = J (Hamiltonian flow) and det Phi = 1, in canonical units (gm = 1) where the
// blocks are of comparable size.
TEST(Kepler, StmIsSymplectic) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const Mat6 j = tp::symplectic_unit();
  for (int i = 0; i < 200; ++i) {
    const double e = (i % 2 == 0) ? 0.9 * uni(rng) : 1.1 + 2.0 * uni(rng);
    const double nu = (i % 2 == 0) ? 6.28 * uni(rng) : (2.0 * uni(rng) - 1.0) * 1.2;
    const Vec6 x0 = make_conic(1.0, 1.0, e, nu, rng);
    const double dt = (2.0 * uni(rng) - 1.0) * 10.0;
    const Mat6 phi = tp::kepler_propagate_with_stm(1.0, x0, dt).stm;
    const double scale = std::max(1.0, phi.cwiseAbs().maxCoeff());
    EXPECT_LT((phi.transpose() * j * phi - j).cwiseAbs().maxCoeff(), 1e-12 * scale * scale)
        << "case " << i;
    EXPECT_NEAR(phi.determinant(), 1.0, 1e-10 * std::pow(scale, 6)) << "case " << i;
    EXPECT_LT((tp::symplectic_inverse(phi) * phi - Mat6::Identity()).cwiseAbs().maxCoeff(),
              1e-12 * scale * scale);
  }
}

// Phi(t2, t0) = Phi(t2, t1) Phi(t1, t0) (group property of the flow), incl. a crossing of
// several revolutions and a backward leg.
TEST(Kepler, StmComposition) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double e = (i % 2 == 0) ? 0.7 * uni(rng) : 1.1 + 2.0 * uni(rng);
    const double nu = (i % 2 == 0) ? 6.28 * uni(rng) : (2.0 * uni(rng) - 1.0);
    const Vec6 x0 = make_conic(1.0, 1.0, e, nu, rng);
    const double t1 = (2.0 * uni(rng) - 1.0) * (i % 2 == 0 ? 20.0 : 3.0);
    const double t2 = (2.0 * uni(rng) - 1.0) * (i % 2 == 0 ? 20.0 : 3.0);
    const auto a = tp::kepler_propagate_with_stm(1.0, x0, t1);
    const auto b = tp::kepler_propagate_with_stm(1.0, a.x, t2 - t1);
    const auto c = tp::kepler_propagate_with_stm(1.0, x0, t2);
    const Mat6 prod = b.stm * a.stm;
    const double scale = std::max({1.0, c.stm.cwiseAbs().maxCoeff(),
                                   b.stm.cwiseAbs().maxCoeff() * a.stm.cwiseAbs().maxCoeff()});
    EXPECT_LT((prod - c.stm).cwiseAbs().maxCoeff(), 1e-10 * scale) << "case " << i;
    EXPECT_LT((b.x - c.x).norm(), 1e-10 * std::max(1.0, c.x.norm())) << "case " << i;
  }
}

// The primer form [P; Pdot] = Phi [P0; Pdot0] (OPBURN eq. 22) and the adjoint form
// nu = Phi^{-T} nu0 describe the same costate: J nu(t) = [P; Pdot](t). The adjoint pairing
// nu(t) . dx(t) is constant along the arc, and the primer obeys its own equations
// dP/dt = Pdot, d(Pdot)/dt = G(r) P with G = gm/r^3 (3 rr^T/r^2 - I) (checked by central
// differences in time: OPBURN eqs. 17-18 with the inverse-square gravity of eq. 20).
TEST(Kepler, CostateTransport) {
  const double gm = 1.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  const Mat6 j = tp::symplectic_unit();
  for (int i = 0; i < 50; ++i) {
    const Vec6 x0 = make_conic(gm, 1.0, 0.5 * (1.0 + uni(rng)), 3.0 * uni(rng), rng);
    Vec6 nu0, dx0;
    for (int k = 0; k < 6; ++k) {
      nu0[k] = uni(rng);
      dx0[k] = uni(rng);
    }
    const double dt = 4.0 * uni(rng);
    const auto res = tp::kepler_propagate_with_stm(gm, x0, dt);
    const Vec6 nu = tp::kepler_adjoint_propagate(gm, x0, nu0, dt);
    EXPECT_NEAR(nu.dot(res.stm * dx0), nu0.dot(dx0), 1e-11 * (1.0 + nu.norm() * dx0.norm()));
    const Vec6 primer = tp::kepler_primer_propagate(gm, x0, j * nu0, dt);
    EXPECT_LT((primer - j * nu).norm(), 1e-11 * (1.0 + primer.norm()));
    // Time derivative of the primer, [Pdot, G P], against central differences in time (step
    // 1e-4; each entry within 1e-6 (1 + |P|) / sqrt(3), so each half within 1e-6 (1 + |P|)).
    const Vec3 r = res.x.head<3>();
    const double rn = r.norm();
    const Eigen::Matrix3d g =
        gm / (rn * rn * rn) * (3.0 * r * r.transpose() / (rn * rn) - Eigen::Matrix3d::Identity());
    Vec6 dpdt;
    dpdt << primer.tail<3>(), g * primer.head<3>();
    const auto primer_at = [&](const Eigen::VectorXd& s) {
      return Eigen::VectorXd(tp::kepler_primer_propagate(gm, x0, j * nu0, dt + s[0]));
    };
    targetkit::test_support::DerivativeCheckOptions o;
    o.step = 1e-4;
    o.rel_tol = 0.0;
    o.abs_tol = 1e-6 * (1.0 + primer.norm()) / std::sqrt(3.0);
    const auto rep = targetkit::test_support::check_jacobian(primer_at, Eigen::VectorXd::Zero(1),
                                                             Eigen::MatrixXd(dpdt), o);
    EXPECT_TRUE(rep.ok) << "case " << i << ": " << rep.text;
  }
}

TEST(Kepler, RejectsBadInput) {
  Vec6 x0;
  x0 << 7000e3, 0, 0, 0, 7500, 0;
  try {
    tp::kepler_propagate(-1.0, x0, 10.0);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "kepler_propagate: gm must be finite and > 0 m^3/s^2, got -1");
  }
  try {
    tp::kepler_propagate_with_stm(3.986e14, x0, std::nan(""));
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "kepler_propagate_with_stm: dt must be finite, got nan");
  }
  Vec6 zero = Vec6::Zero();
  zero[4] = 1.0;
  EXPECT_THROW(tp::kepler_propagate(3.986e14, zero, 10.0), tk::InputError);
}

// Minimum radius of a coast arc. Exact cases by construction (the periapsis radius rp of a
// conic built from rp; Kepler's third law for the period), then seeded random conics against
// the smallest radius of 4001 samples of the arc, which may not be below it and lies within the
// sampling error above it.
TEST(Kepler, MinRadiusOfArc) {
  const double gm = tk::constants::kGmEarth;
  std::mt19937_64 rng(20261217);
  const double rp = 7000.0 * kKm, e = 0.3;
  const double a = rp / (1.0 - e);
  const double period = tk::constants::kTwoPi * std::sqrt(a * a * a / gm);
  const Vec6 apo = make_conic(gm, rp, e, tk::constants::kPi, rng);
  // From apoapsis: half a period reaches periapsis, 0.45 of one does not (ends above rp).
  EXPECT_NEAR(tp::kepler_min_radius(gm, apo, 0.5001 * period), rp, 1e-6 * rp);
  EXPECT_GT(tp::kepler_min_radius(gm, apo, 0.45 * period), rp * 1.01);
  // Backwards over the same half orbit, and across several revolutions.
  EXPECT_NEAR(tp::kepler_min_radius(gm, apo, -0.5001 * period), rp, 1e-6 * rp);
  EXPECT_NEAR(tp::kepler_min_radius(gm, apo, 3.2 * period), rp, 1e-6 * rp);
  // Starting just after periapsis, an arc of 0.9 periods
  // passes apoapsis and comes back down without reaching periapsis again.
  const Vec6 after = make_conic(gm, rp, e, 0.2, rng);
  EXPECT_GT(tp::kepler_min_radius(gm, after, 0.9 * period), rp * 1.001);
  EXPECT_NEAR(tp::kepler_min_radius(gm, after, 0.99 * period), rp, 1e-6 * rp);
  // Hyperbolic flyby: inbound through periapsis, and an outbound arc that never sees it.
  const double eh = 1.8;
  const Vec6 in = make_conic(gm, rp, eh, -1.0, rng);
  EXPECT_NEAR(tp::kepler_min_radius(gm, in, 20000.0), rp, 1e-6 * rp);
  const Vec6 out = make_conic(gm, rp, eh, 0.5, rng);
  EXPECT_NEAR(tp::kepler_min_radius(gm, out, 5000.0), out.head<3>().norm(), 1e-9 * rp);

  std::uniform_real_distribution<double> uni(0.0, 1.0);
  for (int i = 0; i < 300; ++i) {
    const bool hyperbolic = i % 3 == 2;
    const double rpi = (6600.0 + 30000.0 * uni(rng)) * kKm;
    const double ei = hyperbolic ? 1.1 + 2.0 * uni(rng) : 0.8 * uni(rng);
    const double nu = hyperbolic ? (2.0 * uni(rng) - 1.0) * 0.8 * std::acos(-1.0 / ei)
                                 : tk::constants::kTwoPi * uni(rng);
    const Vec6 x0 = make_conic(gm, rpi, ei, nu, rng);
    const double t_scale = tk::constants::kTwoPi * std::sqrt(rpi * rpi * rpi / gm);
    const double dt = (2.0 * uni(rng) - 1.0) * 1.5 * t_scale;
    double sampled = 1e300;
    for (int k = 0; k <= 4000; ++k) {
      sampled = std::min(sampled, tp::kepler_propagate(gm, x0, dt * k / 4000.0).head<3>().norm());
    }
    const double got = tp::kepler_min_radius(gm, x0, dt);
    EXPECT_LE(got, sampled * (1.0 + 1e-12)) << "case " << i;
    EXPECT_GE(got, rpi * (1.0 - 1e-12)) << "case " << i;
    EXPECT_GT(got, sampled * (1.0 - 1e-3)) << "case " << i;
  }
}
