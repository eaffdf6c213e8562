// The L1-to-L2 low-thrust transfer (York & Howell, Table 1) with the TLT-LT: the guess
// generator (orbits, manifold cuts, thrust bridge), each rotating-frame re-targeting, and the
// whole chain, with iterations and the time per global iteration.
// `bench_low_thrust --robustness=100` instead perturbs the rotating-frame guess (interior patch
// points by up to 1,000 km in position and 10 m/s in velocity, nondimensionalized), solves it
// with both weightings, polishes each answer (polish_l1_l2_answer) and prints the converged
// share, the share of polished answers whose continuous re-flight closes, and every failure.
// Run on one core: taskset -c 0 ./bench_low_thrust
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

void BM_L1L2Guess(benchmark::State& state) {
  for (auto _ : state) {
    const auto pb = build_l1_l2_transfer(LowThrustTransferOptions{});
    benchmark::DoNotOptimize(pb);
  }
}
BENCHMARK(BM_L1L2Guess)->Unit(benchmark::kMillisecond);

// The chain, with (the default) or without the polish of the rotating stages.
void chain(benchmark::State& state, bool polish) {
  int iterations = 0, polish_iterations = 0;
  double propellant = 0.0;
  LowThrustTransferOptions o;
  o.polish.enabled = polish;
  for (auto _ : state) {
    const auto pb = build_l1_l2_transfer(o);
    const auto stages = solve_l1_l2_transfer(pb);
    iterations = polish_iterations = 0;
    for (const auto& st : stages) {
      iterations += st.solved.result.iterations;
      polish_iterations += st.polish.iterations;
    }
    propellant = stages.back().propellant_kg;
    benchmark::DoNotOptimize(stages);
  }
  state.counters["iterations_all_stages"] = iterations;
  state.counters["polish_iterations"] = polish_iterations;
  state.counters["propellant_kg"] = propellant;
}
void BM_L1L2Chain(benchmark::State& s) { chain(s, true); }
void BM_L1L2ChainWithoutPolish(benchmark::State& s) { chain(s, false); }
BENCHMARK(BM_L1L2Chain)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_L1L2ChainWithoutPolish)->Unit(benchmark::kMillisecond);

// One rotating-frame re-targeting (stage 1: minimum norm, 2: LLE) from the continuous guess.
void retarget(benchmark::State& state, bool lle) {
  const auto pb = build_l1_l2_transfer(LowThrustTransferOptions{});
  const auto stages = solve_l1_l2_transfer(pb);
  const auto& st = stages.at(lle ? 2 : 1);
  const TwoLevelTargeter tlt = make_l1_l2_targeter(pb, st.weighting, st.guess);
  int iterations = 0;
  for (auto _ : state) {
    const auto r = tlt.solve(st.guess);
    iterations = r.result.iterations;
    benchmark::DoNotOptimize(r);
  }
  state.counters["iterations"] = iterations;
  // CPU seconds per global (Level II) iteration, Level I re-convergence included.
  state.counters["s_per_global_iteration"] = benchmark::Counter(
      iterations, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}
void BM_L1L2RetargetMinimumNorm(benchmark::State& s) { retarget(s, false); }
void BM_L1L2RetargetLle(benchmark::State& s) { retarget(s, true); }
BENCHMARK(BM_L1L2RetargetMinimumNorm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_L1L2RetargetLle)->Unit(benchmark::kMillisecond);

int robustness(int n) {
  const auto pb = build_l1_l2_transfer(LowThrustTransferOptions{});
  const auto stages = solve_l1_l2_transfer(pb);
  const auto& base = stages.at(1).guess;  // the rotating-frame guess
  const double dr = 1000e3 / pb.options.system.length_m;
  const double dv = 10.0 / pb.options.system.velocity_mps();
  int ok[2] = {0, 0}, closes[2] = {0, 0};
  for (int seed = 1; seed <= n; ++seed) {
    std::mt19937_64 rng(static_cast<unsigned>(seed));
    std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
    auto unit = [&] {
      Vec3 d;
      do {
        d = Vec3(u(rng), u(rng), 0.0);  // planar transfer: in-plane perturbations
      } while (d.norm() < 1e-3 || d.norm() > 1.0);
      return Vec3(d / d.norm());
    };
    auto pts = base;
    for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
      pts[i].r += dr * u01(rng) * unit();
      pts[i].v_plus += dv * u01(rng) * unit();
    }
    std::string line;
    for (int w = 0; w < 2; ++w) {
      const TwoLevelTargeter tlt = make_l1_l2_targeter(
          pb, w == 0 ? Level2Weighting::MinimumNorm : Level2Weighting::LocalLyapunov, pts);
      std::string what;
      bool good = false;
      try {
        const auto r = tlt.solve(pts);
        good = r.result.status == SolveStatus::Converged;
        what = std::to_string(r.result.iterations) + " it" + (good ? "" : ": " + r.result.message);
        if (good) {
          // The polish of the answer until its continuous re-flight closes (1e-8, 1e-6).
          const PolishResult pl = polish_l1_l2_answer(pb, tlt.options().weighting, r.points);
          closes[w] += pl.closes ? 1 : 0;
          char buf[96];
          std::snprintf(buf, sizeof buf, ", polish %d it, re-flight %.2e%s", pl.iterations,
                        pl.reflight.max_position_gap, pl.closes ? "" : " NOT closed");
          what += buf;
        }
      } catch (const Error& e) {
        what = e.what();
      }
      ok[w] += good ? 1 : 0;
      line +=
          std::string(w == 0 ? " minimum-norm " : " | LLE ") + (good ? "ok " : "FAILED ") + what;
    }
    std::printf("seed %3d%s\n", seed, line.c_str());
  }
  std::printf("converged: minimum norm %d of %d (%.0f%%), LLE %d of %d (%.0f%%)\n", ok[0], n,
              100.0 * ok[0] / n, ok[1], n, 100.0 * ok[1] / n);
  std::printf(
      "polished answers that re-fly within 1e-8 / 1e-6: minimum norm %d of %d, LLE %d of %d\n",
      closes[0], ok[0], closes[1], ok[1]);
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
