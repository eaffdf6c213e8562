// Nanoseconds per derivative evaluation, with and without the Jacobian, for every dynamics
// model (issue 3, "Exposure and measurement"). Run: build/bench/bench_dynamics
#include <benchmark/benchmark.h>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"
#include "targetkit/dynamics/linear_gravity.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/dynamics/uniform_gravity.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/chebyshev_ephemeris.hpp"

using namespace targetkit;
namespace td = targetkit::dynamics;

namespace {

Vec6 leo() {
  Vec6 x;
  x << 6778e3, 1200e3, -800e3, -1100.0, 7400.0, 2100.0;
  return x;
}
Vec6 llo() {
  Vec6 x;
  x << 1837.4e3, 0.0, 0.0, 0.0, 1633.0, 0.0;
  return x;
}
Vec6 l1() {
  Vec6 x;
  x << 0.8116690587446858, 0.0, 0.0, 0.0, 0.2546441964253769, 0.0;
  return x;
}
const double kT0 = parse_epoch("2024-04-04T15:30:00 TDB").tdb_seconds();

template <class Model>
void run_derivative(benchmark::State& state, const Model& m, const typename Model::State& x0,
                    double t0, double dt) {
  typename Model::State x = x0;
  double t = t0;
  for (auto _ : state) {
    auto f = m.derivative(t, x);
    benchmark::DoNotOptimize(f);
    x[0] += 1e-9 * x0[0];  // keep the compiler from hoisting the evaluation
    t += dt;
  }
}
template <class Model>
void run_jacobian(benchmark::State& state, const Model& m, const typename Model::State& x0,
                  double t0, double dt) {
  typename Model::State x = x0, f;
  typename Model::Jacobian a;
  double t = t0;
  for (auto _ : state) {
    m.derivative_and_jacobian(t, x, f, a);
    benchmark::DoNotOptimize(f);
    benchmark::DoNotOptimize(a);
    x[0] += 1e-9 * x0[0];
    t += dt;
  }
}

const td::TwoBody& two_body() {
  static const td::TwoBody kModel(constants::kGmEarth);
  return kModel;
}
const td::TwoBody& two_body_j2() {
  static const td::TwoBody kModel(constants::kGmEarth, constants::kEarthJ2,
                                  constants::kEarthEquatorialRadius);
  return kModel;
}
const td::Cr3bp& cr3bp() {
  static const td::Cr3bp kModel(td::earth_moon());
  return kModel;
}
const AnalyticEphemeris& analytic() {
  static const AnalyticEphemeris kEphemeris;
  return kEphemeris;
}
const ChebyshevEphemeris& chebyshev() {
  static const ChebyshevEphemeris kEphemeris(analytic(), Epoch::from_tdb_seconds(kT0 - 86400.0),
                                             Epoch::from_tdb_seconds(kT0 + 40.0 * 86400.0));
  return kEphemeris;
}
td::EphemerisModel moon_model(const Ephemeris* e) {
  td::EphemerisModelOptions o;
  o.central = Body::Moon;
  o.third_bodies = {Body::Earth, Body::Sun};
  return {e, o};
}

}  // namespace

static void BM_TwoBody(benchmark::State& s) { run_derivative(s, two_body(), leo(), 0.0, 1.0); }
static void BM_TwoBody_Jacobian(benchmark::State& s) {
  run_jacobian(s, two_body(), leo(), 0.0, 1.0);
}
static void BM_TwoBodyJ2(benchmark::State& s) { run_derivative(s, two_body_j2(), leo(), 0.0, 1.0); }
static void BM_TwoBodyJ2_Jacobian(benchmark::State& s) {
  run_jacobian(s, two_body_j2(), leo(), 0.0, 1.0);
}
static void BM_Cr3bp(benchmark::State& s) { run_derivative(s, cr3bp(), l1(), 0.0, 1e-6); }
static void BM_Cr3bp_Jacobian(benchmark::State& s) { run_jacobian(s, cr3bp(), l1(), 0.0, 1e-6); }
static void BM_UniformGravity_Jacobian(benchmark::State& s) {
  static const td::UniformGravity kModel(1.62);
  run_jacobian(s, kModel, llo(), 0.0, 1.0);
}
static void BM_LinearGravity_Jacobian(benchmark::State& s) {
  static const td::LinearGravity kModel =
      td::LinearGravity::from_radius(constants::kGmEarth, leo().head<3>());
  run_jacobian(s, kModel, leo(), 0.0, 1.0);
}
static void BM_EphemerisMoonAnalytic(benchmark::State& s) {
  const auto m = moon_model(&analytic());
  run_derivative(s, m, llo(), kT0, 1.0);
}
static void BM_EphemerisMoonAnalytic_Jacobian(benchmark::State& s) {
  const auto m = moon_model(&analytic());
  run_jacobian(s, m, llo(), kT0, 1.0);
}
static void BM_EphemerisMoonChebyshev(benchmark::State& s) {
  const auto m = moon_model(&chebyshev());
  run_derivative(s, m, llo(), kT0, 1.0);
}
static void BM_EphemerisMoonChebyshev_Jacobian(benchmark::State& s) {
  const auto m = moon_model(&chebyshev());
  run_jacobian(s, m, llo(), kT0, 1.0);
}
static void BM_ThrustVectorVnbTwoBodyJ2_Jacobian(benchmark::State& s) {
  td::ThrustAxesOptions ax;
  ax.axes = td::ThrustAxes::Vnb;
  const td::FiniteThrustVector<td::TwoBody> m(two_body_j2(),
                                              td::EngineParameters::from_si(33361.6621, 326.0), ax);
  td::FiniteThrustVector<td::TwoBody>::State x;
  x << leo(), 25000.0, 1.0, 0.0, 0.0;
  run_jacobian(s, m, x, 0.0, 1.0);
}
static void BM_ThrustVectorVnbTwoBodyJ2(benchmark::State& s) {
  td::ThrustAxesOptions ax;
  ax.axes = td::ThrustAxes::Vnb;
  const td::FiniteThrustVector<td::TwoBody> m(two_body_j2(),
                                              td::EngineParameters::from_si(33361.6621, 326.0), ax);
  td::FiniteThrustVector<td::TwoBody>::State x;
  x << leo(), 25000.0, 1.0, 0.0, 0.0;
  run_derivative(s, m, x, 0.0, 1.0);
}
static void BM_ThrustAnglesCr3bp_Jacobian(benchmark::State& s) {
  const td::FiniteThrustAngles<td::Cr3bp> m(
      cr3bp(), td::cr3bp_engine(td::earth_moon(), 0.2, 2000.0, 1000.0));
  td::FiniteThrustAngles<td::Cr3bp>::State x;
  x << l1(), 1.0, 1.4, 0.3, 0.1;
  run_jacobian(s, m, x, 0.0, 1e-6);
}
static void BM_ThrustAnglesCr3bp(benchmark::State& s) {
  const td::FiniteThrustAngles<td::Cr3bp> m(
      cr3bp(), td::cr3bp_engine(td::earth_moon(), 0.2, 2000.0, 1000.0));
  td::FiniteThrustAngles<td::Cr3bp>::State x;
  x << l1(), 1.0, 1.4, 0.3, 0.1;
  run_derivative(s, m, x, 0.0, 1e-6);
}

BENCHMARK(BM_TwoBody);
BENCHMARK(BM_TwoBody_Jacobian);
BENCHMARK(BM_TwoBodyJ2);
BENCHMARK(BM_TwoBodyJ2_Jacobian);
BENCHMARK(BM_Cr3bp);
BENCHMARK(BM_Cr3bp_Jacobian);
BENCHMARK(BM_UniformGravity_Jacobian);
BENCHMARK(BM_LinearGravity_Jacobian);
BENCHMARK(BM_EphemerisMoonAnalytic);
BENCHMARK(BM_EphemerisMoonAnalytic_Jacobian);
BENCHMARK(BM_EphemerisMoonChebyshev);
BENCHMARK(BM_EphemerisMoonChebyshev_Jacobian);
BENCHMARK(BM_ThrustVectorVnbTwoBodyJ2);
BENCHMARK(BM_ThrustVectorVnbTwoBodyJ2_Jacobian);
BENCHMARK(BM_ThrustAnglesCr3bp);
BENCHMARK(BM_ThrustAnglesCr3bp_Jacobian);

BENCHMARK_MAIN();
