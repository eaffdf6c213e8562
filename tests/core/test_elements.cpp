// Keplerian, spherical (OPBURN) and entry-interface (Orion) state forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/geodesy.hpp"

using namespace targetkit;
using constants::kDegToRad;
using constants::kPi;

namespace {
Vec6 km_state(double x, double y, double z, double vx, double vy, double vz) {
  Vec6 s;
  s << x, y, z, vx, vy, vz;
  return s * 1000.0;
}
double deg(double rad) { return rad / kDegToRad; }
}  // namespace

// Vallado (4th ed.) Example 2-5 (RV2COE), mu = 398600.4418 km^3/s^2:
// r = (6524.834, 6862.875, 6448.296) km, v = (4.901327, 5.533756, -1.976341) km/s ->
// p = 11067.790 km, a = 36127.343 km, e = 0.832853, i = 87.870 deg, RAAN = 227.898 deg,
// argp = 53.38 deg, nu = 92.335 deg. Tolerances: half a unit of the last printed digit, except p
// and a: from the printed r, v and mu, p = |r x v|^2/mu = 11067.7983 km and a = -mu/(2 energy) =
// 36127.3376 km (checked by hand with any mu in 398600.4415..398600.4418), 8 m and 5 m from the
// printed values, which were rounded from intermediate quantities in the book; asserted to 10 m.
TEST(Elements, ValladoExample25) {
  const double mu = 398600.4418e9;
  const Vec6 x = km_state(6524.834, 6862.875, 6448.296, 4.901327, 5.533756, -1.976341);
  const KeplerianElements el = cartesian_to_keplerian(x, mu);
  const double p = el.semi_major_axis_m * (1 - el.eccentricity * el.eccentricity);
  EXPECT_NEAR(p / 1000.0, 11067.790, 1e-2);
  EXPECT_NEAR(el.semi_major_axis_m / 1000.0, 36127.343, 1e-2);
  EXPECT_NEAR(el.eccentricity, 0.832853, 5e-7);
  EXPECT_NEAR(deg(el.inclination_rad), 87.870, 5e-3);  // printed to 0.01 deg
  EXPECT_NEAR(deg(el.raan_rad), 227.898, 5e-4);
  EXPECT_NEAR(deg(el.arg_periapsis_rad), 53.38, 5e-3);
  EXPECT_NEAR(deg(el.true_anomaly_rad), 92.335, 5e-4);
  const Vec6 back = keplerian_to_cartesian(el, mu);
  EXPECT_LT((back - x).head<3>().norm(), 1e-6);
  EXPECT_LT((back - x).tail<3>().norm(), 1e-9);
}

// Curtis, Orbital Mechanics for Engineering Students, Example 4.3, mu = 398600 km^3/s^2:
// r = (-6045, -3490, 2500) km, v = (-3.457, 6.618, 2.533) km/s -> h = 58310 km^2/s,
// i = 153.2 deg, RAAN = 255.3 deg, e = 0.1712, argp = 20.07 deg, nu = 28.45 deg, a = 8788 km.
TEST(Elements, CurtisExample43) {
  const double mu = 398600e9;
  const Vec6 x = km_state(-6045, -3490, 2500, -3.457, 6.618, 2.533);
  const KeplerianElements el = cartesian_to_keplerian(x, mu);
  const double h = std::sqrt(mu * el.semi_major_axis_m * (1 - el.eccentricity * el.eccentricity));
  EXPECT_NEAR(h / 1e6, 58310, 5);
  EXPECT_NEAR(deg(el.inclination_rad), 153.2, 0.05);
  EXPECT_NEAR(deg(el.raan_rad), 255.3, 0.05);
  EXPECT_NEAR(el.eccentricity, 0.1712, 5e-5);
  EXPECT_NEAR(deg(el.arg_periapsis_rad), 20.07, 5e-3);
  EXPECT_NEAR(deg(el.true_anomaly_rad), 28.45, 5e-3);
  EXPECT_NEAR(el.semi_major_axis_m / 1000.0, 8788, 0.5);
}

// Curtis Example 4.7 (hyperbolic, COE -> RV), mu = 398600 km^3/s^2: h = 80000 km^2/s, e = 1.4,
// RAAN = 40 deg, i = 30 deg, argp = 60 deg, nu = 30 deg -> r = (-4040, 4815, 3629) km,
// v = (-10.39, -4.772, 1.744) km/s (printed to 4 significant digits).
TEST(Elements, CurtisExample47) {
  const double mu = 398600e9;
  const double h = 80000e6, e = 1.4;
  const double p = h * h / mu;
  const KeplerianElements el{p / (1 - e * e), e, 30 * kDegToRad, 40 * kDegToRad, 60 * kDegToRad,
                             30 * kDegToRad};
  const Vec6 x = keplerian_to_cartesian(el, mu);
  EXPECT_NEAR(x(0) / 1e3, -4040, 0.5);
  EXPECT_NEAR(x(1) / 1e3, 4815, 0.5);
  EXPECT_NEAR(x(2) / 1e3, 3629, 0.5);
  EXPECT_NEAR(x(3) / 1e3, -10.39, 5e-3);
  EXPECT_NEAR(x(4) / 1e3, -4.772, 5e-4);
  EXPECT_NEAR(x(5) / 1e3, 1.744, 5e-4);
}

// Round trips over seeded random elliptic and hyperbolic states, and the documented limits.
TEST(Elements, RandomRoundTrips) {
  const double mu = constants::kGmEarth;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int n = 0;
  for (int k = 0; k < 5000; ++k) {
    Vec6 x;
    x.head<3>() = Vec3(u(rng), u(rng), u(rng)) * 2e7;
    x.tail<3>() = Vec3(u(rng), u(rng), u(rng)) * 9e3;
    if (x.head<3>().norm() < 6.4e6) continue;
    KeplerianElements el;
    try {
      el = cartesian_to_keplerian(x, mu);
    } catch (const InputError&) {
      continue;  // parabolic / rectilinear: measure zero
    }
    const Vec6 back = keplerian_to_cartesian(el, mu);
    EXPECT_LT((back - x).head<3>().norm(), 1e-8 * x.head<3>().norm()) << k;
    EXPECT_LT((back - x).tail<3>().norm(), 1e-8 * x.tail<3>().norm()) << k;
    ++n;
  }
  EXPECT_GT(n, 4000);
  // Circular equatorial: raan = argp = 0, nu = true longitude.
  const double r = 7e6, vc = std::sqrt(mu / r);
  Vec6 c;
  c << r * std::cos(1.0), r * std::sin(1.0), 0.0, -vc * std::sin(1.0), vc * std::cos(1.0), 0.0;
  const KeplerianElements ce = cartesian_to_keplerian(c, mu);
  EXPECT_NEAR(ce.eccentricity, 0.0, 1e-12);
  EXPECT_EQ(ce.raan_rad, 0.0);
  EXPECT_EQ(ce.arg_periapsis_rad, 0.0);
  EXPECT_NEAR(ce.true_anomaly_rad, 1.0, 1e-12);
  EXPECT_LT((keplerian_to_cartesian(ce, mu) - c).head<3>().norm(), 1e-6);
  // Circular inclined: argp = 0, nu = argument of latitude.
  const KeplerianElements ci{7e6, 0.0, 0.5, 2.0, 0.0, 0.7};
  const KeplerianElements cib = cartesian_to_keplerian(keplerian_to_cartesian(ci, mu), mu);
  EXPECT_NEAR(cib.raan_rad, 2.0, 1e-12);
  EXPECT_NEAR(cib.true_anomaly_rad, 0.7, 1e-9);
  // Retrograde equatorial ellipse: i = pi, raan = 0.
  const KeplerianElements re{9e6, 0.2, kPi, 0.0, 1.2, 0.4};
  const KeplerianElements reb = cartesian_to_keplerian(keplerian_to_cartesian(re, mu), mu);
  EXPECT_NEAR(reb.inclination_rad, kPi, 1e-12);
  EXPECT_NEAR(reb.arg_periapsis_rad, 1.2, 1e-9);
  EXPECT_NEAR(reb.true_anomaly_rad, 0.4, 1e-9);
}

TEST(Elements, InputErrors) {
  const double mu = constants::kGmEarth;
  try {
    (void)keplerian_to_cartesian({7e6, 0.1, 0, 0, 0, 0}, -1.0);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "keplerian_to_cartesian: gm must be finite and > 0 m^3/s^2, got -1");
  }
  try {
    (void)keplerian_to_cartesian({7e6, 1.5, 0, 0, 0, 0}, mu);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "keplerian_to_cartesian: semi_major_axis_m must be < 0 for e > 1, got 7000000");
  }
  EXPECT_THROW(keplerian_to_cartesian({-7e6, 2.0, 0, 0, 0, 3.0}, mu),
               InputError);  // beyond asymptote
  Vec6 radial;
  radial << 7e6, 0, 0, 1e3, 0, 0;
  try {
    (void)cartesian_to_keplerian(radial, mu);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "cartesian_to_keplerian: rectilinear state (r x v = 0); elements undefined");
  }
}

// Definitions of the OPBURN spherical form (NASA TN D-7882 Table I: radius, right ascension,
// declination, velocity, flight-path angle, azimuth) on unambiguous cases.
TEST(Spherical, Definitions) {
  Vec6 x;
  x << 7e6, 0, 0, 0, 0, 7.5e3;  // due north
  SphericalState s = cartesian_to_spherical(x);
  EXPECT_NEAR(s.azimuth_rad, 0.0, 1e-15);
  EXPECT_NEAR(s.flight_path_angle_rad, 0.0, 1e-15);
  x << 7e6, 0, 0, 0, 7.5e3, 0;  // due east
  EXPECT_NEAR(cartesian_to_spherical(x).azimuth_rad, kPi / 2, 1e-15);
  x << 7e6, 0, 0, 1e3, 0, 0;  // straight up
  EXPECT_NEAR(cartesian_to_spherical(x).flight_path_angle_rad, kPi / 2, 1e-15);
  x << 0, -7e6, 0, 0, 0, 1.0;
  s = cartesian_to_spherical(x);
  EXPECT_NEAR(s.right_ascension_rad, 1.5 * kPi, 1e-15);
  EXPECT_NEAR(s.declination_rad, 0.0, 1e-15);
}

// OPBURN Table I initial state (radius 6 470 763 m, right ascension 13.2 deg, declination 0,
// velocity 7833 m/s, flight-path angle 0.2 deg per ERRATA.md, azimuth 90 deg): the text says the
// problem lies in the equatorial plane, so z = vz = 0 and the motion is prograde (h along +z).
TEST(Spherical, OpburnTableIInitialState) {
  const SphericalState s{6470763.0, 13.2 * kDegToRad, 0.0, 7833.0, 0.2 * kDegToRad, 90 * kDegToRad};
  const Vec6 x = spherical_to_cartesian(s);
  EXPECT_NEAR(x(2), 0.0, 1e-9);
  EXPECT_NEAR(x(5), 0.0, 1e-9);
  const Vec3 h = x.head<3>().cross(x.tail<3>());
  EXPECT_GT(h.z(), 0.0);
  EXPECT_NEAR(std::asin(x.head<3>().normalized().dot(x.tail<3>().normalized())), 0.2 * kDegToRad,
              1e-15);
  const SphericalState b = cartesian_to_spherical(x);
  EXPECT_NEAR(b.radius_m, s.radius_m, 1e-8);
  EXPECT_NEAR(b.right_ascension_rad, s.right_ascension_rad, 1e-15);
  EXPECT_NEAR(b.speed_mps, s.speed_mps, 1e-11);
  EXPECT_NEAR(b.flight_path_angle_rad, s.flight_path_angle_rad, 1e-15);
  EXPECT_NEAR(b.azimuth_rad, s.azimuth_rad, 1e-14);
}

TEST(Spherical, RandomRoundTrips) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 2000; ++k) {
    Vec6 x;
    x.head<3>() = Vec3(u(rng), u(rng), u(rng)) * 1e7;
    x.tail<3>() = Vec3(u(rng), u(rng), u(rng)) * 8e3;
    const Vec6 back = spherical_to_cartesian(cartesian_to_spherical(x));
    EXPECT_LT((back - x).norm(), 1e-8 * x.head<3>().norm());
  }
}

// Entry form: an Earth-fixed point has zero Earth-relative speed; its inertial velocity is due
// east, horizontal, with speed w * (distance from the axis).
TEST(Entry, EarthFixedPointDefinitions) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const Geodetic site{175.6365 * kDegToRad, 20.0 * kDegToRad, 121920.0};
  Vec6 fixed = Vec6::Zero();
  fixed.head<3>() = geodetic_to_itrf(site);
  const Vec6 x = itrf_to_icrf(fixed, t);
  const EntryState rel = icrf_to_entry(x, t, EntryVelocity::EarthRelative);
  const EntryState in = icrf_to_entry(x, t, EntryVelocity::Inertial);
  EXPECT_NEAR(rel.speed_mps, 0.0, 1e-9);
  EXPECT_NEAR(rel.altitude_m, 121920.0, 1e-6);
  EXPECT_NEAR(rel.longitude_rad, site.longitude_rad, 1e-12);
  EXPECT_NEAR(rel.latitude_rad, site.latitude_rad, 1e-12);
  EXPECT_NEAR(in.speed_mps, kEarthRotationAngleRate * std::hypot(fixed(0), fixed(1)), 1e-6);
  EXPECT_NEAR(in.azimuth_rad, kPi / 2, 1e-9);
  EXPECT_NEAR(in.flight_path_angle_rad, 0.0, 1e-9);
}

// entry_to_icrf is the inverse of icrf_to_entry (both velocity kinds, seeded random states),
// starting from the Orion entry-interface targets of Scarritt, Marchand & Weeks (geodetic
// altitude 121.92 km, longitude 175.6365 deg, geocentric azimuth 49.3291 deg, geocentric
// flight-path angle -5.86 deg); latitude and speed are not in the paper and are chosen here.
TEST(Entry, RoundTrips) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const EarthRotation rot = earth_rotation(t);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (EntryVelocity kind : {EntryVelocity::Inertial, EntryVelocity::EarthRelative}) {
    const EntryState target{121920.0, 175.6365 * kDegToRad, -12.0 * kDegToRad,
                            11000.0,  -5.86 * kDegToRad,    49.3291 * kDegToRad};
    const EntryState back = icrf_to_entry(entry_to_icrf(target, rot, kind), rot, kind);
    EXPECT_LT((to_vector(back) - to_vector(target)).cwiseAbs().maxCoeff(), 1e-8);
    for (int k = 0; k < 300; ++k) {
      Vec6 x;
      x.head<3>() = Vec3(u(rng), u(rng), u(rng)).normalized() * (6.5e6 + 1e6 * (1 + u(rng)));
      x.tail<3>() = Vec3(u(rng), u(rng), u(rng)) * 8e3;
      // Limited by eraGc2gd's latitude accuracy (~5e-13 rad below 1000 km, growing with height,
      // see Geodesy.RoundTripsAndEnu): ~2e-5 m at these radii.
      const Vec6 y = entry_to_icrf(icrf_to_entry(x, rot, kind), rot, kind);
      EXPECT_LT((y - x).head<3>().norm(), 1e-4);
      EXPECT_LT((y - x).tail<3>().norm(), 1e-7);
    }
  }
}

// The analytic Jacobian (6 x 7: state and epoch) against central differences.
TEST(Entry, JacobianMatchesCentralDifferences) {
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  EarthOrientation eop;
  eop.ut1_minus_utc_s = -0.2;
  eop.xp_rad = 1e-6;
  eop.yp_rad = 1.5e-6;
  const EarthRotation rot = earth_rotation(t, eop);
  const EntryState targets[] = {
      {121920.0, 175.6365 * kDegToRad, -12.0 * kDegToRad, 11000.0, -5.86 * kDegToRad,
       49.3291 * kDegToRad},
      {400e3, -60.0 * kDegToRad, 51.6 * kDegToRad, 7660.0, 0.3 * kDegToRad, 130.0 * kDegToRad},
      {20000e3, 10.0 * kDegToRad, -70.0 * kDegToRad, 3000.0, 25.0 * kDegToRad, 300.0 * kDegToRad}};
  for (EntryVelocity kind : {EntryVelocity::Inertial, EntryVelocity::EarthRelative}) {
    for (const EntryState& target : targets) {
      const Vec6 x = entry_to_icrf(target, rot, kind);
      const MatN<6, 7> j = icrf_to_entry_jacobian(x, t, kind, eop);
      // State columns: each row within 1e-6 of its largest state gradient (rows measured in
      // units of that gradient; steps 100 m and 0.1 m/s).
      Eigen::VectorXd row_scale(6), epoch_bound(6);
      for (int r = 0; r < 6; ++r) {
        row_scale[r] = j.row(r).head<6>().cwiseAbs().maxCoeff();
        // Epoch column: the analytic rate omits the precession-nutation and polar-motion rates,
        // below 1e-11 rad/s (precession 20"/yr in X = 3e-12 rad/s; largest nutation-rate terms
        // ~2e-12 rad/s). Their effect is bounded by 4e-11 rad/s times |r| and |v| through the
        // state gradients.
        epoch_bound[r] = 4e-11 * (j.row(r).head<3>().norm() * x.head<3>().norm() +
                                  j.row(r).segment<3>(3).norm() * x.tail<3>().norm());
      }
      const auto of_state = [&](const Eigen::VectorXd& s) {
        return Eigen::VectorXd(to_vector(icrf_to_entry(Vec6(s), rot, kind)));
      };
      targetkit::test_support::DerivativeCheckOptions so;
      so.steps = (Eigen::VectorXd(6) << 100.0, 100.0, 100.0, 0.1, 0.1, 0.1).finished();
      so.rel_tol = 0.0;
      so.abs_tol = 1e-6;
      const auto state_rep = targetkit::test_support::check_jacobian_scaled(
          of_state, Eigen::VectorXd(x), Eigen::MatrixXd(j.leftCols<6>()), Eigen::VectorXd::Ones(6),
          row_scale, so);
      EXPECT_TRUE(state_rep.ok) << state_rep.text;
      // Epoch column: within the bound plus 1e-6 relative (rows in units of their bound).
      const auto of_epoch = [&](const Eigen::VectorXd& dt) {
        return Eigen::VectorXd(to_vector(icrf_to_entry(x, t + dt[0], kind, eop)));
      };
      targetkit::test_support::DerivativeCheckOptions eo;
      eo.step = 1.0;
      eo.rel_tol = 1e-6;
      eo.abs_tol = 1.0;
      const auto epoch_rep = targetkit::test_support::check_jacobian_scaled(
          of_epoch, Eigen::VectorXd::Zero(1), Eigen::MatrixXd(j.rightCols<1>()),
          Eigen::VectorXd::Ones(1), epoch_bound, eo);
      EXPECT_TRUE(epoch_rep.ok) << epoch_rep.text;
    }
  }
}

// inclination_rad: the angle of r x v from z (i = acos(h_z / |h|), Vallado, Fundamentals of
// Astrodynamics and Applications, 4th ed., Algorithm 9), prograde, polar and retrograde, and 0
// for a rectilinear state; cartesian_to_keplerian reports the same angle.
TEST(Elements, InclinationOfTheAngularMomentum) {
  Vec6 x;
  x << 7000e3, 0.0, 0.0, 0.0, 7500.0 * std::cos(0.3), 7500.0 * std::sin(0.3);
  EXPECT_NEAR(inclination_rad(x), 0.3, 1e-15);
  EXPECT_EQ(cartesian_to_keplerian(x, constants::kGmEarth).inclination_rad, inclination_rad(x));
  x << 7000e3, 0.0, 0.0, 0.0, 0.0, 7500.0;
  EXPECT_NEAR(inclination_rad(x), 0.5 * constants::kPi, 1e-15);
  x << 7000e3, 0.0, 0.0, 0.0, -7500.0, 0.0;
  EXPECT_NEAR(inclination_rad(x), constants::kPi, 1e-15);
  x << 7000e3, 0.0, 0.0, -100.0, 0.0, 0.0;
  EXPECT_EQ(inclination_rad(x), 0.0);
}
