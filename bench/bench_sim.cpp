// Closed-loop lunar landing (Rea & Bishop section XII): one flight, and Monte Carlo throughput
// (dispersed flights per second on all cores). Table 1 state with the corrected east range
// (ERRATA.md), Table 2 primary target, Tables 3-4.
#include <benchmark/benchmark.h>

#include <thread>

#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/monte_carlo.hpp"

namespace {

using namespace targetkit::sim;

LandingConfig config(double east, bool divert) {
  LandingConfig c;
  c.initial.range_east_m = east;
  if (divert) c.divert = rea_bishop_divert_target();
  return c;
}

void BM_ClosedLoopLanding(benchmark::State& state) {
  const LandingConfig c = config(state.range(0) == 0 ? -11120.0 : -21120.0, state.range(1) != 0);
  const auto g = constant_acceleration_guidance(targetkit::descent::guidance_default_options(),
                                                state.range(2) != 0);
  int calls = 0, steps = 0;
  for (auto _ : state) {
    const LandingResult r = simulate_landing(c, g);
    calls = r.outcome.guidance_calls;
    steps = r.outcome.steps;
    benchmark::DoNotOptimize(r.outcome.final.position_error_m);
  }
  state.counters["guidance_calls"] = calls;
  state.counters["rk4_steps"] = steps;
}
BENCHMARK(BM_ClosedLoopLanding)
    ->ArgNames({"printed_east", "divert", "warm_start"})
    ->Args({0, 0, 0})
    ->Args({1, 0, 0})
    ->Args({0, 1, 0})
    ->Args({0, 0, 1})
    ->Args({1, 0, 1})
    ->Unit(benchmark::kMicrosecond);

void BM_MonteCarloThroughput(benchmark::State& state) {
  const LandingConfig c = config(-11120.0, false);
  const auto g = constant_acceleration_guidance();
  MonteCarloOptions o;
  o.runs = static_cast<std::size_t>(state.range(0));
  o.threads = static_cast<unsigned>(state.range(1));
  std::size_t runs = 0;
  for (auto _ : state) {
    const MonteCarloResult r = run_monte_carlo(c, g, o);
    runs += r.runs.size();
    benchmark::DoNotOptimize(r.summary.position_error_m.mean);
  }
  state.counters["runs_per_s"] =
      benchmark::Counter(static_cast<double>(runs), benchmark::Counter::kIsRate);
  state.counters["threads"] = o.threads;
}
BENCHMARK(BM_MonteCarloThroughput)
    ->ArgNames({"runs", "threads"})
    ->Args({1000, 1})
    ->Args({1000, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
