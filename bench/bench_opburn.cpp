// OPBURN (NASA TN D-7882) stages per scenario: costate estimate, omega program, inverse-square
// program, each started from the previous stage's converged solution so that one stage is
// timed alone. Results: docs/performance.md.
#include <benchmark/benchmark.h>

#include "../tests/optimal/opburn_cases.hpp"  // the tables' spherical states, in degrees
#include "targetkit/optimal/multiburn.hpp"

namespace to = targetkit::optimal;

namespace {

constexpr double kMu = 3.98602e14;

to::MultiburnProblem shuttle(int example) {
  to::MultiburnProblem p;
  p.mu = kMu;
  p.initial_state = opburn_cases::spherical_deg(6470763.0, 13.2, 0.0, 7833.0, 0.2, 90.0);
  p.final_state = example == 1
                      ? opburn_cases::spherical_deg(6490941.0, 258.5, 0.0, 7818.0, -0.715, 90.0)
                      : opburn_cases::spherical_deg(6490941.0, 261.5, 0.0, 7833.0, -0.815, 90.0);
  p.thrust_N = 53378.0;
  p.isp_s = 313.2;
  p.mass_kg = 110239.0;
  p.burns = {{1.0, 95.0, to::BurnDirection::Posigrade, {}},
             {2413.0, 2460.0, to::BurnDirection::Retrograde, {}}};
  if (example == 2) p.nonnegative_arcs = {0};
  return p;
}

to::MultiburnProblem geo() {
  to::MultiburnProblem p;
  p.mu = kMu;
  p.initial_state = opburn_cases::spherical_deg(6655965.0, -90.0, 0.0, 7738.64, 0.0, 90.0);
  p.final_state = opburn_cases::spherical_deg(42164047.0, 180.0, 0.0, 3074.67, 0.0, 61.0);
  p.thrust_N = 133447.0;
  p.isp_s = 420.0;
  p.mass_kg = 45360.0;
  p.burns = {{900.0, 1050.0, to::BurnDirection::Posigrade, {}},
             {20320.0, 20600.0, to::BurnDirection::Posigrade, {}}};
  targetkit::Vec6 lam;
  lam << 0.699, 0.185, -0.0007, 0.173, 0.651, -0.168;  // Table V omega solution
  p.initial_costate = lam;
  p.initial_switch_times_s = {956, 1591, 20252, 20522, 20522};
  return p;
}

// Table IV/V from the planner's estimates alone (two-burn t2 = 1650 s, see
// scenarios/geo-transfer.yaml), 2 or 3 burns, at `thrust_N` (continuation from 133 447 N when
// lower).
to::MultiburnProblem geo_estimate(int burns, double thrust_N = 133447.0) {
  to::MultiburnProblem p = geo();
  p.initial_costate.reset();
  p.initial_switch_times_s.clear();
  if (burns == 2) {
    p.burns = {{900.0, 1650.0, to::BurnDirection::Posigrade, {}},
               {20320.0, 20600.0, to::BurnDirection::Posigrade, {}}};
  } else {
    p.burns = {{1180.0, 1520.0, to::BurnDirection::Posigrade, {}},
               {10660.0, 10950.0, to::BurnDirection::Posigrade, {}},
               {29600.0, 29800.0, to::BurnDirection::Posigrade, {}}};
  }
  if (thrust_N != p.thrust_N) {
    p.thrust_continuation = to::ThrustContinuation{p.thrust_N, 0.85};
    p.thrust_N = thrust_N;
  }
  return p;
}

// Problem that runs `stage` alone from the converged solution of the stage before it.
to::MultiburnProblem stage_alone(to::MultiburnProblem p, to::Stage stage) {
  if (stage == to::Stage::CostateEstimate) {
    p.stages = {stage};
    return p;
  }
  to::MultiburnProblem before = p;
  before.stages = stage == to::Stage::Omega ? std::vector<to::Stage>{to::Stage::CostateEstimate}
                                            : std::vector<to::Stage>{to::Stage::Omega};
  if (p.initial_costate) before.stages = {to::Stage::Omega};
  to::MultiburnOptions o;
  o.max_iterations = 1000;
  const auto r = to::solve_multiburn(before, o);
  if (stage == to::Stage::InverseSquare || !p.initial_costate) {
    p.initial_costate = r.stages.back().costate;
    p.initial_switch_times_s.assign(r.switch_times_s.begin() + 1, r.switch_times_s.end());
    if (r.stages.back().stage == to::Stage::CostateEstimate) {
      // The estimate is shown with |P(t1)| = 1; solve_multiburn normalizes any start.
    }
  }
  p.stages = {stage};
  return p;
}

void run(benchmark::State& state, const to::MultiburnProblem& p, int omega_segments = 1) {
  to::MultiburnOptions o;
  o.max_iterations = 1000;
  o.omega_segments = omega_segments;
  int iterations = 0;
  for (auto _ : state) {
    const auto r = to::solve_multiburn(p, o);
    iterations = r.solve.iterations;
    benchmark::DoNotOptimize(r.total_dv_mps);
  }
  state.counters["solver_iterations"] = iterations;
}

void BM_ShuttleAoa_CostateEstimate(benchmark::State& s) {
  static const auto kProblem = stage_alone(shuttle(1), to::Stage::CostateEstimate);
  run(s, kProblem);
}
void BM_ShuttleAoa_Omega(benchmark::State& s) {
  static const auto kProblem = stage_alone(shuttle(1), to::Stage::Omega);
  run(s, kProblem);
}
void BM_ShuttleAoa_InverseSquare(benchmark::State& s) {
  static const auto kProblem = stage_alone(shuttle(1), to::Stage::InverseSquare);
  run(s, kProblem);
}
void BM_ShuttleAoaConstrained_Omega(benchmark::State& s) {
  static const auto kProblem = stage_alone(shuttle(2), to::Stage::Omega);
  run(s, kProblem);
}
void BM_ShuttleAoaConstrained_InverseSquare(benchmark::State& s) {
  static const auto kProblem = stage_alone(shuttle(2), to::Stage::InverseSquare);
  run(s, kProblem);
}
void BM_GeoTransfer2_Omega(benchmark::State& s) {
  static const auto kProblem = [] {
    auto q = geo();
    q.stages = {to::Stage::Omega};
    return q;
  }();
  run(s, kProblem);
}
void BM_GeoTransfer2_InverseSquare(benchmark::State& s) {
  static const auto kProblem = stage_alone(geo(), to::Stage::InverseSquare);
  run(s, kProblem);
}
// Costate estimate + omega program (the estimate takes ~0.1 ms; a failed first try is restarted
// with a zero final coast inside the chain, so the stage is not run alone here).
void BM_GeoTransfer2Estimate_EstimateAndOmega(benchmark::State& s) {
  static const auto kProblem = [] {
    auto q = geo_estimate(2);
    q.stages = {to::Stage::CostateEstimate, to::Stage::Omega};
    return q;
  }();
  run(s, kProblem);
}
void BM_GeoTransfer2Estimate_FullChain(benchmark::State& s) {
  static const auto kProblem = geo_estimate(2);
  run(s, kProblem);
}
void BM_GeoTransfer3Estimate_EstimateAndOmega(benchmark::State& s) {
  static const auto kProblem = [] {
    auto q = geo_estimate(3);
    q.stages = {to::Stage::CostateEstimate, to::Stage::Omega};
    return q;
  }();
  run(s, kProblem);
}
void BM_GeoTransfer3Estimate_InverseSquare(benchmark::State& s) {
  static const auto kProblem = stage_alone(geo_estimate(3), to::Stage::InverseSquare);
  run(s, kProblem);
}
void BM_GeoTransfer3_ContinuationToTW01(benchmark::State& s) {
  static const auto kProblem = geo_estimate(3, 44482.0);
  run(s, kProblem);
}
// T/W 0.1, three burns, Table V's estimates stretched by 3 about their midpoints: the chain with
// 16-segment omega burns (scenarios/geo-transfer-low-thrust-segmented.yaml).
void BM_GeoTransfer3TW01_SegmentedOmegaChain(benchmark::State& s) {
  static const auto kProblem = [] {
    auto q = geo_estimate(3);
    q.thrust_N = 44482.0;
    for (auto& b : q.burns) {
      const double mid = 0.5 * (b.ignition_s + b.cutoff_s);
      const double half = 1.5 * (b.cutoff_s - b.ignition_s);
      b.ignition_s = mid - half;
      b.cutoff_s = mid + half;
    }
    return q;
  }();
  run(s, kProblem, 16);
}
void BM_ShuttleAoa_FullChain(benchmark::State& s) {
  static const auto kProblem = shuttle(1);
  run(s, kProblem);
}

}  // namespace

BENCHMARK(BM_ShuttleAoa_CostateEstimate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuttleAoa_Omega)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuttleAoa_InverseSquare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuttleAoaConstrained_Omega)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuttleAoaConstrained_InverseSquare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer2_Omega)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer2_InverseSquare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer2Estimate_EstimateAndOmega)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer2Estimate_FullChain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer3Estimate_EstimateAndOmega)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer3Estimate_InverseSquare)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer3_ContinuationToTW01)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_GeoTransfer3TW01_SegmentedOmegaChain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ShuttleAoa_FullChain)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
