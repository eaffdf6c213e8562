// Optimization on the targeter's discretization (docs/methods-optimization.md), Orion impulsive
// TEI (Scarritt, Marchand & Weeks sec. IV.A, 1.40 km/s ΔV-sum limit), after the targeter: one
// NLP evaluation (Level I re-converged at a moved point, Level II rows and DF = U V, the lunar
// arc minimum-altitude rows, the ΣΔV gradient), and a fixed 300-iteration Ipopt run (not
// converged, docs/methods-optimization.md "Status") with the re-flight and the primer.
// Run on one core: taskset -c 0 ./bench_optimization
#include <benchmark/benchmark.h>

#include "../tests/targeting/orion_mission.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/targeting/optimization/tei_optimization.hpp"
#include "targetkit/targeting/tei.hpp"
#include "targetkit/targeting/trajectory_optimization.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

// As scenarios/orion-tei-impulsive.yaml (the tests' mission) with the 300 s ephemeris cache the
// optimization uses.
TeiMission orion() {
  TeiMission m = test::orion_mission();
  m.ephemeris_cache_step_s = 300.0;
  m.reflight = false;
  return m;
}

struct Feasible {
  TeiProblem pb;
  std::vector<TeiStage> stages;
};
const Feasible& feasible() {
  static const Feasible f = [] {
    Feasible out{build_tei_problem(orion(), std::make_shared<AnalyticEphemeris>()), {}};
    out.stages = solve_tei(out.pb);
    return out;
  }();
  return f;
}

void BM_OrionTeiNlpEvaluation(benchmark::State& state) {
  const auto& f = feasible();
  const TrajectoryOptimizationOptions o;
  const auto targeter = tei_optimization_targeter(f.pb, f.stages.back(), o);
  const TargeterNlp nlp(*targeter, f.stages.back().solved.points, o);
  VecX x = nlp.start();
  double sign = 1.0;
  for (auto _ : state) {
    // Alternate between two points 100 m apart in every coordinate (no cache hit).
    x.array() += sign * 0.1;
    sign = -sign;
    const auto& e = nlp.evaluate(x);
    if (!e.ok) state.SkipWithError(e.message.c_str());
    benchmark::DoNotOptimize(e.objective);
  }
  state.counters["variables"] = nlp.variables();
  state.counters["rows"] = nlp.constraints();
}
BENCHMARK(BM_OrionTeiNlpEvaluation)->Unit(benchmark::kMillisecond);

void BM_OrionTeiOptimization300(benchmark::State& state) {
  const auto& f = feasible();
  TrajectoryOptimizationOptions o;
  o.max_iterations = 300;
  double dv = 0.0;
  for (auto _ : state) {
    const auto r = optimize_tei(f.pb, f.stages.back(), o);
    dv = r.optimization.objective;
    benchmark::DoNotOptimize(r);
  }
  state.counters["delta_v_sum_mps"] = dv;
}
BENCHMARK(BM_OrionTeiOptimization300)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
