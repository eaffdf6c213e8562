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
