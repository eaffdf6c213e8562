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

Vec6 AnalyticEphemeris::state(Body target, Body center, const Epoch& epoch) const {
  check_epoch(epoch);
  if (target == center) return Vec6::Zero();
  const double t = epoch.tdb_seconds();
  const bool need_moon = target == Body::Moon || center == Body::Moon;
  const bool need_sun = target == Body::Sun || center == Body::Sun;
  Vec6 moon = need_moon ? moon_gcrs(t) : Vec6::Zero();
  Vec6 sun = need_sun ? Vec6(-earth_helio(t)) : Vec6::Zero();
  auto geocentric = [&](Body b) -> Vec6 {
    switch (b) {
      case Body::Earth:
        return Vec6::Zero();
      case Body::Moon:
        return moon;
      case Body::Sun:
        return sun;
    }
    return Vec6::Zero();
  };
  return geocentric(target) - geocentric(center);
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
