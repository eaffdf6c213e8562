// Kernels of the core and ephemeris modules: ephemeris state calls, ICRF -> ITRF, entry form.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "targetkit/core/elements.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/chebyshev_ephemeris.hpp"
#include "targetkit/ephemeris/spk.hpp"
#include "targetkit/ephemeris/spk_writer.hpp"

using namespace targetkit;

namespace {

const Epoch kEpoch = parse_epoch("2024-04-04T15:30:00 TDT");

Vec6 leo_state() {
  Vec6 x;
  x << 5102508.9592, 6123011.4033, 6378136.9247, -4743.220156, 790.536498, 5533.755728;
  return x;
}

void BM_EphemerisMoonWrtEarth(benchmark::State& state) {
  const AnalyticEphemeris eph;
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eph.state(Body::Moon, Body::Earth, kEpoch + dt));
    dt += 1.0;
  }
}
BENCHMARK(BM_EphemerisMoonWrtEarth);

void BM_EphemerisSunWrtMoon(benchmark::State& state) {
  const AnalyticEphemeris eph;
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eph.state(Body::Sun, Body::Moon, kEpoch + dt));
    dt += 1.0;
  }
}
BENCHMARK(BM_EphemerisSunWrtMoon);

void BM_ChebyshevSunWrtMoon(benchmark::State& state) {
  const AnalyticEphemeris source;
  const ChebyshevEphemeris eph(source, kEpoch, kEpoch + 10.0 * 86400.0);
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eph.state(Body::Sun, Body::Moon, kEpoch + dt));
    dt += 1.0;
    if (dt > 8.0 * 86400.0) dt = 0.0;
  }
}
BENCHMARK(BM_ChebyshevSunWrtMoon);

// The same calls through a JPL SPK kernel (type 2, DE layout: Moon and Earth relative to the
// Earth-Moon barycentre, which is relative to the Sun), fitted to the analytic ephemeris over
// 10 days: Moon wrt Earth chains two segments, Sun wrt Moon three.
const SpkEphemeris& spk_kernel() {
  static const SpkEphemeris kKernel = [] {
    const std::string path =
        (std::filesystem::temp_directory_path() / "targetkit_bench_core.bsp").string();
    write_spk_from_ephemeris(path, AnalyticEphemeris(), kEpoch.tdb_seconds(),
                             kEpoch.tdb_seconds() + 10.0 * 86400.0);
    SpkEphemeris e(path);
    std::filesystem::remove(path);
    return e;
  }();
  return kKernel;
}

void BM_SpkMoonWrtEarth(benchmark::State& state) {
  const SpkEphemeris& eph = spk_kernel();
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eph.state(Body::Moon, Body::Earth, kEpoch + dt));
    dt += 1.0;
    if (dt > 8.0 * 86400.0) dt = 0.0;
  }
}
BENCHMARK(BM_SpkMoonWrtEarth);

void BM_SpkSunWrtMoon(benchmark::State& state) {
  const SpkEphemeris& eph = spk_kernel();
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(eph.state(Body::Sun, Body::Moon, kEpoch + dt));
    dt += 1.0;
    if (dt > 8.0 * 86400.0) dt = 0.0;
  }
}
BENCHMARK(BM_SpkSunWrtMoon);

// Full ICRF -> ITRF state transform at a new epoch each call (IAU 2006/2000A nutation series).
void BM_IcrfToItrf(benchmark::State& state) {
  const Vec6 x = leo_state();
  double dt = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(icrf_to_itrf(x, kEpoch + dt));
    dt += 1.0;
  }
}
BENCHMARK(BM_IcrfToItrf);

// The same with the EarthRotation reused (many vectors at one epoch).
void BM_IcrfToItrfPrecomputed(benchmark::State& state) {
  const EarthRotation rot = earth_rotation(kEpoch);
  Vec6 x = leo_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(icrf_to_itrf(x, rot));
    x(0) += 1e-3;
  }
}
BENCHMARK(BM_IcrfToItrfPrecomputed);

void BM_IcrfToEntryJacobianPrecomputed(benchmark::State& state) {
  const EarthRotation rot = earth_rotation(kEpoch);
  Vec6 x = leo_state();
  for (auto _ : state) {
    benchmark::DoNotOptimize(icrf_to_entry_jacobian(x, rot, EntryVelocity::EarthRelative));
    x(0) += 1e-3;
  }
}
BENCHMARK(BM_IcrfToEntryJacobianPrecomputed);

void BM_ParseEpoch(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(parse_epoch("2024-04-04T15:30:00.125 UTC"));
}
BENCHMARK(BM_ParseEpoch);

}  // namespace

BENCHMARK_MAIN();
