// AnalyticEphemeris::state, ChebyshevEphemeris::state, SpkEphemeris::state,
// HermiteEphemerisCache::state (including the first use of its lazily filled nodes) and the
// precomputed frame transforms must not allocate (they run inside propagation steps). Global
// operator new is counted while a flag is set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <new>

#include "targetkit/core/elements.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/chebyshev_ephemeris.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"
#include "targetkit/ephemeris/spk.hpp"
#include "targetkit/ephemeris/spk_writer.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load()) g_allocations.fetch_add(1);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace targetkit;

TEST(NoAllocation, EphemerisAndFrames) {
  const AnalyticEphemeris eph;
  const Ephemeris& base = eph;
  const Epoch t = parse_epoch("2024-04-04T15:30:00 TDT");
  const EarthRotation rot = earth_rotation(t);
  Vec6 x;
  x << 6.5e6, 1e5, 2e5, 100.0, 7.6e3, 1e3;
  const ChebyshevEphemeris fit(eph, t, t + 86400.0 * 3);
  const HermiteEphemerisCache cache(std::make_shared<AnalyticEphemeris>(), t.tdb_seconds(),
                                    t.tdb_seconds() + 86400.0 * 3);
  const std::string kernel =
      (std::filesystem::temp_directory_path() / "targetkit_no_allocation.bsp").string();
  write_spk_from_ephemeris(kernel, eph, t.tdb_seconds() - 86400.0, t.tdb_seconds() + 86400.0 * 3);
  const SpkEphemeris spk(kernel);
  std::filesystem::remove(kernel);
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 100; ++k) {
    sink += base.state(Body::Moon, Body::Earth, t + k)(0);
    sink += base.state(Body::Sun, Body::Moon, t + k)(1);
    sink += base.position(Body::Earth, Body::Sun, t + k)(2);
    sink += fit.state(Body::Sun, Body::Moon, t + 1000.0 * k)(4);
    sink += spk.state(Body::Sun, Body::Moon, t + 1000.0 * k)(3);    // three chained segments
    sink += cache.state(Body::Sun, Body::Moon, t + 1000.0 * k)(5);  // fills new nodes
    sink += icrf_to_itrf(x, rot)(3);
    sink += icrf_to_entry_jacobian(x, rot, EntryVelocity::EarthRelative)(0, 0);
    sink += earth_rotation(t + k).icrf_to_itrf(0, 0);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(cache.evaluated_nodes(), 100u);  // the loop did fill nodes
  EXPECT_TRUE(std::isfinite(sink));
}
