// Propagation benchmarks (issue 3): one L1 Lyapunov period of CR3BP state + STM at 1e-12, one
// lunar-orbit revolution in the ephemeris model with STM, two-body orbits, and the comparison
// of the DOP853 stepper with Boost.Odeint's controlled Runge-Kutta-Fehlberg 7(8) on the same
// problem and tolerance (docs/dependencies.md, "Integrator"). Run: build/bench/bench_propagation
#include <benchmark/benchmark.h>

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/chebyshev_ephemeris.hpp"
#include "targetkit/propagation/propagator.hpp"

using namespace targetkit;
namespace td = targetkit::dynamics;
namespace tp = targetkit::propagation;
namespace odeint = boost::numeric::odeint;

namespace {

// JPL Three-Body Periodic Orbits catalog, sys=earth-moon&family=lyapunov&libr=1, member
// x0 = 0.8116690587446858 (see tests/propagation/test_stm.cpp).
Vec6 l1_x0() {
  Vec6 x;
  x << 0.8116690587446858, 0.0, 0.0, 0.0, 0.2546441964253769, 0.0;
  return x;
}
constexpr double kL1Period = 2.942459730873401;

tp::IntegratorOptions tol(double t) {
  tp::IntegratorOptions o;
  o.rel_tol = t;
  o.abs_tol = t;
  return o;
}

void report(benchmark::State& state, const tp::IntegrationStats& st, double closure) {
  state.counters["steps"] = static_cast<double>(st.steps);
  state.counters["rejected"] = static_cast<double>(st.rejected);
  state.counters["evals"] = static_cast<double>(st.evaluations);
  state.counters["closure"] = closure;
}

const double kT0 = parse_epoch("2024-04-04T15:30:00 TDB").tdb_seconds();

}  // namespace

static void BM_Cr3bpL1LyapunovPeriod_StateStm_1e12(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  tp::PropagationResult<td::Cr3bp> r;
  for (auto _ : state) {
    r = tp::propagate(m, 0.0, l1_x0(), kL1Period, tol(1e-12), true);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, (r.x - l1_x0()).norm());
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_StateStm_1e12)->Unit(benchmark::kMicrosecond);

static void BM_Cr3bpL1LyapunovPeriod_StateStmNoStmErrorControl_1e12(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  auto o = tol(1e-12);
  o.stm_error_control = false;
  tp::PropagationResult<td::Cr3bp> r;
  for (auto _ : state) {
    r = tp::propagate(m, 0.0, l1_x0(), kL1Period, o, true);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, (r.x - l1_x0()).norm());
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_StateStmNoStmErrorControl_1e12)->Unit(benchmark::kMicrosecond);

static void BM_Cr3bpL1LyapunovPeriod_State_1e12(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  tp::PropagationResult<td::Cr3bp> r;
  for (auto _ : state) {
    r = tp::propagate(m, 0.0, l1_x0(), kL1Period, tol(1e-12), false);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, (r.x - l1_x0()).norm());
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_State_1e12)->Unit(benchmark::kMicrosecond);

// Boost.Odeint, controlled runge_kutta_fehlberg78, same right-hand side, same abs/rel
// tolerance 1e-12 (odeint's own error norm: max over components).
static void BM_Cr3bpL1LyapunovPeriod_State_OdeintRkf78_1e12(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  using S = std::array<double, 6>;
  long evals = 0;
  auto rhs = [&](const S& x, S& dx, double t) {
    ++evals;
    const Vec6 f = m.derivative(t, Eigen::Map<const Vec6>(x.data()));
    Eigen::Map<Vec6>(dx.data()) = f;
  };
  S x{};
  long steps = 0;
  for (auto _ : state) {
    Eigen::Map<Vec6>(x.data()) = l1_x0();
    evals = 0;
    auto stepper = odeint::make_controlled(1e-12, 1e-12, odeint::runge_kutta_fehlberg78<S>());
    steps = static_cast<long>(odeint::integrate_adaptive(stepper, rhs, x, 0.0, kL1Period, 1e-3));
    benchmark::DoNotOptimize(x);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["evals"] = static_cast<double>(evals);
  state.counters["closure"] = (Eigen::Map<const Vec6>(x.data()) - l1_x0()).norm();
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_State_OdeintRkf78_1e12)->Unit(benchmark::kMicrosecond);

// The same comparison at tolerances where the two reach similar closure errors.
static void BM_Cr3bpL1LyapunovPeriod_State_Dop853_1e10(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  tp::PropagationResult<td::Cr3bp> r;
  for (auto _ : state) {
    r = tp::propagate(m, 0.0, l1_x0(), kL1Period, tol(1e-10), false);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, (r.x - l1_x0()).norm());
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_State_Dop853_1e10)->Unit(benchmark::kMicrosecond);

static void BM_Cr3bpL1LyapunovPeriod_State_OdeintRkf78_1e10(benchmark::State& state) {
  const td::Cr3bp m(td::earth_moon());
  using S = std::array<double, 6>;
  long evals = 0;
  auto rhs = [&](const S& x, S& dx, double t) {
    ++evals;
    Eigen::Map<Vec6>(dx.data()) = m.derivative(t, Eigen::Map<const Vec6>(x.data()));
  };
  S x{};
  long steps = 0;
  for (auto _ : state) {
    Eigen::Map<Vec6>(x.data()) = l1_x0();
    evals = 0;
    auto stepper = odeint::make_controlled(1e-10, 1e-10, odeint::runge_kutta_fehlberg78<S>());
    steps = static_cast<long>(odeint::integrate_adaptive(stepper, rhs, x, 0.0, kL1Period, 1e-3));
    benchmark::DoNotOptimize(x);
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["evals"] = static_cast<double>(evals);
  state.counters["closure"] = (Eigen::Map<const Vec6>(x.data()) - l1_x0()).norm();
}
BENCHMARK(BM_Cr3bpL1LyapunovPeriod_State_OdeintRkf78_1e10)->Unit(benchmark::kMicrosecond);

// One revolution of a 100 km circular low lunar orbit, Moon-centred ephemeris model with the
// Earth and the Sun as third bodies (AnalyticEphemeris: ERFA Moon98 + Epv00), state + STM.
static void lunar_revolution(benchmark::State& state, const Ephemeris& eph) {
  td::EphemerisModelOptions o;
  o.central = Body::Moon;
  o.third_bodies = {Body::Earth, Body::Sun};
  const td::EphemerisModel m(&eph, o);
  const double r0 = constants::kMoonMeanRadius + 100e3;
  const double v0 = std::sqrt(constants::kGmMoon / r0);
  const double period = 2.0 * constants::kPi * std::sqrt(r0 * r0 * r0 / constants::kGmMoon);
  Vec6 x0;
  x0 << r0, 0.0, 0.0, 0.0, v0 * std::cos(1.5), v0 * std::sin(1.5);
  tp::PropagationResult<td::EphemerisModel> r;
  for (auto _ : state) {
    r = tp::propagate(m, kT0, x0, kT0 + period, tol(1e-12), true);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, (r.x.head<3>() - x0.head<3>()).norm());
}
static void BM_LunarOrbitRevolution_EphemerisStm_Analytic_1e12(benchmark::State& state) {
  static const AnalyticEphemeris kEphemeris;
  lunar_revolution(state, kEphemeris);
}
BENCHMARK(BM_LunarOrbitRevolution_EphemerisStm_Analytic_1e12)->Unit(benchmark::kMicrosecond);
static void BM_LunarOrbitRevolution_EphemerisStm_Chebyshev_1e12(benchmark::State& state) {
  static const AnalyticEphemeris kSource;
  static const ChebyshevEphemeris kEphemeris(kSource, Epoch::from_tdb_seconds(kT0 - 86400.0),
                                             Epoch::from_tdb_seconds(kT0 + 10.0 * 86400.0));
  lunar_revolution(state, kEphemeris);
}
BENCHMARK(BM_LunarOrbitRevolution_EphemerisStm_Chebyshev_1e12)->Unit(benchmark::kMicrosecond);

// One revolution of a LEO ellipse, two-body + J2, with and without the STM.
static void BM_TwoBodyJ2Revolution(benchmark::State& state) {
  const td::TwoBody m(constants::kGmEarth, constants::kEarthJ2, constants::kEarthEquatorialRadius);
  Vec6 x0;
  x0 << 7000e3, 0.0, 0.0, 0.0, 7800.0, 1200.0;
  const bool stm = state.range(0) != 0;
  tp::PropagationResult<td::TwoBody> r;
  for (auto _ : state) {
    r = tp::propagate(m, 0.0, x0, 6000.0, tol(1e-12), stm);
    benchmark::DoNotOptimize(r);
  }
  report(state, r.stats, 0.0);
}
BENCHMARK(BM_TwoBodyJ2Revolution)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
