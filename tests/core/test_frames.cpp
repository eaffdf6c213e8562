// ICRF <-> ITRF, maneuver axes, CR3BP rotating <-> inertial, WGS-84 geodesy.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/core/geodesy.hpp"

using namespace targetkit;
using constants::kDegToRad;
using constants::kPi;

namespace {
constexpr double kArcsec = kPi / (180.0 * 3600.0);

Vec6 state_km(double x, double y, double z, double vx, double vy, double vz) {
  Vec6 s;
  s << x, y, z, vx, vy, vz;
  return s * 1000.0;
}
}  // namespace

// Vallado, Fundamentals of Astrodynamics and Applications (4th ed.), Example 3-15 and Vallado,
// Seago & Seidelmann, "Implementation issues surrounding the new IAU reference systems for
// astrodynamics", AAS 06-134 (2006), row "GCRF CIO dx,dy=0": 2004-04-06 07:51:28.386009 UTC,
// UT1-UTC = -0.4399619 s, xp = -0.140682", yp = 0.333309".
//   ITRF r = (-1033.4793830, 7901.2952754, 6380.3565958) km, v = (-3.225636520, -2.872451450,
//        5.531924446) km/s
//   GCRF r = (5102.5089592, 6123.0114033, 6378.1369247) km, v = (-4.743220156, 0.790536498,
//        5.533755728) km/s
// The published chain is IAU 2000A (IERS 2003) CIO based; ours is IAU 2006/2000A. The P03 - IAU
// 2000 precession difference at 2004.3 is below 1 mas (Capitaine et al. 2003, A&A 412, 567), i.e.
// below 4 cm at this radius; the published numbers are rounded to 0.1 mm and 1 mm/s*1e-3.
TEST(Frames, ValladoExample315) {
  const Epoch t = parse_epoch("2004-04-06T07:51:28.386009 UTC");
  EarthOrientation eop;
  eop.ut1_minus_utc_s = -0.4399619;
  eop.xp_rad = -0.140682 * kArcsec;
  eop.yp_rad = 0.333309 * kArcsec;
  const Vec6 itrf =
      state_km(-1033.4793830, 7901.2952754, 6380.3565958, -3.225636520, -2.872451450, 5.531924446);
  const Vec6 gcrf =
      state_km(5102.5089592, 6123.0114033, 6378.1369247, -4.743220156, 0.790536498, 5.533755728);
  const Vec6 got_icrf = itrf_to_icrf(itrf, t, eop);
  const Vec6 got_itrf = icrf_to_itrf(gcrf, t, eop);
  EXPECT_LT((got_icrf.head<3>() - gcrf.head<3>()).norm(), 0.04);
  EXPECT_LT((got_itrf.head<3>() - itrf.head<3>()).norm(), 0.04);
  EXPECT_LT((got_icrf.tail<3>() - gcrf.tail<3>()).norm(), 2e-6 * 1000.0);
  EXPECT_LT((got_itrf.tail<3>() - itrf.tail<3>()).norm(), 2e-6 * 1000.0);
}

// Independent invariants: orthonormal rotation; exact round trip; an Earth-fixed point moves in
// ICRF with speed w * (distance from the rotation axis).
TEST(Frames, IcrfItrfInvariants) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const Mat3 m = icrf_to_itrf_matrix(t);
  EXPECT_LT((m * m.transpose() - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(m.determinant(), 1.0, 1e-14);
  EXPECT_LT((itrf_to_icrf_matrix(t) - m.transpose()).norm(), 1e-15);
  const Vec6 x = state_km(-4000.0, 5000.0, 2500.0, 3.0, 4.0, -5.0);
  const Vec6 back = itrf_to_icrf(icrf_to_itrf(x, t), t);
  EXPECT_LT((back - x).head<3>().norm(), 1e-8);
  EXPECT_LT((back - x).tail<3>().norm(), 1e-11);
  Vec6 fixed;
  fixed << 4e6, 3e6, 4e6, 0.0, 0.0, 0.0;
  const Vec6 in = itrf_to_icrf(fixed, t);
  EXPECT_NEAR(in.tail<3>().norm(), kEarthRotationAngleRate * 5e6, 1e-6);
  EXPECT_NEAR(in.head<3>().dot(in.tail<3>()), 0.0, 1e-3);
  // The Earth rotation angle advances exactly 2 pi per stellar day, 86400 / 1.00273781191135448 s
  // of UT1 (IERS Conventions 2010 eq. 5.15); with UT1 - UTC fixed, UT1 runs at the TT rate.
  const double stellar_day = 86400.0 / 1.00273781191135448;
  const double dera = earth_rotation(t + stellar_day).earth_rotation_angle_rad -
                      earth_rotation(t).earth_rotation_angle_rad;
  EXPECT_NEAR(std::remainder(dera, 2.0 * kPi), 0.0, 1e-9);
}

// The rate term: dR/dt = -A, checked against central differences of the full ERFA rotation. The
// neglected precession-nutation rate (< 1e-11 rad/s) bounds the agreement at ~1e-7 relative.
TEST(Frames, RotationRateMatchesFiniteDifferences) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const EarthRotation rot = earth_rotation(t);
  // The nine entries of R(t) against the nine of -A (column-major), each within a third of
  // 1e-6 |A| (so the whole difference is within 1e-6 |A|, Frobenius), step 10 s.
  const auto rotation = [&](const Eigen::VectorXd& dt) {
    const Mat3 r = icrf_to_itrf_matrix(t + dt[0]);
    return Eigen::VectorXd(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(r.data()));
  };
  const Mat3 minus_a = -rot.rate_term;
  targetkit::test_support::DerivativeCheckOptions o;
  o.step = 10.0;
  o.rel_tol = 0.0;
  o.abs_tol = 1e-6 * rot.rate_term.norm() / 3.0;
  const auto rep = targetkit::test_support::check_jacobian(
      rotation, Eigen::VectorXd::Zero(1),
      Eigen::MatrixXd(Eigen::Map<const Eigen::Matrix<double, 9, 1>>(minus_a.data())), o);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// UT1 - UTC shifts the Earth rotation angle by dERA = w * dUT1; polar motion tilts the pole.
TEST(Frames, EarthOrientationParameters) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 UTC");
  EarthOrientation eop;
  eop.ut1_minus_utc_s = 0.3;
  EXPECT_NEAR(
      earth_rotation(t, eop).earth_rotation_angle_rad - earth_rotation(t).earth_rotation_angle_rad,
      0.3 * kEarthRotationAngleRate, 1e-12);
  eop = {};
  eop.xp_rad = 0.2 * kArcsec;
  const Mat3 w = earth_rotation(t, eop).polar_motion;
  EXPECT_NEAR(std::hypot(w(0, 2), w(1, 2)), 0.2 * kArcsec, 1e-15);
  eop.ut1_minus_utc_s = 1.5;
  try {
    (void)earth_rotation(t, eop);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "earth_rotation: ut1_minus_utc_s must be in (-1, 1) s, got 1.5");
  }
}

TEST(Frames, ManeuverAxes) {
  const Vec6 x = state_km(6778.0, 100.0, -50.0, 0.1, 7.5, 1.2);
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  for (const Mat3& m : {vnb_to_icrf_matrix(x), lvlh_to_icrf_matrix(x), rtn_to_icrf_matrix(x)}) {
    EXPECT_LT((m.transpose() * m - Mat3::Identity()).norm(), 1e-14);
    EXPECT_NEAR(m.determinant(), 1.0, 1e-14);
  }
  const Mat3 vnb = vnb_to_icrf_matrix(x);
  EXPECT_LT((vnb.col(0) - v.normalized()).norm(), 1e-15);
  EXPECT_LT((vnb.col(1) - r.cross(v).normalized()).norm(), 1e-15);
  EXPECT_GT(vnb.col(2).dot(r), 0.0);  // B points outward for a prograde state
  EXPECT_LT((icrf_to_vnb_matrix(x) * v - Vec3(v.norm(), 0, 0)).norm(), 1e-9);
  const Mat3 lvlh = lvlh_to_icrf_matrix(x);
  EXPECT_LT((lvlh.col(2) + r.normalized()).norm(), 1e-15);
  EXPECT_LT((lvlh.col(1) + r.cross(v).normalized()).norm(), 1e-15);
  EXPECT_GT(lvlh.col(0).dot(v), 0.0);
  const Mat3 rtn = rtn_to_icrf_matrix(x);
  EXPECT_LT((rtn.col(0) - r.normalized()).norm(), 1e-15);
  EXPECT_LT((icrf_to_lvlh_matrix(x) - lvlh.transpose()).norm(), 1e-15);
  EXPECT_LT((icrf_to_rtn_matrix(x) - rtn.transpose()).norm(), 1e-15);
  Vec6 bad = x;
  bad.tail<3>() = bad.head<3>() * 2e-3;
  try {
    (void)vnb_to_icrf_matrix(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "vnb_to_icrf_matrix: position and velocity are parallel (|r x v| = 0); axes "
                 "undefined");
  }
}

// CR3BP: P2 at rest in the rotating frame moves on the unit-rate circle; round trips.
TEST(Frames, Cr3bpRotatingInertial) {
  const double mu = 0.012150585609624;  // Earth-Moon (e.g. Koon, Lo, Marsden, Ross 2011)
  Vec6 p2;
  p2 << 1.0 - mu, 0, 0, 0, 0, 0;
  const Vec6 in = cr3bp_rotating_to_inertial(p2, 0.0);
  EXPECT_NEAR(in(4), 1.0 - mu, 1e-15);
  const Vec6 in2 = cr3bp_rotating_to_inertial(p2, kPi / 2.0);
  EXPECT_NEAR(in2(1), 1.0 - mu, 1e-15);
  EXPECT_NEAR(in2(3), -(1.0 - mu), 1e-15);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 0; k < 200; ++k) {
    Vec6 x;
    for (int i = 0; i < 6; ++i) x(i) = u(rng);
    const double t = 3.0 * u(rng);
    EXPECT_LT((cr3bp_inertial_to_rotating(cr3bp_rotating_to_inertial(x, t), t) - x).norm(), 1e-14);
    // The Jacobi-like invariant: inertial speed^2 = |v_rot + z x r|^2 for any t.
    const Vec6 a = cr3bp_rotating_to_inertial(x, t);
    const Vec3 vrot = x.tail<3>() + Vec3(-x(1), x(0), 0.0);
    EXPECT_NEAR(a.tail<3>().squaredNorm(), vrot.squaredNorm(), 1e-12);
  }
  const Cr3bpSystem sys =
      Cr3bpSystem::from_primaries(constants::kGmEarth, constants::kGmMoon, 384400e3);
  EXPECT_NEAR(sys.mu, constants::kGmMoon / (constants::kGmEarth + constants::kGmMoon), 1e-16);
  Vec6 x;
  x << 0.8, 0.1, 0.05, 0.01, -0.2, 0.03;
  EXPECT_LT((cr3bp_to_nondimensional(cr3bp_to_dimensional(x, sys), sys) - x).norm(), 1e-15);
  EXPECT_NEAR(cr3bp_to_dimensional(x, sys)(0), 0.8 * 384400e3, 1e-6);
}

// With the primaries' real states: P2 at rest at (1-mu, 0, 0) in the rotating frame is exactly P2,
// when the length is |r12| and the time is 1/omega of the instantaneous frame.
TEST(Frames, Cr3bpWithPrimaryStates) {
  const Vec6 earth = Vec6::Zero();
  Vec6 moon;
  moon << 3.0e8, 2.0e8, 0.5e8, -600.0, 800.0, 100.0;
  const double d = moon.head<3>().norm();
  const double omega = moon.head<3>().cross(moon.tail<3>()).norm() / (d * d);
  Cr3bpSystem sys;
  sys.mu = constants::kGmMoon / (constants::kGmEarth + constants::kGmMoon);
  sys.length_m = d;
  sys.time_s = 1.0 / omega;
  Vec6 p2;
  p2 << 1.0 - sys.mu, 0, 0, 0, 0, 0;
  const Vec6 got = cr3bp_rotating_to_icrf(p2, earth, moon, sys);
  EXPECT_LT((got.head<3>() - moon.head<3>()).norm(), 1e-6);
  // Velocity: the rotation carries the tangential part of the Moon's velocity; the barycenter
  // carries mu times the radial part (the pulsation is not modelled by a fixed length).
  const Vec3 rhat = moon.head<3>() / d;
  const Vec3 v_radial = rhat * rhat.dot(moon.tail<3>());
  const Vec3 expected = moon.tail<3>() - v_radial + sys.mu * v_radial;
  EXPECT_LT((got.tail<3>() - expected).norm(), 1e-9);
  Vec6 x;
  x << 0.83, 0.02, -0.01, 0.003, 0.1, -0.02;
  EXPECT_LT(
      (icrf_to_cr3bp_rotating(cr3bp_rotating_to_icrf(x, earth, moon, sys), earth, moon, sys) - x)
          .norm(),
      1e-13);
}

// Vallado (4th ed.) Example 3-3: r_ECEF = (6524.834, 6862.875, 6448.296) km gives
// geodetic latitude 34.352496 deg, longitude 46.4464 deg, h_ellp = 5085.22 km (WGS-84), and the
// geocentric latitude of the sub-satellite ellipsoid point 34.173429 deg.
// Longitude and height: half a unit of the last printed digit. Latitude: the closed-form value
// (ERFA eraGc2gd) is 34.3524952 deg, 8.5e-7 deg (9 cm) below the printed 34.352496, which comes
// from Vallado's iteration (Algorithm 12) stopped at its tolerance; we assert 1e-6 deg.
TEST(Geodesy, ValladoExample33) {
  const Vec3 r(6524.834e3, 6862.875e3, 6448.296e3);
  const Geodetic g = itrf_to_geodetic(r);
  EXPECT_NEAR(g.latitude_rad / kDegToRad, 34.352496, 1e-6);
  EXPECT_NEAR(g.longitude_rad / kDegToRad, 46.4464, 5e-5);
  EXPECT_NEAR(g.height_m / 1000.0, 5085.22, 5e-3);
  const Vec3 foot = geodetic_to_itrf({g.longitude_rad, g.latitude_rad, 0.0});
  EXPECT_NEAR(geocentric_latitude(foot) / kDegToRad, 34.173429, 1e-6);
  // Reverse: the printed geodetic values give back r within their rounding (lat 5e-7 deg ~ 0.1 m,
  // lon 5e-5 deg ~ 8 m at 9.5e6 m from the axis, h 5 m).
  const Vec3 back = geodetic_to_itrf({46.4464 * kDegToRad, 34.352496 * kDegToRad, 5085.22e3});
  EXPECT_LT((back - r).norm(), 15.0);
}

// WGS-84 defining values (NIMA TR8350.2): the pole is at b = a (1 - f) = 6356752.3142 m.
TEST(Geodesy, PoleAndEquator) {
  const Vec3 pole = geodetic_to_itrf({0.0, kPi / 2.0, 0.0});
  EXPECT_NEAR(pole.z(), 6356752.3142, 1e-4);
  EXPECT_NEAR(std::hypot(pole.x(), pole.y()), 0.0, 1e-6);
  const Vec3 eq = geodetic_to_itrf({kPi / 2.0, 0.0, 1000.0});
  EXPECT_NEAR(eq.y(), 6379137.0, 1e-6);
}

// Round trips. eraGc2gd (Fukushima 2006) returns latitude to 1e-12 rad below 1000 km height;
// at GEO-like heights its latitude error grows to ~3e-11 rad (about 1 mm), measured over 1e5
// random points, so there the round trip is asserted on the position.
TEST(Geodesy, RoundTripsAndEnu) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lon(-kPi, kPi), lat(-kPi / 2 + 1e-6, kPi / 2 - 1e-6),
      h(-1e4, 1e6), hhigh(1e6, 4e7);
  for (int k = 0; k < 1000; ++k) {
    const Geodetic g{lon(rng), lat(rng), h(rng)};
    const Geodetic b = itrf_to_geodetic(geodetic_to_itrf(g));
    EXPECT_NEAR(b.longitude_rad, g.longitude_rad, 1e-12);
    EXPECT_NEAR(b.latitude_rad, g.latitude_rad, 1e-12);
    EXPECT_NEAR(b.height_m, g.height_m, 1e-6);
    const Geodetic gh{lon(rng), lat(rng), hhigh(rng)};
    const Vec3 r = geodetic_to_itrf(gh);
    EXPECT_LT((geodetic_to_itrf(itrf_to_geodetic(r)) - r).norm(), 2e-3);
  }
  const Geodetic site{-80.6 * kDegToRad, 28.5 * kDegToRad, 10.0};
  // A point 1 km along the ellipsoid normal is 1 km Up.
  const Geodetic above{site.longitude_rad, site.latitude_rad, 1010.0};
  EXPECT_LT((itrf_to_enu(geodetic_to_itrf(above), site) - Vec3(0, 0, 1000.0)).norm(), 1e-6);
  const Vec3 enu(123.0, -456.0, 789.0);
  EXPECT_LT((itrf_to_enu(enu_to_itrf(enu, site), site) - enu).norm(), 1e-8);
  const Mat3 m = enu_to_fixed_matrix(site.longitude_rad, site.latitude_rad);
  EXPECT_LT((m.transpose() * m - Mat3::Identity()).norm(), 1e-15);
  EXPECT_NEAR(m.determinant(), 1.0, 1e-15);
}

// d(lon, lat, h)/dr against central differences of eraGc2gd.
TEST(Geodesy, JacobianMatchesFiniteDifferences) {
  const Vec3 pts[] = {Vec3(6524.834e3, 6862.875e3, 6448.296e3), Vec3(-1.2e6, 6.3e6, -0.5e6),
                      Vec3(2e5, -3e5, 6.45e6), Vec3(4e7, 1e6, -2e7)};
  for (const Vec3& r : pts) {
    const Mat3 j = itrf_to_geodetic_jacobian(r);
    // Each row within 1e-7 of its norm (rows in units of their norm, every entry within
    // 1e-7 / sqrt(3)), step 1 m.
    const auto geodetic = [](const Eigen::VectorXd& p) {
      const Geodetic g = itrf_to_geodetic(Vec3(p));
      return Eigen::VectorXd(Vec3(g.longitude_rad, g.latitude_rad, g.height_m));
    };
    const Eigen::VectorXd row_norm = j.rowwise().norm();
    targetkit::test_support::DerivativeCheckOptions o;
    o.step = 1.0;
    o.rel_tol = 0.0;
    o.abs_tol = 1e-7 / std::sqrt(3.0);
    const auto rep = targetkit::test_support::check_jacobian_scaled(
        geodetic, Eigen::VectorXd(r), Eigen::MatrixXd(j), Eigen::VectorXd::Ones(3), row_norm, o);
    EXPECT_TRUE(rep.ok) << rep.text;
  }
  EXPECT_THROW(itrf_to_geodetic_jacobian(Vec3(0, 0, 6.4e6)), NumericalError);
}

TEST(Geodesy, InputErrors) {
  try {
    (void)geodetic_to_itrf({0.0, 2.0, 0.0});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "geodetic_to_itrf: latitude must be in [-pi/2, pi/2] rad, got 2");
  }
  EXPECT_THROW(itrf_to_geodetic(Vec3(NAN, 0, 0)), InputError);
}

// docs/frames.md, "Frames": the ICRF aliases of the table, case-insensitive (issue 17: the
// propagator read only "icrf", the targeter "icrf" and "j2000").
TEST(FrameNames, AliasesAreOneFrameInAnyCase) {
  for (const char* n : {"ICRF", "icrf", "J2000", "j2000", "EME2000", "eme2000", "GCRF", "Gcrf"}) {
    EXPECT_EQ(targetkit::parse_frame(n), targetkit::FrameId::Icrf) << n;
  }
  EXPECT_EQ(targetkit::parse_frame("ecef"), targetkit::FrameId::Itrf);
  EXPECT_EQ(targetkit::parse_frame("ITRF"), targetkit::FrameId::Itrf);
  try {
    (void)targetkit::parse_frame("B1950");
    ADD_FAILURE() << "B1950 accepted";
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "frame 'B1950' is not known (expected ICRF or its aliases J2000, EME2000, GCRF; "
                 "or ITRF, alias ECEF; case-insensitive)");
  }
}
