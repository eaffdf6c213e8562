#include "targetkit/core/moon_orientation.hpp"

#include <erfa.h>

#include <cmath>

#include "targetkit/core/constants.hpp"

namespace targetkit {

namespace {

constexpr double kDeg = constants::kPi / 180.0;

}  // namespace

MoonRotationalElements iau_moon_rotational_elements(const Epoch& epoch) {
  const double d = epoch.tdb_seconds() / 86400.0;  // days of TDB from J2000.0
  const double T = d / 36525.0;                    // Julian centuries
  // Archinal et al. (2011) Table 2, Moon: arguments E1..E13 [deg], d in days.
  const double E[14] = {0.0,
                        125.045 - 0.0529921 * d,
                        250.089 - 0.1059842 * d,
                        260.008 + 13.0120009 * d,
                        176.625 + 13.3407154 * d,
                        357.529 + 0.9856003 * d,
                        311.589 + 26.4057084 * d,
                        134.963 + 13.0649930 * d,
                        276.617 + 0.3287146 * d,
                        34.226 + 1.7484877 * d,
                        15.134 - 0.1589763 * d,
                        119.743 + 0.0036096 * d,
                        239.961 + 0.1643573 * d,
                        25.053 + 12.9590088 * d};
  const auto s = [&](int i) { return std::sin(std::fmod(E[i], 360.0) * kDeg); };
  const auto c = [&](int i) { return std::cos(std::fmod(E[i], 360.0) * kDeg); };
  const double alpha = 269.9949 + 0.0031 * T - 3.8787 * s(1) - 0.1204 * s(2) + 0.0700 * s(3) -
                       0.0172 * s(4) + 0.0072 * s(6) - 0.0052 * s(10) + 0.0043 * s(13);
  const double delta = 66.5392 + 0.0130 * T + 1.5419 * c(1) + 0.0239 * c(2) - 0.0278 * c(3) +
                       0.0068 * c(4) - 0.0029 * c(6) + 0.0009 * c(7) + 0.0008 * c(10) -
                       0.0009 * c(13);
  // The linear term reduced first: 13.18 deg/day over decades keeps its digits that way.
  const double w_linear = std::fmod(38.3213 + std::fmod(13.17635815 * d, 360.0), 360.0);
  double w = w_linear - 1.4e-12 * d * d + 3.5610 * s(1) + 0.1208 * s(2) - 0.0642 * s(3) +
             0.0158 * s(4) + 0.0252 * s(5) - 0.0066 * s(6) - 0.0047 * s(7) - 0.0046 * s(8) +
             0.0028 * s(9) + 0.0052 * s(10) + 0.0040 * s(11) + 0.0019 * s(12) - 0.0044 * s(13);
  w = std::fmod(w, 360.0);
  if (w < 0.0) w += 360.0;
  return {alpha * kDeg, delta * kDeg, w * kDeg};
}

Mat3 icrf_to_iau_moon_matrix(const Epoch& epoch) {
  const MoonRotationalElements e = iau_moon_rotational_elements(epoch);
  // ERFA's frame rotations: each eraRz / eraRx multiplies r by R3 / R1 from the left.
  double r[3][3];
  eraIr(r);
  eraRz(constants::kPi / 2.0 + e.pole_right_ascension_rad, r);
  eraRx(constants::kPi / 2.0 - e.pole_declination_rad, r);
  eraRz(e.prime_meridian_rad, r);
  Mat3 m;
  for (int i = 0; i < 3; ++i) m.row(i) << r[i][0], r[i][1], r[i][2];
  return m;
}

}  // namespace targetkit
