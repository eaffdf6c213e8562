// The Hermite cache reproduces its source ephemeris between its nodes, and rejects bad spans.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>

#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"

using namespace targetkit;

TEST(HermiteEphemerisCache, AgreesWithSourceBetweenNodes) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const double t0 = parse_epoch("2024-04-01T00:00:00 TDB").tdb_seconds();
  const HermiteEphemerisCache cache(eph, t0, t0 + 12 * 86400.0, 900.0);
  double worst_moon = 0.0, worst_sun = 0.0;
  for (double t = t0 + 123.4; t < t0 + 12 * 86400.0; t += 7777.7) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    worst_moon = std::max(worst_moon, (cache.state(Body::Moon, Body::Earth, e) -
                                       eph->state(Body::Moon, Body::Earth, e))
                                          .head<3>()
                                          .norm());
    worst_sun = std::max(
        worst_sun, (cache.state(Body::Sun, Body::Moon, e) - eph->state(Body::Sun, Body::Moon, e))
                       .head<3>()
                       .norm());
  }
  std::printf("cache - source: Moon %.3g m, Sun (from the Moon) %.3g m\n", worst_moon, worst_sun);
  EXPECT_LT(worst_moon, 0.01);  // m
  EXPECT_LT(worst_sun, 0.05);   // m (1e-13 of the distance; its tidal effect is negligible)
}

TEST(HermiteEphemerisCache, RejectsBadSpans) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  EXPECT_THROW(HermiteEphemerisCache(nullptr, 0.0, 1.0), InputError);
  EXPECT_THROW(HermiteEphemerisCache(eph, 10.0, 5.0), InputError);
  EXPECT_THROW(HermiteEphemerisCache(eph, 0.0, 86400.0, 0.0), InputError);
}
