// DOP853 integrator: coefficients (order conditions), convergence of the step and of the dense
// output, exact end time, direction, step limits, counters and option validation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/linear_gravity.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/propagation/dop853_coefficients.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace td = targetkit::dynamics;
namespace tp = targetkit::propagation;
namespace tc = targetkit::constants;
using targetkit::Vec6;

namespace {

// Butcher tableau of DOP853 rebuilt from the named coefficients (stages 1..12, index 0..11).
struct Tableau {
  std::array<std::array<double, 12>, 12> a{};
  std::array<double, 12> b{}, c{}, b5{}, b3{};
};
Tableau tableau() {
  using namespace tp::dop853;
  Tableau t;
  t.c = {0.0, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, 1.0};
  auto& a = t.a;
  a[1][0] = a21;
  a[2][0] = a31;
  a[2][1] = a32;
  a[3][0] = a41;
  a[3][2] = a43;
  a[4][0] = a51;
  a[4][2] = a53;
  a[4][3] = a54;
  a[5][0] = a61;
  a[5][3] = a64;
  a[5][4] = a65;
  a[6][0] = a71;
  a[6][3] = a74;
  a[6][4] = a75;
  a[6][5] = a76;
  a[7][0] = a81;
  a[7][3] = a84;
  a[7][4] = a85;
  a[7][5] = a86;
  a[7][6] = a87;
  a[8][0] = a91;
  a[8][3] = a94;
  a[8][4] = a95;
  a[8][5] = a96;
  a[8][6] = a97;
  a[8][7] = a98;
  a[9][0] = a101;
  a[9][3] = a104;
  a[9][4] = a105;
  a[9][5] = a106;
  a[9][6] = a107;
  a[9][7] = a108;
  a[9][8] = a109;
  a[10][0] = a111;
  a[10][3] = a114;
  a[10][4] = a115;
  a[10][5] = a116;
  a[10][6] = a117;
  a[10][7] = a118;
  a[10][8] = a119;
  a[10][9] = a1110;
  a[11][0] = a121;
  a[11][3] = a124;
  a[11][4] = a125;
  a[11][5] = a126;
  a[11][6] = a127;
  a[11][7] = a128;
  a[11][8] = a129;
  a[11][9] = a1210;
  a[11][10] = a1211;
  t.b = {b1, 0, 0, 0, 0, b6, b7, b8, b9, b10, b11, b12};
  const std::array<double, 12> er = {er1, 0, 0, 0, 0, er6, er7, er8, er9, er10, er11, er12};
  for (int i = 0; i < 12; ++i) t.b5[i] = t.b[i] - er[i];
  t.b3[0] = bhh1;
  t.b3[8] = bhh2;
  t.b3[11] = bhh3;
  return t;
}

}  // namespace

// Order conditions (Hairer, Norsett & Wanner, Solving ODEs I, section II.2, Table 2.2): the
// quadrature conditions sum b_i c_i^(k-1) = 1/k up to k = 8 and a selection of tree conditions
// for the 8th-order weights, k <= 5 for the 5th-order and k <= 3 for the 3rd-order embedded
// weights, and the row sums c_i = sum_j a_ij.
TEST(Integrator, Dop853CoefficientsSatisfyOrderConditions) {
  const Tableau t = tableau();
  for (int i = 0; i < 12; ++i) {
    double s = 0.0;
    for (int j = 0; j < 12; ++j) s += t.a[i][j];
    EXPECT_NEAR(s, t.c[i], 1e-14) << "row " << i + 1;
  }
  for (int k = 1; k <= 8; ++k) {
    double s8 = 0.0, s5 = 0.0, s3 = 0.0;
    for (int i = 0; i < 12; ++i) {
      s8 += t.b[i] * std::pow(t.c[i], k - 1);
      s5 += t.b5[i] * std::pow(t.c[i], k - 1);
      s3 += t.b3[i] * std::pow(t.c[i], k - 1);
    }
    EXPECT_NEAR(s8, 1.0 / k, 1e-14) << "8th order, k = " << k;
    if (k <= 5) EXPECT_NEAR(s5, 1.0 / k, 1e-14) << "5th order, k = " << k;
    if (k <= 3) EXPECT_NEAR(s3, 1.0 / k, 1e-14) << "3rd order, k = " << k;
  }
  // Trees: sum b_i a_ij c_j^q = 1/((q+1)(q+2)), q = 1..6; sum b_i a_ij a_jk c_k = 1/24;
  // sum b_i c_i a_ij c_j = 1/8.
  for (int q = 1; q <= 6; ++q) {
    double s = 0.0;
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 12; ++j) s += t.b[i] * t.a[i][j] * std::pow(t.c[j], q);
    EXPECT_NEAR(s, 1.0 / ((q + 1) * (q + 2)), 1e-13) << "q = " << q;
  }
  double s24 = 0.0, s8 = 0.0;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) {
      s8 += t.b[i] * t.c[i] * t.a[i][j] * t.c[j];
      for (int k = 0; k < 12; ++k) s24 += t.b[i] * t.a[i][j] * t.a[j][k] * t.c[k];
    }
  EXPECT_NEAR(s24, 1.0 / 24.0, 1e-13);
  EXPECT_NEAR(s8, 1.0 / 8.0, 1e-13);
}

namespace {
// Harmonic oscillator (linear gravity G = -w^2 R, OPBURN eq 23) with its exact solution.
constexpr double kW = 1.3e-3;
Vec6 oscillator_x0() {
  Vec6 x0;
  x0 << 7.0e6, -1.0e6, 2.0e5, 100.0, 7000.0, -300.0;
  return x0;
}
Vec6 oscillator_exact(double t) {
  const Vec6 x0 = oscillator_x0();
  const double c = std::cos(kW * t), s = std::sin(kW * t);
  Vec6 x;
  x.head<3>() = x0.head<3>() * c + x0.tail<3>() / kW * s;
  x.tail<3>() = -x0.head<3>() * kW * s + x0.tail<3>() * c;
  return x;
}
}  // namespace

TEST(Integrator, MatchesHarmonicOscillatorAndEndsExactlyAtT1) {
  const td::LinearGravity m(kW);
  for (double t1 : {5000.0, -5000.0, 1.0e-3}) {
    const auto r = tp::propagate(m, 0.0, oscillator_x0(), t1);
    EXPECT_LT((r.x - oscillator_exact(t1)).head<3>().norm(), 1e-10 * 7.1e6) << "t1 = " << t1;
  }
  // The last accepted step ends exactly at t1.
  using Sys = tp::StateSystem<td::LinearGravity>;
  tp::Dop853<Sys> integ(Sys{&m}, tp::IntegratorOptions{});
  Vec6 y = oscillator_x0();
  double last = 0.0;
  const double t1 = 1234.5678901;
  const double tend = integ.integrate(0.1, y, t1, [&](const auto& s) {
    last = s.t_current();
    return true;
  });
  EXPECT_EQ(tend, t1);
  EXPECT_EQ(last, t1);
}

// Step errors of an 8th-order method fall as h^9 and the global error as h^8: halving a fixed
// step must cut the error by about 2^8 = 256 (asserted > 128).
TEST(Integrator, FixedStepConvergesAtEighthOrder) {
  const td::LinearGravity m(kW);
  auto error_with_step = [&](double h) {
    tp::IntegratorOptions o;
    o.rel_tol = 1.0;  // accept every step
    o.abs_tol = 1.0;
    o.initial_step = h;
    o.max_step = h;
    const auto r = tp::propagate(m, 0.0, oscillator_x0(), 4000.0, o, false);
    return (r.x - oscillator_exact(4000.0)).head<3>().norm();
  };
  const double e1 = error_with_step(400.0), e2 = error_with_step(200.0);
  EXPECT_GT(e1 / e2, 128.0) << e1 << " " << e2;
}

// The continuous extension is of order 7: inside one step the interpolation error falls by
// about 2^8 when the step is halved; at the step ends it reproduces the step's end points.
TEST(Integrator, DenseOutputIsSeventhOrderAndMatchesStepEnds) {
  const td::LinearGravity m(kW);
  using Sys = tp::StateSystem<td::LinearGravity>;
  auto interp_error = [&](double h) {
    tp::IntegratorOptions o;
    o.rel_tol = 1.0;
    o.abs_tol = 1.0;
    o.initial_step = h;
    o.max_step = h;
    tp::Dop853<Sys> integ(Sys{&m}, o);
    Vec6 y = oscillator_x0();
    double worst = 0.0;
    integ.integrate(0.0, y, h, [&](const auto& s) {
      const auto& d = s.dense();
      EXPECT_EQ(d(s.t_previous()), s.y_previous());
      EXPECT_LT((d(s.t_current()) - s.y_current()).norm(), 1e-9);
      for (double f : {0.13, 0.37, 0.5, 0.81}) {
        const double t = s.t_previous() + f * h;
        // Compare with the exact flow from the step's own start (interpolation error only).
        const Vec6 exact_from_start = [&] {
          const double c = std::cos(kW * (t - s.t_previous())),
                       sn = std::sin(kW * (t - s.t_previous()));
          Vec6 x;
          const Vec6& y0 = s.y_previous();
          x.head<3>() = y0.head<3>() * c + y0.tail<3>() / kW * sn;
          x.tail<3>() = -y0.head<3>() * kW * sn + y0.tail<3>() * c;
          return x;
        }();
        const Vec6 yi = d(t);
        worst = std::max(worst, (yi - exact_from_start).head<3>().norm());
      }
      return true;
    });
    return worst;
  };
  const double e1 = interp_error(600.0), e2 = interp_error(300.0);
  EXPECT_GT(e1 / e2, 128.0) << e1 << " " << e2;
}

TEST(Integrator, CountersAndStepLimits) {
  const td::TwoBody m(tc::kGmEarth);
  Vec6 x0;
  x0 << 7000e3, 0.0, 0.0, 0.0, 7546.0, 1000.0;
  tp::IntegratorOptions o;
  o.max_step = 60.0;
  using Sys = tp::StateSystem<td::TwoBody>;
  tp::Dop853<Sys> integ(Sys{&m}, o);
  Vec6 y = x0;
  double largest = 0.0;
  long observed = 0;
  integ.integrate(0.0, y, 6000.0, [&](const auto& s) {
    largest = std::max(largest, std::abs(s.t_current() - s.t_previous()));
    ++observed;
    return true;
  });
  EXPECT_LE(largest, 60.0 + 1e-9);  // differences of times up to 6000 s carry ~1e-12 s rounding
  const auto& st = integ.stats();
  EXPECT_EQ(st.steps, observed);
  // One evaluation at t0, one in the starting-step estimate, 11 new stages per attempted step
  // and the first-same-as-last stage of each accepted step.
  EXPECT_EQ(st.evaluations, 2 + 11 * (st.steps + st.rejected) + st.steps);
  // The same propagation with STM takes its own (here: more) steps but reaches the same state.
  const auto with = tp::propagate(m, 0.0, x0, 6000.0, o, true);
  EXPECT_LT((with.x - y).head<3>().norm(), 1e-4);
}

TEST(Integrator, TooManyStepsThrowsNumericalError) {
  const td::TwoBody m(tc::kGmEarth);
  Vec6 x0;
  x0 << 7000e3, 0.0, 0.0, 0.0, 7546.0, 0.0;
  tp::IntegratorOptions o;
  o.max_steps = 5;
  try {
    tp::propagate(m, 0.0, x0, 86400.0, o);
    FAIL() << "expected NumericalError";
  } catch (const targetkit::NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("more than max_steps = 5 steps"), std::string::npos)
        << e.what();
  }
}

TEST(Integrator, ValidatesOptionsAndInputs) {
  const td::TwoBody m(tc::kGmEarth);
  Vec6 x0;
  x0 << 7000e3, 0.0, 0.0, 0.0, 7546.0, 0.0;
  auto message = [&](tp::IntegratorOptions o) {
    try {
      tp::propagate(m, 0.0, x0, 100.0, o);
    } catch (const targetkit::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  tp::IntegratorOptions o;
  o.rel_tol = -1.0;
  EXPECT_EQ(message(o), "IntegratorOptions.rel_tol must be finite and > 0, got -1");
  o = {};
  o.abs_tol = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(message(o), "IntegratorOptions.abs_tol must be finite and >= 0, got nan");
  o = {};
  o.max_steps = 0;
  EXPECT_EQ(message(o), "IntegratorOptions.max_steps must be >= 1, got 0");
  o = {};
  o.max_step = -2.0;
  EXPECT_EQ(message(o), "IntegratorOptions.max_step must be >= 0 (0: no limit), got -2");
  Vec6 bad = x0;
  bad[2] = std::numeric_limits<double>::infinity();
  try {
    tp::propagate(m, 0.0, bad, 100.0);
    FAIL();
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(), "propagate: initial state component 2 must be finite, got inf");
  }
  // A very short arc at a large epoch (TDB seconds since J2000 ~ 7.7e8) is one exact step.
  const double t_big = 7.7e8;
  const auto tiny = tp::propagate(m, t_big, x0, t_big + 1e-6, o = {});
  EXPECT_NEAR(tiny.x[1], x0[4] * ((t_big + 1e-6) - t_big), 1e-12);
  EXPECT_EQ(tiny.stats.steps, 1);
  // Zero-length propagation returns the initial state and the identity.
  const auto r = tp::propagate(m, 5.0, x0, 5.0);
  EXPECT_EQ(r.x, x0);
  EXPECT_EQ(r.stm, td::TwoBody::Jacobian::Identity());
  EXPECT_EQ(r.stats.steps, 0);
}

TEST(Integrator, NonFiniteDerivativeIsReported) {
  // A state at the centre of attraction has no derivative.
  const td::TwoBody m(tc::kGmEarth);
  const Vec6 x0 = Vec6::Zero();
  EXPECT_THROW(tp::propagate(m, 0.0, x0, 10.0), targetkit::NumericalError);
}
