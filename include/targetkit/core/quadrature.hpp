#pragma once
/// @file Gauss-Legendre quadrature rules on [-1, 1]: one home for the nodes and weights used by
/// OPBURN's omega arc (optimal/linear_gravity_arc) and the powered-descent thrust-plane
/// integrals (descent/thrust_plane, descent/minimum_time).
#include <array>

namespace targetkit {

/// Largest number of nodes gauss_legendre_rule() provides.
inline constexpr int kMaxGaussLegendreNodes = 32;

/// The n-point Gauss-Legendre rule on [-1, 1]: int_{-1}^{1} f(x) dx ~ sum_i w[i] f(x[i]),
/// exact for polynomials of degree <= 2n - 1. Nodes in decreasing order (x[0] closest to +1);
/// entries past n are zero.
struct GaussLegendreRule {
  int n = 0;
  std::array<double, kMaxGaussLegendreNodes> x{};
  std::array<double, kMaxGaussLegendreNodes> w{};
};

/// The n-point rule, 1 <= n <= kMaxGaussLegendreNodes, computed once (thread-safe) on first use
/// by Newton iteration on the Legendre polynomial P_n (three-term recurrence; weights by
/// Abramowitz & Stegun 25.4.29); later calls return the stored rule and allocate nothing.
/// @throws InputError if n is out of range.
const GaussLegendreRule& gauss_legendre_rule(int n);

}  // namespace targetkit
