// Orion trans-Earth injection (Scarritt, Marchand & Weeks sec. IV.A) with the two-level
// targeter: the whole impulsive case end to end as `targetkit run` does it (problem build with
// the ephemeris cache and the guess, solve, report), guess + solve, and the solve alone, with
// the iteration count.
// `bench_targeter --robustness=200` instead runs the seeded-perturbation study (patch-point
// positions by up to 100 km, epochs by up to 10 min) and prints the convergence rate and every
// failure. Run on one core: taskset -c 0 ./bench_targeter
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "targetkit/core/constants.hpp"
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
  return m;
}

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
    const auto pts =
        perturb_patch_points(pb.guess.points, static_cast<unsigned>(seed), 100e3, 600.0);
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

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--robustness=", 13) == 0) return robustness(std::stoi(argv[i] + 13));
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
