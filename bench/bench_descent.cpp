// Powered-descent guidance (Rea & Bishop): one guidance call (constant thrust acceleration,
// section X), the Ipopt reference solve of the same state, and the bounded search (section IX).
// Run: bench_descent --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "targetkit/descent/bounded.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/descent/reference/ipopt_descent.hpp"

using namespace targetkit;
using namespace targetkit::descent;

namespace {

DescentProblem table1(double east_m, double amin) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const Vec6 x = topocentric_state(3100.0, east_m, 6000.0, 350.0, -18.65 * kDeg, 104.0 * kDeg);
  DescentProblem p;
  p.position = x.head<3>();
  p.velocity = x.tail<3>();
  p.target_position = Vec3(0.0, 0.0, 100.0);
  p.target_velocity = Vec3(0.0, 0.0, -5.0);
  p.accel = {amin, 5.5};
  return p;
}

void BM_GuidanceCall(benchmark::State& state) {
  const DescentProblem p = table1(state.range(0) == 0 ? -21120.0 : -11120.0, 0.0);
  const GuidanceTarget tgt{p.target_position, p.target_velocity};
  int evals = 0, dual = 0;
  bool certified = false;
  for (auto _ : state) {
    const DescentSolution s = descent_guidance(p.position, p.velocity, tgt, p.gravity, p.accel);
    benchmark::DoNotOptimize(s.time_of_flight);
    evals = s.function_evaluations;
    dual = s.dual_iterations;
    certified = s.certified_minimum;
  }
  state.counters["section_x_evals"] = evals;
  state.counters["dual_iterations"] = dual;
  state.counters["certified"] = certified ? 1 : 0;
}
BENCHMARK(BM_GuidanceCall)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// A warm-started call: the state 10 s along the first call's arc, started from that call's
// primer with its time of flight reduced by 10 s (the closed-loop option guidance.warm_start).
void BM_GuidanceCallWarmStart(benchmark::State& state) {
  const DescentProblem p = table1(state.range(0) == 0 ? -21120.0 : -11120.0, 0.0);
  const GuidanceTarget tgt{p.target_position, p.target_velocity};
  const DescentSolution first = descent_guidance(p.position, p.velocity, tgt, p.gravity, p.accel);
  const DescentSample x = first.state_at(10.0);
  ConstantAccelOptions o = guidance_default_options();
  o.warm_start = true;
  o.warm_c_v = first.c_v;
  o.warm_c_r = first.c_r;
  o.warm_time_of_flight = first.time_of_flight - 10.0;
  bool certified = false;
  for (auto _ : state) {
    const DescentSolution s = descent_guidance(x.position, x.velocity, tgt, p.gravity, p.accel, o);
    benchmark::DoNotOptimize(s.time_of_flight);
    certified = s.certified_minimum && s.dual_iterations == 0;
  }
  state.counters["answered_warm"] = certified ? 1 : 0;
}
BENCHMARK(BM_GuidanceCallWarmStart)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The section X search alone (ConstantAccelMethod::SectionX: scan, then the certificate check).
void BM_SectionXSearchOnly(benchmark::State& state) {
  const DescentProblem p = table1(state.range(0) == 0 ? -21120.0 : -11120.0, 0.0);
  ConstantAccelOptions o = guidance_default_options();
  o.method = ConstantAccelMethod::SectionX;
  for (auto _ : state) {
    const DescentSolution s = solve_constant_acceleration(p, o);
    benchmark::DoNotOptimize(s.time_of_flight);
  }
}
BENCHMARK(BM_SectionXSearchOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_IpoptReference(benchmark::State& state) {
  const DescentProblem p = table1(state.range(0) == 0 ? -21120.0 : -11120.0, 0.0);
  for (auto _ : state) {
    const reference::IpoptDescentResult r = reference::solve_ipopt(p);
    benchmark::DoNotOptimize(r.tau);
  }
}
BENCHMARK(BM_IpoptReference)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_BoundedSearch(benchmark::State& state) {
  const DescentProblem p = table1(state.range(0) == 0 ? -21120.0 : -11120.0, 1.0);
  for (auto _ : state) {
    const DescentSolution s = solve_bounded_acceleration(p);
    benchmark::DoNotOptimize(s.performance_index);
  }
}
BENCHMARK(BM_BoundedSearch)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_IpoptReferenceBounded(benchmark::State& state) {
  const DescentProblem p = table1(-21120.0, 1.0);
  reference::IpoptDescentOptions o;
  o.constant_accel = false;
  o.segments = 80;
  for (auto _ : state) {
    const reference::IpoptDescentResult r = reference::solve_ipopt(p, o);
    benchmark::DoNotOptimize(r.tau);
  }
}
BENCHMARK(BM_IpoptReferenceBounded)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
