#pragma once
/// @file The embedded analytic ephemeris: needs no data files.
///
/// - Moon relative to Earth: ERFA eraMoon98 (Meeus 1998 ch. 47 series, GCRS). ERFA states RMS
///   errors over 1950-2100 against ELP/MPP02 of 2.9" in direction, 6.1 km in position and
///   36 mm/s in velocity; worst case 18.3", 31.7 km, 172 mm/s.
/// - Earth relative to the Sun: ERFA eraEpv00 (simplified VSOP2000, BCRS). ERFA states, against
///   DE405 over 1900-2100, heliocentric position errors 3.7 km RMS / 11.2 km max and velocity
///   1.4 / 5.0 mm/s; outside 1900-2100 the errors grow (x2 by 1800/2200).
/// Any pair of Sun, Earth and Moon is formed from these two (e.g. the Sun relative to the Moon
/// is -Earth@Sun - Moon@Earth). Axes: ICRF (GCRS and BCRS axes coincide; the relativistic
/// difference between geocentric and barycentric coordinates, ~1e-8, is ignored).
///
/// JPL SPK kernels (DE440 etc.) plug in as another implementation of the same Ephemeris
/// interface (state(target, center, epoch) in ICRF, SI, allocation-free), e.g. a future
/// SpkEphemeris constructed from a kernel path; make_ephemeris() in factory.hpp selects it.
#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

/// The span over which both series' accuracy is stated above, 1950-01-01 to 2100-01-01 TDB, in
/// TDB seconds since J2000 (18262.5 and 36524.5 days from 2000-01-01T12:00 TDB). Outside it
/// the errors grow; the CLI warns about a scenario epoch outside it.
inline constexpr double kAnalyticEphemerisFirstTdbS = -18262.5 * 86400.0;
inline constexpr double kAnalyticEphemerisLastTdbS = 36524.5 * 86400.0;

/// Analytic Sun-Earth-Moon ephemeris from ERFA Moon98 + Epv00. Thread-safe, stateless.
class AnalyticEphemeris final : public Ephemeris {
 public:
  /// State [m, m/s] of `target` relative to `center` at `epoch`, ICRF axes. The Moon series is
  /// evaluated at TT = TDB - 1.657 ms sin(g) (USNO Circular 179 eq. 2.6, leading term; the
  /// remaining < 30 us move the Moon by < 3 cm). No allocation.
  /// @throws InputError when the epoch is not finite.
  [[nodiscard]] Vec6 state(Body target, Body center, const Epoch& epoch) const override;
  /// position() of each target, each series (Moon98, Epv00) evaluated at most once.
  void positions(const Body* targets, int count, Body center, const Epoch& epoch,
                 Vec3* out) const override;
  [[nodiscard]] const char* name() const override { return "analytic (ERFA Moon98 + Epv00)"; }
};

/// Geocentric Moon state [m, m/s] in GCRS (eraMoon98) at `epoch`.
Vec6 moon_state_gcrs(const Epoch& epoch);
/// Heliocentric Earth state [m, m/s] in BCRS/ICRF axes (eraEpv00) at `epoch`.
Vec6 earth_state_heliocentric(const Epoch& epoch);

}  // namespace targetkit
