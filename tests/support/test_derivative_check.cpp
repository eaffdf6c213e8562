// The shared derivative checker, proven on a deliberately wrong Jacobian (DESIGN.md: "one shared
// derivative checker, which is itself tested on a deliberately wrong Jacobian").
#include <gtest/gtest.h>

#include <cmath>

#include "derivative_check.hpp"
#include "targetkit/core/error.hpp"

namespace tp = targetkit::test_support;

namespace {
// f(x) = [x0^2 x1, sin(x1) + x2, exp(x0) x2]; its Jacobian by hand.
Eigen::VectorXd f(const Eigen::VectorXd& x) {
  Eigen::VectorXd y(3);
  y << x[0] * x[0] * x[1], std::sin(x[1]) + x[2], std::exp(x[0]) * x[2];
  return y;
}
Eigen::MatrixXd jac(const Eigen::VectorXd& x) {
  Eigen::MatrixXd j(3, 3);
  j << 2 * x[0] * x[1], x[0] * x[0], 0.0,  //
      0.0, std::cos(x[1]), 1.0,            //
      std::exp(x[0]) * x[2], 0.0, std::exp(x[0]);
  return j;
}
}  // namespace

TEST(DerivativeCheck, AcceptsCorrectJacobian) {
  Eigen::VectorXd x(3);
  x << 0.7, -1.3, 2.1;
  const auto rep = targetkit::test_support::check_jacobian(f, x, jac(x));
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_LE(rep.max_error, 1.0);
  EXPECT_NE(rep.text.find("OK"), std::string::npos);
}

TEST(DerivativeCheck, RejectsWrongEntryAndNamesIt) {
  Eigen::VectorXd x(3);
  x << 0.7, -1.3, 2.1;
  Eigen::MatrixXd wrong = jac(x);
  wrong(2, 0) *= 1.001;  // a 0.1 % error in one entry
  const auto rep = targetkit::test_support::check_jacobian(f, x, wrong);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.worst_row, 2);
  EXPECT_EQ(rep.worst_col, 0);
  EXPECT_GT(rep.max_error, 1.0);
  EXPECT_NE(rep.text.find("entry (2, 0)"), std::string::npos) << rep.text;
  EXPECT_NE(rep.text.find("1 of 9 entries fail"), std::string::npos) << rep.text;
  // Only the wrong entry is reported.
  EXPECT_EQ(rep.text.find("entry (0,"), std::string::npos) << rep.text;
}

TEST(DerivativeCheck, RejectsSwappedColumns) {
  Eigen::VectorXd x(3);
  x << 0.7, -1.3, 2.1;
  Eigen::MatrixXd wrong = jac(x);
  wrong.col(0).swap(wrong.col(1));
  const auto rep = targetkit::test_support::check_jacobian(f, x, wrong);
  EXPECT_FALSE(rep.ok);
  EXPECT_TRUE(rep.worst_col == 0 || rep.worst_col == 1);
}

TEST(DerivativeCheck, SizeMismatchThrowsWithSizes) {
  Eigen::VectorXd x(3);
  x << 0.7, -1.3, 2.1;
  try {
    targetkit::test_support::check_jacobian(f, x, Eigen::MatrixXd::Zero(3, 2));
    FAIL() << "expected InputError";
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "check_jacobian: analytic Jacobian must be 3 x 3 (outputs x inputs), got 3 x 2");
  }
}

// The scaled form on a Jacobian with inputs and outputs of different units (a position in m next
// to a velocity in m/s): the correct matrix passes, a 1e-5 relative error in one entry is found
// and named (in the scaled matrix's indices), and bad scales are refused.
TEST(DerivativeCheck, ScaledFormJudgesEveryEntryInItsOwnUnits) {
  const auto g = [](const Eigen::VectorXd& x) {
    Eigen::VectorXd y(2);
    y << x[0] + 1e3 * x[1], 1e-3 * x[0] * x[0] * 1e-7 + x[1];
    return y;
  };
  Eigen::VectorXd x(2);
  x << 7e6, 7.5e3;
  Eigen::MatrixXd j(2, 2);
  j << 1.0, 1e3, 2e-10 * x[0], 1.0;
  Eigen::VectorXd in(2), out(2);
  in << 7e6, 7.5e3;
  out << 7e6, 7.5e3;
  tp::DerivativeCheckOptions o;
  o.rel_tol = 1e-8;
  o.abs_tol = 1e-12;
  const auto good = tp::check_jacobian_scaled(g, x, j, in, out, o);
  EXPECT_TRUE(good.ok) << good.text;
  Eigen::MatrixXd wrong = j;
  wrong(1, 0) *= 1.0 + 1e-5;
  const auto bad = tp::check_jacobian_scaled(g, x, wrong, in, out, o);
  EXPECT_FALSE(bad.ok);
  EXPECT_EQ(bad.worst_row, 1);
  EXPECT_EQ(bad.worst_col, 0);
  Eigen::VectorXd short_scale(1);
  short_scale << 1.0;
  EXPECT_THROW(tp::check_jacobian_scaled(g, x, j, short_scale, out, o), targetkit::InputError);
  Eigen::VectorXd zero = in;
  zero[1] = 0.0;
  EXPECT_THROW(tp::check_jacobian_scaled(g, x, j, zero, out, o), targetkit::InputError);
}
