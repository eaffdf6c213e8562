#include "targetkit/core/quadrature.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit {

namespace {

GaussLegendreRule make_rule(int n) {
  GaussLegendreRule rule;
  rule.n = n;
  for (int i = 0; i < n; ++i) {
    double x = std::cos(constants::kPi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = x;  // P_0, P_1
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      // P_n' from P_n = p1 and P_(n-1) = p0 (for n = 1, P_0 = 1).
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    rule.x[i] = x;
    rule.w[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return rule;
}

struct Rules {
  std::array<GaussLegendreRule, kMaxGaussLegendreNodes + 1> by_n{};
  Rules() {
    for (int n = 1; n <= kMaxGaussLegendreNodes; ++n) by_n[n] = make_rule(n);
  }
};

}  // namespace

const GaussLegendreRule& gauss_legendre_rule(int n) {
  if (n < 1 || n > kMaxGaussLegendreNodes) {
    throw InputError(
        fmt::format("gauss_legendre_rule: the number of nodes must be in [1, {}], got {}",
                    kMaxGaussLegendreNodes, n));
  }
  static const Rules kRules;
  return kRules.by_n[n];
}

}  // namespace targetkit
