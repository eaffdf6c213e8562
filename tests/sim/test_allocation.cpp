// The simulation loop allocates nothing per step (Targetkit design: guidance and simulation
// inside Monte Carlo loops): counting global operator new around a whole closed-loop flight
// without trajectory recording, guidance calls included.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/landing.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST(Allocation, ClosedLoopFlightWithoutRecordAllocatesNothing) {
  using namespace targetkit::sim;
  LandingConfig c;
  c.initial.range_east_m = -11120.0;
  c.divert = rea_bishop_divert_target();
  c.sample_interval_s = 0.0;
  for (const bool warm : {false, true}) {
    const GuidanceLaw g =
        constant_acceleration_guidance(targetkit::descent::guidance_default_options(), warm);
    (void)simulate_landing(c, g);  // warm-up (function-local statics)
    const long before = g_allocations.load();
    const LandingResult r = simulate_landing(c, g);
    const long after = g_allocations.load();
    ASSERT_TRUE(r.outcome.completed());
    EXPECT_GT(r.outcome.steps, 1000);
    EXPECT_EQ(after - before, 0) << "allocations during one flight of " << r.outcome.steps
                                 << " steps and " << r.outcome.guidance_calls
                                 << " guidance calls, warm start " << warm;
  }
}

TEST(Allocation, BoundedThrustFlightAllocatesNothing) {
  using namespace targetkit::sim;
  LandingConfig c;
  c.initial.range_east_m = -11120.0;
  c.accel = {1.0, 5.5};
  c.sample_interval_s = 0.0;
  const GuidanceLaw g = bounded_acceleration_guidance();
  (void)simulate_landing(c, g);  // warm-up
  const long before = g_allocations.load();
  const LandingResult r = simulate_landing(c, g);
  const long after = g_allocations.load();
  ASSERT_TRUE(r.outcome.completed());
  EXPECT_EQ(after - before, 0) << "allocations during one bounded-thrust flight of "
                               << r.outcome.steps << " steps and " << r.outcome.guidance_calls
                               << " guidance calls";
}
