/// @file Analytic ephemeris from ERFA eraMoon98 and eraEpv00.
#include "targetkit/ephemeris/analytic_ephemeris.hpp"

#include <erfa.h>

#include <cmath>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/factory.hpp"
#include "targetkit/ephemeris/spk.hpp"

namespace targetkit {
namespace {

constexpr double kDay = 86400.0;
constexpr double kJ2000 = 2451545.0;
constexpr double kAuPerDayToMps = constants::kAu / kDay;

void check_epoch(const Epoch& epoch) {
  if (!std::isfinite(epoch.tdb_seconds()))
    throw InputError("ephemeris: epoch TDB seconds must be finite");
}

Vec6 from_pv(const double pv[2][3]) {
  Vec6 s;
  s << pv[0][0] * constants::kAu, pv[0][1] * constants::kAu, pv[0][2] * constants::kAu,
      pv[1][0] * kAuPerDayToMps, pv[1][1] * kAuPerDayToMps, pv[1][2] * kAuPerDayToMps;
  return s;
}

Vec6 moon_gcrs(double tdb_s) {
  // TT from TDB: leading annual term of TDB - TT (USNO Circular 179 eq. 2.6).
  const double t_cent = tdb_s / (kDay * 36525.0);
  const double tt_s = tdb_s - 0.001657 * std::sin(628.3076 * t_cent + 6.2401);
  double pv[2][3];
  eraMoon98(kJ2000, tt_s / kDay, pv);
  return from_pv(pv);
}

Vec6 earth_helio(double tdb_s) {
  double pvh[2][3], pvb[2][3];
  (void)eraEpv00(kJ2000, tdb_s / kDay, pvh, pvb);  // status +1: outside 1900-2100 (documented)
  return from_pv(pvh);
}

}  // namespace

Vec6 moon_state_gcrs(const Epoch& epoch) {
  check_epoch(epoch);
  return moon_gcrs(epoch.tdb_seconds());
}

Vec6 earth_state_heliocentric(const Epoch& epoch) {
  check_epoch(epoch);
  return earth_helio(epoch.tdb_seconds());
}

namespace {

// The geocentric states of the Moon and the Sun at t, each series evaluated only if asked for.
struct Geocentric {
  Vec6 moon = Vec6::Zero();
  Vec6 sun = Vec6::Zero();
  Geocentric(double t, bool need_moon, bool need_sun) {
    if (need_moon) moon = moon_gcrs(t);
    if (need_sun) sun = -earth_helio(t);
  }
  [[nodiscard]] Vec6 of(Body b) const {
    switch (b) {
      case Body::Earth:
        return Vec6::Zero();
      case Body::Moon:
        return moon;
      case Body::Sun:
        return sun;
    }
    return Vec6::Zero();
  }
};

}  // namespace

Vec6 AnalyticEphemeris::state(Body target, Body center, const Epoch& epoch) const {
  check_epoch(epoch);
  if (target == center) return Vec6::Zero();
  const Geocentric g(epoch.tdb_seconds(), target == Body::Moon || center == Body::Moon,
                     target == Body::Sun || center == Body::Sun);
  return g.of(target) - g.of(center);
}

void AnalyticEphemeris::positions(const Body* targets, int count, Body center, const Epoch& epoch,
                                  Vec3* out) const {
  check_epoch(epoch);
  bool need_moon = false, need_sun = false;
  for (int i = 0; i < count; ++i) {
    if (targets[i] == center) continue;
    need_moon = need_moon || targets[i] == Body::Moon || center == Body::Moon;
    need_sun = need_sun || targets[i] == Body::Sun || center == Body::Sun;
  }
  const Geocentric g(epoch.tdb_seconds(), need_moon, need_sun);
  for (int i = 0; i < count; ++i) {
    out[i] =
        targets[i] == center ? Vec3::Zero() : Vec3((g.of(targets[i]) - g.of(center)).head<3>());
  }
}

std::unique_ptr<Ephemeris> make_ephemeris(std::string_view model) {
  if (model == "analytic") return std::make_unique<AnalyticEphemeris>();
  if (model.substr(0, 4) == "spk:") {
    const std::string path(model.substr(4));
    if (path.empty())
      throw InputError("ephemeris 'spk:': the kernel path is missing (expected spk:PATH)");
    return std::make_unique<SpkEphemeris>(path);
  }
  throw InputError("ephemeris '" + std::string(model) +
                   "' is not known (expected 'analytic' or 'spk:PATH')");
}

}  // namespace targetkit
