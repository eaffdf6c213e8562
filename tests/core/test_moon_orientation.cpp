// The IAU WGCCRE 2009 Moon orientation against values of the same model computed by an
// independent implementation: NAIF SPICE (IAU_MOON frame, pck00010 = the WGCCRE 2009 report),
// as tabulated with their SPICE source in Orekit's test resource
// src/test/resources/naif/IAU-pole-NAIF.txt (github.com/CS-SI/Orekit): date (TDB), seconds
// from J2000 TDB, right ascension, declination and prime meridian [rad], and the rotation matrix
// from IAU_MOON to EME2000 (row by row).
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/moon_orientation.hpp"

namespace {

using namespace targetkit;

struct NaifMoon {
  double tdb_s, ra, dec, w;
  double m[9];  // IAU_MOON -> EME2000, row-major
};

// The four MOON rows of IAU-pole-NAIF.txt.
const NaifMoon kNaif[] = {
    {77899221.0,  // 2002-06-21T02:40:21 TDB
     4.646732177025265,
     1.167134850100193,
     0.728488396791086,
     {0.784742433219056, -0.619286028426960, -0.025770690727992, 0.561960211495631,
      0.728410807471633, -0.391941853154661, 0.261495763256731, 0.293091300713084,
      0.919628976949450}},
    {125246421.0,  // 2003-12-21T02:40:21 TDB
     4.660399767857476,
     1.178875921817844,
     1.076152259292776,
     {0.516346150762714, -0.856149909457496, -0.019849058628831, 0.787635123000796,
      0.483868233468261, -0.381447828222714, 0.336180852530375, 0.181325302085026,
      0.924177239070366}},
    {94651259.0,  // 2003-01-01T00:00:59 TDB
     4.649586246761983,
     1.171871135346485,
     1.332440923104798,
     {0.291837656460351, -0.956157141860001, -0.024378317042896, 0.878843008629859,
      0.278123782191400, -0.387662389150622, 0.377446351756309, 0.091709769652227,
      0.921479012075798}},
    {88450821.0,  // 2002-10-21T05:40:21 TDB
     4.645707907185189,
     1.169740617187330,
     3.681500187188512,
     {-0.887384476504484, 0.460295717374702, -0.026012370621899, -0.415060462119287,
      -0.822190194075897, -0.389522910174437, -0.200682843422617, -0.334859877160502,
      0.920649368122233}},
};

double angle_diff(double a, double b) { return std::remainder(a - b, constants::kTwoPi); }

TEST(MoonOrientation, MatchesNaifSpiceIauMoon) {
  for (const auto& n : kNaif) {
    const Epoch t = Epoch::from_tdb_seconds(n.tdb_s);
    const MoonRotationalElements e = iau_moon_rotational_elements(t);
    // 1e-12 rad = 2 micrometres on the lunar surface; the table gives 15 decimals.
    EXPECT_NEAR(angle_diff(e.pole_right_ascension_rad, n.ra), 0.0, 1e-12) << n.tdb_s;
    EXPECT_NEAR(e.pole_declination_rad - n.dec, 0.0, 1e-12) << n.tdb_s;
    EXPECT_NEAR(angle_diff(e.prime_meridian_rad, n.w), 0.0, 1e-11) << n.tdb_s;
    const Mat3 m = icrf_to_iau_moon_matrix(t);  // ICRF -> IAU Moon: the table's transpose
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(m(j, i), n.m[3 * i + j], 1e-12) << i << j;
    }
  }
}

TEST(MoonOrientation, RotationIsOrthonormalAndWInRange) {
  for (double s = -3e9; s <= 3e9; s += 7.3e7) {
    const Epoch t = Epoch::from_tdb_seconds(s);
    const Mat3 m = icrf_to_iau_moon_matrix(t);
    EXPECT_NEAR((m * m.transpose() - Mat3::Identity()).norm(), 0.0, 1e-14);
    EXPECT_NEAR(m.determinant(), 1.0, 1e-14);
    const double w = iau_moon_rotational_elements(t).prime_meridian_rad;
    EXPECT_GE(w, 0.0);
    EXPECT_LT(w, constants::kTwoPi);
  }
}

}  // namespace
