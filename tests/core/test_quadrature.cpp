// Gauss-Legendre rules (core/quadrature.hpp): exactness on polynomials, the published 12-point
// table, and the range check.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/core/quadrature.hpp"

using targetkit::gauss_legendre_rule;
using targetkit::GaussLegendreRule;

// Every rule integrates x^k over [-1, 1] exactly (2/(k+1) for even k, 0 for odd) up to degree
// 2n - 1, misses x^(2n) by the rule's error term, and its nodes decrease.
TEST(GaussLegendre, ExactToDegreeTwoNMinusOne) {
  for (int n = 1; n <= targetkit::kMaxGaussLegendreNodes; ++n) {
    const GaussLegendreRule& g = gauss_legendre_rule(n);
    ASSERT_EQ(g.n, n);
    for (int k = 0; k <= 2 * n; ++k) {
      double sum = 0.0;
      for (int i = 0; i < n; ++i) sum += g.w[i] * std::pow(g.x[i], k);
      const double exact = k % 2 == 0 ? 2.0 / (k + 1) : 0.0;
      if (k <= 2 * n - 1) {
        EXPECT_NEAR(sum, exact, 1e-14) << "n " << n << " degree " << k;
      } else {
        // Degree 2n: the error term 2^(2n+1) (n!)^4 / ((2n+1) ((2n)!)^2) of x^(2n) (Abramowitz
        // & Stegun 25.4.30 with f^(2n) = (2n)!), where it is above rounding.
        const double err = std::exp((2 * n + 1) * std::log(2.0) + 4.0 * std::lgamma(n + 1.0) -
                                    std::log(2.0 * n + 1.0) - 2.0 * std::lgamma(2.0 * n + 1.0));
        if (err > 1e-12) EXPECT_NEAR(exact - sum, err, 1e-6 * err + 1e-15) << "n " << n;
      }
    }
    for (int i = 1; i < n; ++i) EXPECT_LT(g.x[i], g.x[i - 1]) << "n " << n;
    for (int i = n; i < targetkit::kMaxGaussLegendreNodes; ++i) {
      EXPECT_EQ(g.x[i], 0.0);
      EXPECT_EQ(g.w[i], 0.0);
    }
  }
}

// Abramowitz & Stegun (1964), Table 25.4, n = 12: the positive nodes and their weights.
TEST(GaussLegendre, TwelvePointsMatchAbramowitzStegun) {
  const double x[6] = {0.981560634246719250690549, 0.904117256370474856678466,
                       0.769902674194304687036894, 0.587317954286617447296702,
                       0.367831498998180193752692, 0.125233408511468915472441};
  const double w[6] = {0.047175336386511827194616, 0.106939325995318430960255,
                       0.160078328543346226334653, 0.203167426723065921749065,
                       0.233492536538354808760850, 0.249147045813402785000562};
  const GaussLegendreRule& g = gauss_legendre_rule(12);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(g.x[i], x[i], 2e-16) << i;
    EXPECT_NEAR(g.x[11 - i], -x[i], 2e-16) << i;
    EXPECT_NEAR(g.w[i], w[i], 1e-15) << i;
    EXPECT_NEAR(g.w[11 - i], w[i], 1e-15) << i;
  }
}

TEST(GaussLegendre, NodeCountOutOfRangeIsNamed) {
  try {
    (void)gauss_legendre_rule(0);
    FAIL();
  } catch (const targetkit::InputError& e) {
    EXPECT_STREQ(e.what(), "gauss_legendre_rule: the number of nodes must be in [1, 32], got 0");
  }
  EXPECT_THROW((void)gauss_legendre_rule(33), targetkit::InputError);
}
