// No heap allocation inside propagation steps (issue 3: "No heap allocation inside a
// propagation step"). Global operator new is replaced in this test program to count calls
// while a flag is set; everything else forwards to malloc.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "targetkit/core/constants.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/propagation/events.hpp"
#include "targetkit/propagation/propagator.hpp"
#include "targetkit/propagation/sampling.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_news{0};
void* counted_alloc(std::size_t n, std::size_t align = 0) {
  if (g_counting.load(std::memory_order_relaxed)) g_news.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (n + align - 1) / align * align)
                : std::malloc(n);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return counted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace td = targetkit::dynamics;
namespace tp = targetkit::propagation;
namespace tc = targetkit::constants;

namespace {
struct Counter {
  Counter() {
    g_news = 0;
    g_counting = true;
  }
  ~Counter() { g_counting = false; }
  [[nodiscard]] long count() const { return g_news.load(); }
};
}  // namespace

TEST(IntegratorAllocation, CounterSeesAllocations) {
  Counter c;
  auto* v = new std::vector<double>(100);
  EXPECT_EQ(c.count(), 2);  // the vector object and its buffer
  delete v;
}

TEST(IntegratorAllocation, PropagateAllocatesNothing) {
  const td::TwoBody tb(tc::kGmEarth, tc::kEarthJ2, tc::kEarthEquatorialRadius);
  targetkit::Vec6 x0;
  x0 << 7000e3, 100e3, 0.0, 0.0, 7546.0, 1000.0;
  const td::Cr3bp cr(td::earth_moon());
  targetkit::Vec6 y0;
  y0 << 0.8116690587446858, 0.0, 0.0, 0.0, 0.2546441964253769, 0.0;
  using Thrust = td::FiniteThrustAngles<td::Cr3bp>;
  td::ThrustAxesOptions ax;
  ax.axes = td::ThrustAxes::Vnb;
  ax.vnb_center = cr.primary_position(2);
  const Thrust th(cr, td::cr3bp_engine(td::earth_moon(), 0.2, 2000.0, 1000.0), ax);
  Thrust::State z0;
  z0 << y0, 1.0, 1.2, 0.3, 0.1;
  long n_state, n_stm, n_cr, n_thrust;
  {
    Counter c;
    const auto r = tp::propagate(tb, 0.0, x0, 60000.0, {}, false);
    n_state = c.count();
    EXPECT_GT(r.stats.steps, 50);
  }
  {
    Counter c;
    tp::propagate(tb, 0.0, x0, 60000.0);
    n_stm = c.count();
  }
  {
    Counter c;
    tp::propagate(cr, 0.0, y0, 2.94);
    n_cr = c.count();
  }
  {
    Counter c;
    tp::propagate(th, 0.0, z0, 1.0);
    n_thrust = c.count();
  }
  EXPECT_EQ(n_state, 0);
  EXPECT_EQ(n_stm, 0);
  EXPECT_EQ(n_cr, 0);
  EXPECT_EQ(n_thrust, 0);
}

// Sampling and events allocate their result containers up front; the count must not grow
// with the number of steps.
TEST(IntegratorAllocation, SamplingAndEventsDoNotAllocatePerStep) {
  const td::TwoBody tb(tc::kGmEarth);
  targetkit::Vec6 x0;
  x0 << 7000e3, 0.0, 0.0, 0.0, 7546.0, 1000.0;
  std::vector<tp::Event<td::TwoBody>> events = {
      {"apse", [](double, const targetkit::Vec6& x) { return x.head<3>().dot(x.tail<3>()); },
       tp::EventDirection::Any, false}};
  auto count_for = [&](double t1) {
    Counter c;
    const auto s = tp::propagate_uniform(tb, 0.0, x0, t1, 11);
    const auto e = tp::propagate_with_events(tb, 0.0, x0, t1, events);
    return c.count();
  };
  const long short_run = count_for(6000.0);       // ~1 orbit, a few apses
  const long long_run = count_for(5.0 * 6000.0);  // ~5 orbits, 10 apses
  EXPECT_EQ(short_run, long_run);
  EXPECT_LT(short_run, 20);
}
