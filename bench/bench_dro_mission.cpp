// The EM-1-like DRO mission (York & Howell, "Translunar Finite Burn Mission"): the impulsive
// reference (generator and targeter), the finite-burn solve from it (the 0.5 s aim),
// and the whole Isp and thrust continuation (aim: 60 s to 75 N), with iterations and members.
// Run on one core: taskset -c 0 ./bench_dro_mission
#include <benchmark/benchmark.h>

#include "targetkit/targeting/dro_mission.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

void BM_DroImpulsiveReference(benchmark::State& state) {
  const DroMissionOptions o;
  for (auto _ : state) {
    const auto ref = build_dro_reference(o);
    const auto imp = solve_custom_problem(ref.spec);
    benchmark::DoNotOptimize(imp);
  }
}
BENCHMARK(BM_DroImpulsiveReference)->Unit(benchmark::kMillisecond);

// The finite-burn solve and its re-flight, with (the default) or without the polish.
void finite_burn(benchmark::State& state, bool polish) {
  DroMissionOptions o;
  o.polish.enabled = polish;
  const auto ref = build_dro_reference(o);
  const auto imp = solve_custom_problem(ref.spec);
  const auto fb = dro_finite_burn_problem(o, ref.spec, imp.solved.points, ref.events);
  int iterations = 0, polish_iterations = 0;
  for (auto _ : state) {
    const auto s = solve_custom_problem(fb);  // the solve and its continuous re-flight
    iterations = s.solved.result.iterations;
    polish_iterations = s.polish.iterations;
    benchmark::DoNotOptimize(s);
  }
  state.counters["iterations"] = iterations;
  state.counters["polish_iterations"] = polish_iterations;
}
void BM_DroFiniteBurnSolve(benchmark::State& s) { finite_burn(s, true); }
void BM_DroFiniteBurnSolveWithoutPolish(benchmark::State& s) { finite_burn(s, false); }
BENCHMARK(BM_DroFiniteBurnSolve)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DroFiniteBurnSolveWithoutPolish)->Unit(benchmark::kMillisecond);

void BM_DroContinuation(benchmark::State& state) {
  const DroMissionOptions o;
  const auto ref = build_dro_reference(o);
  const auto imp = solve_custom_problem(ref.spec);
  const auto fb = dro_finite_burn_problem(o, ref.spec, imp.solved.points, ref.events);
  const auto fin = solve_custom_problem(fb);
  DroContinuation c;
  for (auto _ : state) {
    c = continue_dro_mission(o, fb, fin.solved.points, DroContinuationOptions{});
    benchmark::DoNotOptimize(c);
  }
  state.counters["members"] = static_cast<double>(c.members.size());
  state.counters["lowest_thrust_N"] = c.lowest_thrust_n;
}
BENCHMARK(BM_DroContinuation)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
