// The analytic ephemeris against independently published positions.
#include <erfa.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "de440s_published.hpp"
#include "derivative_check.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/factory.hpp"

using namespace targetkit;
using constants::kDegToRad;

namespace {
constexpr double kArcsec = constants::kPi / (180.0 * 3600.0);
Vec6 km(double x, double y, double z, double vx, double vy, double vz) {
  Vec6 s;
  s << x, y, z, vx, vy, vz;
  return s * 1000.0;
}
}  // namespace

// JPL Horizons (DE441), Moon (301) relative to Earth (399), ICRF, 2000-01-01 12:00:00 TDB:
//   X = -2.916083841877129E+05, Y = -2.667168338540655E+05, Z = -7.610248730658794E+04 km,
//   VX = 6.435313889889519E-01, VY = -6.660876829565195E-01, VZ = -3.013257046610932E-01 km/s.
// Tolerance: ERFA's stated worst-case Moon98 error over 1950-2100 (31.7 km, 172 mm/s).
TEST(AnalyticEphemeris, MoonAgainstHorizonsAtJ2000) {
  const AnalyticEphemeris eph;
  const Vec6 ref = km(-2.916083841877129E+05, -2.667168338540655E+05, -7.610248730658794E+04,
                      6.435313889889519E-01, -6.660876829565195E-01, -3.013257046610932E-01);
  const Vec6 got = eph.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(0.0));
  EXPECT_LT((got - ref).head<3>().norm(), 31.7e3);
  EXPECT_LT((got - ref).tail<3>().norm(), 0.172);
  // Direction: worst case 18.3 arcsec.
  EXPECT_LT(std::acos(got.head<3>().normalized().dot(ref.head<3>().normalized())), 18.3 * kArcsec);
}

// JPL Horizons (DE-series), Earth (399) relative to the Sun (10), ICRF, 2000-01-01 12:00:00 TDB:
//   r = (-2.649903367743050E+07, 1.327574173383451E+08, 5.755671847054072E+07) km,
//   v = (-2.979426007043741E+01, -5.018052308799903E+00, -2.175393802830554E+00) km/s.
// Tolerance: ERFA's stated Epv00 maximum heliocentric errors 1900-2100 (11.2 km, 5.0 mm/s).
TEST(AnalyticEphemeris, EarthAgainstHorizonsAtJ2000) {
  const AnalyticEphemeris eph;
  const Vec6 ref = km(-2.649903367743050E+07, 1.327574173383451E+08, 5.755671847054072E+07,
                      -2.979426007043741E+01, -5.018052308799903E+00, -2.175393802830554E+00);
  const Vec6 got = eph.state(Body::Earth, Body::Sun, Epoch::from_tdb_seconds(0.0));
  EXPECT_LT((got - ref).head<3>().norm(), 11.2e3);
  EXPECT_LT((got - ref).tail<3>().norm(), 5.0e-3);
}

// The published DE440s state of de440s_published.hpp (SPICE on de440s.bsp, 2002-02-07 00:00 UTC):
// the Earth-Moon barycentre relative to the Moon, i.e. -EMRAT/(1 + EMRAT) times the Moon
// relative to the Earth. Measured difference of the analytic ephemeris (docs/frames.md):
// 5.81 km in position, 43.9 mm/s in velocity (5.88 km, 44.4 mm/s for the Moon relative to
// the Earth). Tolerance: ERFA's stated
// worst-case Moon98 error over 1950-2100 (31.7 km, 172 mm/s).
TEST(AnalyticEphemeris, MoonAgainstPublishedDe440sState) {
  namespace pub = de440s_published;
  const AnalyticEphemeris eph;
  const Vec6 moon_from_earth =
      eph.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(pub::kEt));
  const Vec6 ours = -pub::kEmrat / (1.0 + pub::kEmrat) * moon_from_earth;
  const Vec6 ref = pub::emb_from_moon_km() * 1000.0;
  const double dr = (ours - ref).head<3>().norm(), dv = (ours - ref).tail<3>().norm();
  std::printf("analytic vs published DE440s EMB-Moon: %.1f m, %.2f mm/s\n", dr, dv * 1e3);
  EXPECT_LT(dr, 31.7e3);
  EXPECT_LT(dv, 0.172);
  EXPECT_GT(dr, 1.0);  // a different ephemeris: kilometres apart, not a copy of the value
}

// Meeus, Astronomical Algorithms (2nd ed.), Example 47.a, 1992 April 12.0 TD: geocentric
// longitude 133.162655 deg and latitude -3.229126 deg (mean ecliptic and equinox of date),
// distance 368409.7 km; with nutation (dpsi = +0.004610 deg, true obliquity 23.440636 deg) the
// apparent right ascension 134.688470 deg and declination 13.768368 deg.
// Note: eraMoon98 implements this same Meeus series, except that it drops the constant
// light-time term (-0.70") of the mean longitude, so this checks the series, its frame
// (GCRS) and our time handling rather than being an independent accuracy test (the Horizons
// tests are). Expected: our longitude exceeds Meeus's by 0.70" (plus his 1e-6 deg rounding).
TEST(AnalyticEphemeris, MoonMeeusExample47a) {
  const Epoch t = Epoch::from_calendar(1992, 4, 12, 0, 0, 0.0, TimeScale::TT);
  const Vec6 m = AnalyticEphemeris().state(Body::Moon, Body::Earth, t);
  double tt1 = 0, tt2 = 0;
  t.julian_date(TimeScale::TT, tt1, tt2);
  double rbp[3][3], rnpb[3][3], r1[3][3];
  double p[3] = {m(0), m(1), m(2)};
  // Mean ecliptic and equinox of date: bias-precession (IAU 2006), then mean obliquity.
  eraPmat06(tt1, tt2, rbp);
  double eq[3], ecl[3];
  eraRxp(rbp, p, eq);
  eraIr(r1);
  eraRx(eraObl06(tt1, tt2), r1);
  eraRxp(r1, eq, ecl);
  const double lambda = std::atan2(ecl[1], ecl[0]) / kDegToRad;
  const double beta = std::atan2(ecl[2], std::hypot(ecl[0], ecl[1])) / kDegToRad;
  EXPECT_NEAR((lambda - 133.162655) * 3600.0, 0.70, 0.05);
  EXPECT_NEAR(beta, -3.229126, 0.05 / 3600.0);
  EXPECT_NEAR(m.head<3>().norm() / 1000.0, 368409.7, 0.05);
  // True equator and equinox of date (IAU 2006/2000A bias-precession-nutation).
  eraPnm06a(tt1, tt2, rnpb);
  double tod[3];
  eraRxp(rnpb, p, tod);
  double ra = std::atan2(tod[1], tod[0]) / kDegToRad;
  if (ra < 0) ra += 360.0;
  const double dec = std::atan2(tod[2], std::hypot(tod[0], tod[1])) / kDegToRad;
  const double cosd = std::cos(dec * kDegToRad);
  // The 0.70" in longitude projects onto RA/Dec through the ecliptic-equator angle.
  EXPECT_NEAR(std::hypot((ra - 134.688470) * cosd, dec - 13.768368) * 3600.0, 0.70, 0.1);
}

// Internal consistency: any pair is formed from the same two series.
TEST(AnalyticEphemeris, PairsAreConsistent) {
  const AnalyticEphemeris eph;
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const Vec6 me = eph.state(Body::Moon, Body::Earth, t);
  const Vec6 se = eph.state(Body::Sun, Body::Earth, t);
  const Vec6 sm = eph.state(Body::Sun, Body::Moon, t);
  EXPECT_LT((sm - (se - me)).norm(), 1e-6);
  EXPECT_LT((eph.state(Body::Earth, Body::Moon, t) + me).norm(), 1e-9);
  EXPECT_LT((eph.state(Body::Moon, Body::Sun, t) + sm).norm(), 1e-6);
  EXPECT_EQ(eph.state(Body::Moon, Body::Moon, t), Vec6::Zero());
  EXPECT_LT((eph.position(Body::Sun, Body::Moon, t) - sm.head<3>()).norm(), 1e-6);
  EXPECT_LT((moon_state_gcrs(t) - me).norm(), 1e-9);
  EXPECT_LT((earth_state_heliocentric(t) + se).norm(), 1e-6);
  // Physical ranges: lunar distance 356 000 - 407 000 km; Sun 0.983 - 1.017 au.
  EXPECT_GT(me.head<3>().norm(), 3.56e8);
  EXPECT_LT(me.head<3>().norm(), 4.07e8);
  EXPECT_NEAR(se.head<3>().norm() / constants::kAu, 1.0, 0.0175);
}

// The velocities against central differences of the positions (h = 60 s; difference truncation
// ~ a h^2/6 < 2e-6 m/s). Epv00 differentiates its series: agreement to 1e-4 m/s. Moon98
// differentiates its series in ecliptic-of-date coordinates and rotates the result to GCRS without
// the precession matrix's own rate (general precession 50.3"/yr = 7.7e-12 rad/s, times |r|:
// ~3e-3 m/s at the Moon; asserted with a 20% margin): measured 2.8e-3 m/s at this epoch, far
// below Moon98's stated 36 mm/s RMS velocity error.
TEST(AnalyticEphemeris, VelocityIsPositionDerivative) {
  const AnalyticEphemeris eph;
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  // Each velocity component within tol of the differenced position (the bounds above bound the
  // vector, so each of its components), step 60 s. Measured: Sun 1.1e-5 m/s, Moon 1.9e-3 m/s
  // (the y component; 2.8e-3 m/s for the whole vector).
  auto velocity_check = [&](Body target, Body center, double tol) {
    const auto position = [&](const Eigen::VectorXd& dt) {
      return Eigen::VectorXd(eph.position(target, center, t + dt[0]));
    };
    targetkit::test_support::DerivativeCheckOptions o;
    o.step = 60.0;
    o.rel_tol = 0.0;
    o.abs_tol = tol;
    return targetkit::test_support::check_jacobian(
        position, Eigen::VectorXd::Zero(1), Eigen::MatrixXd(eph.state(target, center, t).tail<3>()),
        o);
  };
  const auto sun = velocity_check(Body::Sun, Body::Earth, 1e-4);
  EXPECT_TRUE(sun.ok) << sun.text;
  const double moon_r = eph.position(Body::Moon, Body::Earth, t).norm();
  const auto moon = velocity_check(Body::Moon, Body::Earth, 7.7e-12 * moon_r * 1.2);
  EXPECT_TRUE(moon.ok) << moon.text;
}

TEST(AnalyticEphemeris, FactoryAndErrors) {
  EXPECT_STREQ(make_ephemeris("analytic")->name(), "analytic (ERFA Moon98 + Epv00)");
  try {
    (void)make_ephemeris("de440");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ephemeris 'de440' is not known (expected 'analytic' or 'spk:PATH')");
  }
  try {
    (void)make_ephemeris("spk:de440.bsp");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "spk 'de440.bsp': cannot be opened: No such file or directory");
  }
  EXPECT_THROW(AnalyticEphemeris().state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(NAN)),
               InputError);
}
