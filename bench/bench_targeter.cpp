// Orion trans-Earth injection (Scarritt, Marchand & Weeks sec. IV.A) with the two-level
// targeter: the whole impulsive case end to end as `targetkit run` does it (problem build with
// the ephemeris cache and the guess, solve, report), guess + solve, and the solve alone, with
// the iteration count.
// The finite-burn chains (sec. IV.B-C: main engine, auxiliary engines with thrust
// continuation) end to end as `targetkit run scenarios/orion-tei-finite-{main,aux}.yaml` does
// them: problem build, guess, impulsive solve, burn seed, finite solve(s), report; with and
// without the re-flight on the uncached ephemeris.
// `bench_targeter --robustness=200` instead runs the seeded-perturbation study (patch-point
// positions by up to 100 km, epochs by up to 10 min) and prints the convergence rate and every
// failure; `--robustness-main=200` and `--robustness-aux=200` run it through the finite chains
// (the impulsive seed is perturbed, then the whole chain solved).
// Run on one core: taskset -c 0 ./bench_targeter
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <cstring>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/tei.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

TeiMission orion() {
  TeiMission m;
  m.epoch = parse_epoch("2024-04-04T15:30:00 TDT");
  m.initial_state_moon << -1236.7970783385588e3, 1268.1142350088496e3, 468.38317094160635e3,
      0.0329108058365355e3, 0.589269803607714e3, -1.528058717568413e3;
  m.entry.altitude_m = 121.92e3;
  m.entry.longitude_rad = 175.6365 * constants::kDegToRad;
  m.entry.azimuth_rad = 49.3291 * constants::kDegToRad;
  m.entry.flight_path_angle_rad = -5.86 * constants::kDegToRad;
  m.max_delta_v_sum_mps = 1400.0;
  m.reflight = false;
  return m;
}

// As scenarios/orion-tei-finite-main.yaml and orion-tei-finite-aux.yaml.
TeiMission orion_finite(bool aux, bool reflight) {
  TeiMission m = orion();
  const TeiEngine main{"main", 33361.6621, 326.0, 9.81};
  const TeiEngine auxiliary{"auxiliary", 4448.0, 309.0, 9.81};
  TeiFiniteBurns fb;
  fb.engines = aux ? std::array<TeiEngine, 3>{auxiliary, auxiliary, auxiliary}
                   : std::array<TeiEngine, 3>{main, main, main};
  fb.continuation_steps = aux ? 4 : 0;
  fb.continuation_engine = main;
  m.finite = fb;
  m.max_delta_v_sum_mps = aux ? 1500.0 : 1400.0;
  m.propellant_budget_kg = 8063.65;
  m.targeter.velocity_tolerance = 1e-5;
  m.reflight = reflight;
  return m;
}

// The chain, the report of its last stage (40 samples per arc); the counters of that stage.
void finite_end_to_end(benchmark::State& state, bool aux, bool reflight) {
  int iterations = 0;
  double dv = 0.0, propellant = 0.0;
  for (auto _ : state) {
    const TeiProblem pb =
        build_tei_problem(orion_finite(aux, reflight), std::make_shared<AnalyticEphemeris>());
    const auto stages = solve_tei(pb);
    const SolveResult report = tei_stage_report(pb, stages.back(), 40);
    if (report.status != SolveStatus::Converged) state.SkipWithError("not converged");
    iterations = 0;
    for (const auto& st : stages) iterations += st.solved.result.iterations;
    dv = report.total_dv_mps();
    propellant = PropellantBudget::used(stages.back().solved.points);
    benchmark::DoNotOptimize(report);
  }
  state.counters["iterations_all_stages"] = iterations;
  state.counters["delta_v_sum_mps"] = dv;
  state.counters["propellant_kg"] = propellant;
}
void BM_OrionTeiFiniteMainEndToEnd(benchmark::State& s) { finite_end_to_end(s, false, false); }
void BM_OrionTeiFiniteAuxEndToEnd(benchmark::State& s) { finite_end_to_end(s, true, false); }
void BM_OrionTeiFiniteMainWithReflight(benchmark::State& s) { finite_end_to_end(s, false, true); }
void BM_OrionTeiFiniteAuxWithReflight(benchmark::State& s) { finite_end_to_end(s, true, true); }
BENCHMARK(BM_OrionTeiFiniteMainEndToEnd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrionTeiFiniteAuxEndToEnd)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrionTeiFiniteMainWithReflight)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrionTeiFiniteAuxWithReflight)->Unit(benchmark::kMillisecond);

void BM_OrionTeiGuessAndSolve(benchmark::State& state) {
  int iterations = 0;
  double dv = 0.0;
  for (auto _ : state) {
    const TeiProblem pb = build_tei_problem(orion(), std::make_shared<AnalyticEphemeris>());
    const auto r = pb.targeter->solve(pb.guess.points);
    iterations = r.result.iterations;
    dv = DeltaVSumLimit::delta_v_sum(r.points);
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = iterations;
  state.counters["delta_v_sum_mps"] = dv;
}
BENCHMARK(BM_OrionTeiGuessAndSolve)->Unit(benchmark::kMillisecond);

// build_tei_problem (Hermite cache, guess) + solve + tei_report (40 samples per arc, as the
// scenario orion-tei-impulsive.yaml); file writing is not included.
void BM_OrionTeiEndToEnd(benchmark::State& state) {
  int iterations = 0;
  double dv = 0.0, altitude_km = 0.0;
  for (auto _ : state) {
    const TeiProblem pb = build_tei_problem(orion(), std::make_shared<AnalyticEphemeris>());
    const auto solved = pb.targeter->solve(pb.guess.points);
    const SolveResult report = tei_report(pb, solved, 40);
    iterations = report.iterations;
    dv = report.total_dv_mps();
    altitude_km = pb.entry->achieved(solved.points.back()).altitude_m / 1000.0;
    benchmark::DoNotOptimize(report);
  }
  state.counters["iterations"] = iterations;
  state.counters["delta_v_sum_mps"] = dv;
  state.counters["entry_altitude_km"] = altitude_km;
}
BENCHMARK(BM_OrionTeiEndToEnd)->Unit(benchmark::kMillisecond);

void BM_OrionTeiSolve(benchmark::State& state) {
  const TeiProblem pb = build_tei_problem(orion(), std::make_shared<AnalyticEphemeris>());
  int iterations = 0;
  for (auto _ : state) {
    const auto r = pb.targeter->solve(pb.guess.points);
    iterations = r.result.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_OrionTeiSolve)->Unit(benchmark::kMillisecond);

int robustness(int n) {
  const TeiProblem pb = build_tei_problem(orion(), std::make_shared<AnalyticEphemeris>());
  int ok = 0;
  for (int seed = 1; seed <= n; ++seed) {
    const auto pts = perturb_patch_points(
        pb.guess.points,
        {.max_position_m = 100e3, .max_epoch_s = 600.0, .seed = static_cast<unsigned>(seed)});
    const auto r = pb.targeter->solve(pts);
    const double dv = DeltaVSumLimit::delta_v_sum(r.points);
    const bool good = r.result.status == SolveStatus::Converged && dv <= 1400.0 + 1e-3;
    if (good) {
      ++ok;
      std::printf("seed %3d converged in %2d iterations, ΔV sum %.1f m/s\n", seed,
                  r.result.iterations, dv);
    } else {
      std::printf("seed %3d FAILED after %2d iterations, ΔV sum %.1f m/s: %s\n", seed,
                  r.result.iterations, dv, r.result.message.c_str());
    }
  }
  std::printf("converged %d of %d (%.1f%%)\n", ok, n, 100.0 * ok / n);
  return 0;
}

// The finite chain from perturbed impulsive seeds: success is the last stage converged (every
// entry target, the ΔV-sum limit and the propellant budget met by the solver).
int robustness_finite(bool aux, int n) {
  const TeiProblem base =
      build_tei_problem(orion_finite(aux, false), std::make_shared<AnalyticEphemeris>());
  int ok = 0, iterations = 0;
  for (int seed = 1; seed <= n; ++seed) {
    TeiProblem pb = base;
    pb.guess.points = perturb_patch_points(
        base.guess.points,
        {.max_position_m = 100e3, .max_epoch_s = 600.0, .seed = static_cast<unsigned>(seed)});
    std::string what;
    bool good = false;
    try {
      const auto stages = solve_tei(pb);
      const TeiStage& last = stages.back();
      const auto& r = last.solved.result;
      good = last.name == "finite" && r.status == SolveStatus::Converged;
      std::string its;
      int sum = 0;
      for (const auto& st : stages) {
        its += (its.empty() ? "" : "+") + std::to_string(st.solved.result.iterations);
        sum += st.solved.result.iterations;
      }
      if (good) iterations += sum;
      what = fmt::format(
          "{} {} ({} iterations), ΔV sum {:.1f} m/s, propellant {:.1f} kg: {}", last.name,
          to_string(r.status), its, DeltaVSumLimit::delta_v_sum(last.solved.points),
          last.solved.points.empty() ? 0.0 : PropellantBudget::used(last.solved.points), r.message);
    } catch (const Error& e) {
      what = std::string("error: ") + e.what();
    }
    if (good) ++ok;
    std::printf("seed %3d %s %s\n", seed, good ? "ok    " : "FAILED", what.c_str());
  }
  std::printf("%s engine chain: converged %d of %d (%.1f%%), mean %.1f iterations (all stages)\n",
              aux ? "auxiliary" : "main", ok, n, 100.0 * ok / n,
              ok > 0 ? static_cast<double>(iterations) / ok : 0.0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--robustness=", 13) == 0) return robustness(std::stoi(argv[i] + 13));
    if (std::strncmp(argv[i], "--robustness-main=", 18) == 0)
      return robustness_finite(false, std::stoi(argv[i] + 18));
    if (std::strncmp(argv[i], "--robustness-aux=", 17) == 0)
      return robustness_finite(true, std::stoi(argv[i] + 17));
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
