// The EM-1-like DRO mission (York & Howell, "Translunar Finite Burn Mission"): the impulsive
// reference (generator and targeter), the finite-burn solve from it (the 0.5 s aim),
// and the whole Isp and thrust continuation (aim: 60 s to 75 N), with iterations and members;
// the continuation from 1e-12-perturbed starts (robustness).
// Run on one core: taskset -c 0 ./bench_dro_mission
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>

#include "../tests/targeting/dro_optimization_spec.hpp"
#include "targetkit/targeting/dro_mission.hpp"
#include "targetkit/targeting/optimization/dro_optimization.hpp"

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

// optimize_dro_mission(o, c, spec) timed; counters: propellant, Ipopt iterations and, for a
// fixed-time problem, the arrival sensitivity.
void optimization(benchmark::State& state, const DroMissionOptions& o, const DroMissionCase& c,
                  const DroOptimizationSpec& spec) {
  double kg = 0.0, sensitivity = 0.0;
  int iterations = 0;
  for (auto _ : state) {
    const auto d = optimize_dro_mission(o, c, spec, 2);
    if (d.report.status != SolveStatus::Converged) state.SkipWithError(d.report.message.c_str());
    kg = d.optimal_propellant_kg;
    iterations = d.optimization.iterations;
    sensitivity = d.arrival_sensitivity_kg_per_h.value_or(0.0);
    benchmark::DoNotOptimize(d);
  }
  state.counters["propellant_kg"] = kg;
  state.counters["ipopt_iterations"] = iterations;
  if (spec.hold_arrival_epoch) state.counters["arrival_kg_per_h"] = sensitivity;
}

// The 26.7 kN mission's optimization after the targeter (scenario
// earth-moon-dro-finite-burn-optimal.yaml): Ipopt, the re-solve, re-flight and polish of the
// answer.
void BM_DroMissionOptimization(benchmark::State& state) {
  const DroMissionOptions o;
  const auto c = solve_dro_mission_case(o, std::nullopt, 2);
  optimization(state, o, c, test::dro_optimization_spec());
}
BENCHMARK(BM_DroMissionOptimization)->Unit(benchmark::kMillisecond);

// The continuation's lowest-thrust member (49.71 N) optimized at its own flight time (scenario
// earth-moon-dro-continuation-optimal.yaml: hold_arrival_epoch, fix_thrust_junction_epochs,
// Level I at 1e-6 m); the continuation itself (~20 s) is set-up, not timed.
void BM_DroLowestThrustOptimization(benchmark::State& state) {
  const DroMissionOptions o;
  const auto c = solve_dro_mission_case(o, DroContinuationOptions{}, 2);
  DroOptimizationSpec spec = test::dro_optimization_spec();
  spec.start = DroOptimizationStart::LowestThrust;
  spec.hold_arrival_epoch = true;
  spec.options.fix_thrust_junction_epochs = true;
  spec.options.level1_position_tolerance = 1e-6;
  optimization(state, o, c, spec);
}
BENCHMARK(BM_DroLowestThrustOptimization)->Unit(benchmark::kSecond)->Iterations(1);

// The converged finite-burn mission the continuation starts from, and its problem.
struct ContinuationStart {
  DroMissionOptions o;
  CustomProblemSpec finite;
  std::vector<PatchPoint> points;
};
ContinuationStart continuation_start() {
  ContinuationStart s;
  const auto ref = build_dro_reference(s.o);
  const auto imp = solve_custom_problem(ref.spec);
  s.finite = dro_finite_burn_problem(s.o, ref.spec, imp.solved.points, ref.events);
  s.points = solve_custom_problem(s.finite).solved.points;
  return s;
}

// The whole continuation from `points` with `co`; counters: members, lowest thrust, milestone.
void continuation(benchmark::State& state, const ContinuationStart& s,
                  const std::vector<PatchPoint>& points, const DroContinuationOptions& co) {
  DroContinuation c;
  for (auto _ : state) {
    c = continue_dro_mission(s.o, s.finite, points, co);
    benchmark::DoNotOptimize(c);
  }
  state.counters["members"] = static_cast<double>(c.members.size());
  state.counters["lowest_thrust_N"] = c.lowest_thrust_n;
  state.counters["reached_75N"] = c.reached_milestone ? 1.0 : 0.0;
}

void BM_DroContinuation(benchmark::State& state) {
  const auto s = continuation_start();
  continuation(state, s, s.points, DroContinuationOptions{});
}
BENCHMARK(BM_DroContinuation)->Unit(benchmark::kSecond)->Iterations(1);

// The continuation stopped at the 75 N milestone (thrust_floor_N = 75): the 60 s aim.
void BM_DroContinuationTo75N(benchmark::State& state) {
  const auto s = continuation_start();
  DroContinuationOptions co;
  co.thrust_floor_n = co.thrust_milestone_n;
  continuation(state, s, s.points, co);
}
BENCHMARK(BM_DroContinuationTo75N)->Unit(benchmark::kSecond)->Iterations(1);

// Robustness of the family to its start: the converged mission's burn angles each multiplied by
// 1 + 1e-12 u, u uniform in [-1, 1] from the seed (the benchmark's argument), then the whole
// continuation.
void BM_DroContinuationPerturbed(benchmark::State& state) {
  const auto s = continuation_start();
  auto start = s.points;
  std::mt19937_64 rng(static_cast<std::uint64_t>(state.range(0)));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (auto& p : start) {
    if (!p.burn) continue;
    for (int i = 0; i < 3; ++i) p.burn->angles[i] *= 1.0 + 1e-12 * u(rng);
  }
  continuation(state, s, start, DroContinuationOptions{});
}
BENCHMARK(BM_DroContinuationPerturbed)->DenseRange(1, 8)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
