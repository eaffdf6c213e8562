#pragma once
/// @file Bracketed root finding of a scalar function: one home for the event and periapsis
/// searches (sim/landing's touchdown and redesignation events inside one integration step,
/// targeting's periapsis on a burn arc). The method is Alefeld, Potra & Shi's TOMS 748 (ACM
/// Trans. Math. Softw. 21, 1995), from Boost.Math (docs/dependencies.md).
#include <boost/math/policies/policy.hpp>
#include <boost/math/tools/toms748_solve.hpp>
#include <cmath>
#include <cstdint>

namespace targetkit {

/// A bracket [a, b] of a root with f at its ends.
struct RootBracket {
  double a = 0.0, fa = 0.0;
  double b = 0.0, fb = 0.0;
};

/// Where a bracketed search stopped: the root lies in [lo, hi]; `evaluations` calls of f.
struct RootInterval {
  double lo = 0.0, hi = 0.0;
  int evaluations = 0;
};

/// Shrinks the bracket around a root of f until hi - lo <= width, or after max_evaluations
/// calls of f (the interval reached is returned). Requires a < b and fa, fb of opposite signs or
/// one of them zero (a zero end is returned as [a, a] or [b, b]); a bracket that is not one is
/// returned unchanged with no evaluation. Throws nothing, allocates nothing.
template <class F>
RootInterval bracketed_root(F f, const RootBracket& s, double width, int max_evaluations) {
  if (s.fa == 0.0) return {s.a, s.a, 0};
  if (s.fb == 0.0) return {s.b, s.b, 0};
  if (!(s.a < s.b) || !((s.fa < 0.0) != (s.fb < 0.0)) || max_evaluations <= 0) {
    return {s.a, s.b, 0};
  }
  namespace bp = boost::math::policies;
  using NoThrow =
      bp::policy<bp::domain_error<bp::ignore_error>, bp::evaluation_error<bp::ignore_error>>;
  std::uintmax_t calls = static_cast<std::uintmax_t>(max_evaluations);
  const auto ends = boost::math::tools::toms748_solve(
      f, s.a, s.b, s.fa, s.fb, [width](double x, double y) { return std::abs(y - x) <= width; },
      calls, NoThrow());
  return {ends.first, ends.second, static_cast<int>(calls)};
}

}  // namespace targetkit
