#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/roots.hpp"

namespace targetkit {
namespace {

// cos x - x has its one root in [0, 1] at 0.7390851332151607 (the Dottie number).
constexpr double kDottie = 0.7390851332151607;

TEST(BracketedRoot, ShrinksTheBracketToTheWidthAroundTheRoot) {
  int calls = 0;
  auto f = [&calls](double x) {
    ++calls;
    return std::cos(x) - x;
  };
  const RootInterval r =
      bracketed_root(f, {.a = 0.0, .fa = f(0.0), .b = 1.0, .fb = f(1.0)}, 1e-12, 50);
  EXPECT_LE(r.hi - r.lo, 1e-12);
  EXPECT_LE(r.lo, kDottie + 1e-15);
  EXPECT_GE(r.hi, kDottie - 1e-15);
  EXPECT_EQ(r.evaluations, calls - 2);  // the two end values were given
  EXPECT_LT(r.evaluations, 20);
}

TEST(BracketedRoot, EitherSignOrderAndAZeroEnd) {
  auto f = [](double x) { return x - kDottie; };  // negative at a, positive at b
  const RootInterval up =
      bracketed_root(f, {.a = 0.0, .fa = f(0.0), .b = 2.0, .fb = f(2.0)}, 1e-10, 50);
  EXPECT_NEAR(0.5 * (up.lo + up.hi), kDottie, 1e-10);
  const RootInterval at_b =
      bracketed_root(f, {.a = 0.0, .fa = -1.0, .b = 3.0, .fb = 0.0}, 1e-10, 50);
  EXPECT_EQ(at_b.lo, 3.0);
  EXPECT_EQ(at_b.hi, 3.0);
  EXPECT_EQ(at_b.evaluations, 0);
}

TEST(BracketedRoot, ANonBracketIsReturnedUnevaluated) {
  int calls = 0;
  auto f = [&calls](double x) {
    ++calls;
    return x * x + 1.0;
  };
  const RootInterval r = bracketed_root(f, {.a = -1.0, .fa = 2.0, .b = 1.0, .fb = 2.0}, 1e-9, 50);
  EXPECT_EQ(r.lo, -1.0);
  EXPECT_EQ(r.hi, 1.0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(calls, 0);
}

TEST(BracketedRoot, StopsAtTheEvaluationLimit) {
  int calls = 0;
  auto f = [&calls](double x) {
    ++calls;
    return std::cos(x) - x;
  };
  const RootInterval r =
      bracketed_root(f, {.a = 0.0, .fa = 1.0, .b = 1.0, .fb = std::cos(1.0) - 1.0}, 1e-300, 3);
  EXPECT_LE(calls, 3);
  EXPECT_EQ(r.evaluations, calls);
  EXPECT_LT(r.lo, r.hi);
  EXPECT_LE(r.lo, kDottie);
  EXPECT_GE(r.hi, kDottie);
}

}  // namespace
}  // namespace targetkit
