// The Hermite cache reproduces its source ephemeris between its nodes (position and velocity,
// per body), evaluates its nodes lazily with values independent of the query order, and
// rejects bad spans.
//
// Bounds: cubic Hermite interpolation error h^4 max|x''''| / 384 (Burden & Faires, Numerical
// Analysis, Thm. 3.9), with |x''''| ~ r n^4: Moon (r = 3.84e8 m, n = 2.66e-6 rad/s) at h = 900 s
// 3e-5 m; Sun seen from the Earth (annual term plus the Earth's 4670 km monthly motion about the
// Earth-Moon barycentre, |x''''| ~ 5e-16 m/s^4) at the default h = 2700 s 7e-5 m (7200 s:
// 3e-3 m). Both are below the
// sources' own evaluation noise, ~4e-4 m for Moon98 and ~1e-2 m for Epv00 at 1 AU (the
// round-off of their trigonometric series; docs/frames.md), which sets the bounds below.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"

using namespace targetkit;

namespace {

// Counts calls into the analytic ephemeris.
class CountingEphemeris final : public Ephemeris {
 public:
  Vec6 state(Body target, Body center, const Epoch& epoch) const override {
    calls.fetch_add(1);
    return inner.state(target, center, epoch);
  }
  const char* name() const override { return "counting analytic"; }
  AnalyticEphemeris inner;
  mutable std::atomic<long> calls{0};
};

const double kT0 = parse_epoch("2024-04-01T00:00:00 TDB").tdb_seconds();

struct Worst {
  double moon_r = 0, moon_v = 0, moon_v_fd = 0, sun_r = 0, sun_v = 0;
};

// Worst differences cache - source at off-node epochs over [t0, t0 + days].
Worst compare(const HermiteEphemerisCache& cache, const Ephemeris& eph, double days) {
  Worst w;
  for (double t = kT0 + 123.4; t < kT0 + days * 86400.0; t += 777.7) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    const Vec6 dm = cache.state(Body::Moon, Body::Earth, e) - eph.state(Body::Moon, Body::Earth, e);
    const Vec6 ds = cache.state(Body::Sun, Body::Earth, e) - eph.state(Body::Sun, Body::Earth, e);
    // Moon98's velocity is not the derivative of its position (it omits ~3 mm/s); the cache
    // follows the position series, so compare its velocity with a five-point central
    // difference of the source too (d = 300 s: truncation d^4 |x^(5)| / 30 ~ 1e-10 m/s,
    // round-off ~ 1.5 * 4e-4 m / d = 2e-6 m/s).
    const double d = 300.0;
    auto p = [&](double dt) { return eph.position(Body::Moon, Body::Earth, e + dt); };
    const Vec3 v_fd = (-p(2 * d) + 8.0 * p(d) - 8.0 * p(-d) + p(-2 * d)) / (12.0 * d);
    w.moon_r = std::max(w.moon_r, dm.head<3>().norm());
    w.moon_v = std::max(w.moon_v, dm.tail<3>().norm());
    w.moon_v_fd =
        std::max(w.moon_v_fd, (cache.state(Body::Moon, Body::Earth, e).tail<3>() - v_fd).norm());
    w.sun_r = std::max(w.sun_r, ds.head<3>().norm());
    w.sun_v = std::max(w.sun_v, ds.tail<3>().norm());
  }
  return w;
}

}  // namespace

TEST(HermiteEphemerisCache, AgreesWithSourceBetweenNodes) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const HermiteEphemerisCache cache(eph, kT0, kT0 + 12 * 86400.0, 900.0);
  double worst_moon = 0.0, worst_sun = 0.0;
  for (double t = kT0 + 123.4; t < kT0 + 12 * 86400.0; t += 7777.7) {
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

TEST(HermiteEphemerisCache, PositionAndVelocityErrorPerBody) {
  // The span and nodes used by build_tei_problem: [epoch - 2 d, epoch + 20 d], 900 s Moon nodes,
  // the default 2700 s Sun nodes. Figures quoted in docs/frames.md.
  const AnalyticEphemeris eph;
  const HermiteEphemerisCache cache(std::make_shared<AnalyticEphemeris>(), kT0, kT0 + 22 * 86400.0);
  const Worst w = compare(cache, eph, 22.0);
  std::printf(
      "cache - ERFA over 22 d: Moon %.3g m, %.3g m/s (%.3g m/s against the derivative of "
      "Moon98's position); Sun %.3g m, %.3g m/s\n",
      w.moon_r, w.moon_v, w.moon_v_fd, w.sun_r, w.sun_v);
  EXPECT_LT(w.moon_r, 2e-3);  // m: Moon98 noise ~4e-4 m, interpolation 3e-5 m
  // m/s, against the derivative of the position series: the cache's 60 s node differences
  // carry ~1.5 * 4e-4 m / 60 s = 1e-5 m/s of Moon98's round-off, the reference 2e-6 m/s.
  EXPECT_LT(w.moon_v_fd, 3e-5);
  EXPECT_LT(w.moon_v, 5e-3);  // m/s: Moon98's own velocity omits ~3 mm/s (docs/frames.md)
  EXPECT_LT(w.sun_r, 3e-2);   // m: Epv00 noise ~1e-2 m, interpolation 7e-5 m
  EXPECT_LT(w.sun_v, 1e-4);   // m/s: Epv00's velocity is its position's derivative
}

TEST(HermiteEphemerisCache, SunNodeSpacingIsUsed) {
  // With one-day Sun nodes the interpolation error h^4 |x''''| / 384 is ~70 m (see top), far
  // above the default spacing's error; the Moon, with its own nodes, is unaffected.
  const AnalyticEphemeris eph;
  const HermiteEphemerisCache coarse(std::make_shared<AnalyticEphemeris>(), kT0, kT0 + 6 * 86400.0,
                                     900.0, 86400.0);
  const Worst w = compare(coarse, eph, 6.0);
  EXPECT_GT(w.sun_r, 1.0);
  EXPECT_LT(w.moon_r, 2e-3);
}

TEST(HermiteEphemerisCache, EvaluatesNodesOnlyWhenUsed) {
  auto source = std::make_shared<CountingEphemeris>();
  const HermiteEphemerisCache cache(source, kT0, kT0 + 20 * 86400.0, 900.0, 7200.0);
  EXPECT_EQ(source->calls.load(), 0);
  EXPECT_EQ(cache.evaluated_nodes(), 0u);
  EXPECT_EQ(cache.total_nodes(), (20u * 96u + 1u) + (20u * 12u + 1u));
  // One Moon query inside one interval: its two nodes, five source positions each (the value
  // and the four points of the central difference).
  (void)cache.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(kT0 + 5 * 86400.0 + 100.0));
  EXPECT_EQ(cache.evaluated_nodes(), 2u);
  EXPECT_EQ(source->calls.load(), 10);
  // Again in the same interval: nothing new.
  (void)cache.state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(kT0 + 5 * 86400.0 + 800.0));
  EXPECT_EQ(source->calls.load(), 10);
  // The Sun: two Sun nodes, one source state each.
  (void)cache.state(Body::Sun, Body::Earth, Epoch::from_tdb_seconds(kT0 + 5 * 86400.0 + 100.0));
  EXPECT_EQ(cache.evaluated_nodes(), 4u);
  EXPECT_EQ(source->calls.load(), 12);
  cache.fill_all();
  EXPECT_EQ(cache.evaluated_nodes(), cache.total_nodes());
}

TEST(HermiteEphemerisCache, LazyValuesDoNotDependOnQueryOrder) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const double t1 = kT0 + 4 * 86400.0;
  const HermiteEphemerisCache eager(eph, kT0, t1), forward(eph, kT0, t1), backward(eph, kT0, t1);
  eager.fill_all();
  std::vector<double> times;
  for (double t = kT0; t <= t1; t += 1234.5) times.push_back(t);
  std::vector<Vec6> fwd, bwd(times.size());
  for (double t : times)
    fwd.push_back(forward.state(Body::Sun, Body::Moon, Epoch::from_tdb_seconds(t)));
  for (std::size_t k = times.size(); k-- > 0;)
    bwd[k] = backward.state(Body::Sun, Body::Moon, Epoch::from_tdb_seconds(times[k]));
  for (std::size_t k = 0; k < times.size(); ++k) {
    const Vec6 ref = eager.state(Body::Sun, Body::Moon, Epoch::from_tdb_seconds(times[k]));
    EXPECT_EQ(fwd[k], ref) << "at " << times[k];  // bit-identical
    EXPECT_EQ(bwd[k], ref) << "at " << times[k];
  }
}

TEST(HermiteEphemerisCache, ConcurrentFirstUseGivesTheSameValues) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const double t1 = kT0 + 3 * 86400.0;
  const HermiteEphemerisCache reference(eph, kT0, t1), shared(eph, kT0, t1);
  std::vector<double> times;
  for (double t = kT0; t <= t1; t += 977.0) times.push_back(t);
  std::vector<std::vector<Vec6>> got(4, std::vector<Vec6>(times.size()));
  std::vector<std::thread> pool;
  pool.reserve(4);
  for (int k = 0; k < 4; ++k) {
    pool.emplace_back([&, k] {
      for (std::size_t i = 0; i < times.size(); ++i)
        got[k][i] = shared.state(Body::Moon, Body::Sun, Epoch::from_tdb_seconds(times[i]));
    });
  }
  for (auto& th : pool) th.join();
  for (std::size_t i = 0; i < times.size(); ++i) {
    const Vec6 ref = reference.state(Body::Moon, Body::Sun, Epoch::from_tdb_seconds(times[i]));
    for (int k = 0; k < 4; ++k) EXPECT_EQ(got[k][i], ref);
  }
}

TEST(HermiteEphemerisCache, OutsideTheSpanDefersToTheSource) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const HermiteEphemerisCache cache(eph, kT0, kT0 + 86400.0);
  const Epoch before = Epoch::from_tdb_seconds(kT0 - 1000.0);
  EXPECT_EQ(cache.state(Body::Sun, Body::Moon, before), eph->state(Body::Sun, Body::Moon, before));
  EXPECT_EQ(cache.evaluated_nodes(), 0u);
}

// position() is the position of state(), bit for bit, for every pair of bodies, inside the span
// and outside it (the source's).
TEST(HermiteEphemerisCache, PositionIsTheStatesPosition) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const HermiteEphemerisCache cache(eph, kT0, kT0 + 3.0 * 86400.0);
  const Body bodies[] = {Body::Earth, Body::Moon, Body::Sun};
  for (double t = kT0 - 500.0; t < kT0 + 3.1 * 86400.0; t += 4321.0) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    for (const Body target : bodies) {
      for (const Body center : bodies) {
        const Vec3 r = cache.position(target, center, e);
        EXPECT_EQ(r, Vec3(cache.state(target, center, e).head<3>())) << t - kT0;
        if (target != center) EXPECT_GT(r.norm(), 1e8);
      }
    }
  }
}

// positions(): each target's position() bit for bit, for the cache (inside and outside its
// span, where it defers to the source) and for the analytic source itself, every centre, with a
// target equal to the centre among the others.
TEST(HermiteEphemerisCache, PositionsAreEachPosition) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  const HermiteEphemerisCache cache(eph, kT0, kT0 + 3.0 * 86400.0);
  const Body bodies[] = {Body::Earth, Body::Moon, Body::Sun};
  const Ephemeris* both[] = {&cache, eph.get()};
  for (double t = kT0 - 500.0; t < kT0 + 3.1 * 86400.0; t += 4321.0) {
    const Epoch e = Epoch::from_tdb_seconds(t);
    for (const Ephemeris* x : both) {
      for (const Body center : bodies) {
        std::array<Vec3, 3> out;
        x->positions(bodies, 3, center, e, out.data());
        for (int i = 0; i < 3; ++i) {
          EXPECT_EQ(out[static_cast<std::size_t>(i)], x->position(bodies[i], center, e))
              << x->name() << " " << t - kT0;
        }
        // Two targets, neither the centre (the case of the Moon-centred dynamics).
        const Body pair[] = {center == Body::Earth ? Body::Moon : Body::Earth, Body::Sun};
        if (center == Body::Sun) continue;
        x->positions(pair, 2, center, e, out.data());
        EXPECT_EQ(out[0], x->position(pair[0], center, e));
        EXPECT_EQ(out[1], x->position(pair[1], center, e));
      }
    }
  }
}

TEST(HermiteEphemerisCache, RejectsBadSpans) {
  auto eph = std::make_shared<AnalyticEphemeris>();
  EXPECT_THROW(HermiteEphemerisCache(nullptr, 0.0, 1.0), InputError);
  EXPECT_THROW(HermiteEphemerisCache(eph, 10.0, 5.0), InputError);
  EXPECT_THROW(HermiteEphemerisCache(eph, 0.0, 86400.0, 0.0), InputError);
  try {
    const HermiteEphemerisCache cache(eph, 0.0, 86400.0, 900.0, -1.0);
    FAIL() << "no exception for a negative sun_step";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "ephemeris cache: sun_step must be > 0 s, got -1");
  }
}
