#pragma once
/// @file The shared derivative checker of the tests (tests/support, header-only, on every test
/// executable's include path): compares an
/// analytic Jacobian with central finite differences, entry by entry, and reports the worst entry
/// in readable text.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>

#include "targetkit/core/error.hpp"

namespace targetkit::test_support {

/// Settings of check_jacobian(). An entry passes when
/// |analytic - numeric| <= abs_tol + rel_tol * max(|analytic|, |numeric|).
struct DerivativeCheckOptions {
  double rel_tol = 1e-6;
  double abs_tol = 1e-9;
  /// Finite-difference step for column j; 0: automatic, h_j = cbrt(eps) * max(|x_j|, 1)
  /// (the step that balances truncation O(h^2) and rounding O(eps/h) for central differences).
  double step = 0.0;
  /// Per-component steps (size n), overriding `step` when not empty: use when the components
  /// have different units or some are zero (e.g. position in m next to velocity in m/s).
  Eigen::VectorXd steps = Eigen::VectorXd();
};

/// Outcome of check_jacobian().
struct DerivativeCheckReport {
  bool ok = false;
  double max_error = 0.0;  ///< largest |analytic - numeric| / (abs_tol + rel_tol * scale)
                           ///< (so ok == (max_error <= 1))
  int worst_row = -1;
  int worst_col = -1;
  std::string text;  ///< one line per failing entry (at most 20) plus a summary
};

/// check_jacobian() on the dimensionless problem: inputs measured in units of `input_scale`
/// (size n, > 0) and outputs in units of `output_scale` (size m, > 0), i.e. the Jacobian
/// diag(output_scale)^-1 * analytic * diag(input_scale) against central differences of
/// y -> f(diag(input_scale) y) / output_scale. Use when the components have different units
/// (position next to velocity, an angle next to a distance): the tolerances and steps then
/// mean the same for every entry. `options.step` is in the scaled units, `options.steps` in x's.
/// The report's entries are those of the scaled matrix.
/// @throws InputError if sizes disagree or a scale is not finite and positive.
DerivativeCheckReport check_jacobian_scaled(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::MatrixXd& analytic, const Eigen::VectorXd& input_scale,
    const Eigen::VectorXd& output_scale, const DerivativeCheckOptions& options = {});

/// Checks `analytic` (m x n) against central differences of f: R^n -> R^m at x.
/// The numeric derivative of column j is (f(x + h e_j) - f(x - h e_j)) / (2h), refined by one
/// Richardson step (4 D(h/2) - D(h)) / 3 when the plain estimate fails.
/// @throws InputError if sizes disagree, x is not finite, or the options are invalid.
DerivativeCheckReport check_jacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::MatrixXd& analytic, const DerivativeCheckOptions& options = {});

// ---- implementation (inline so that every module's tests can use it) ----------------------

inline DerivativeCheckReport check_jacobian(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::MatrixXd& analytic, const DerivativeCheckOptions& options) {
  if (!(options.rel_tol >= 0.0) || !(options.abs_tol >= 0.0) ||
      !(options.rel_tol > 0.0 || options.abs_tol > 0.0)) {
    std::ostringstream m;
    m << "check_jacobian: rel_tol and abs_tol must be >= 0 and not both 0, got rel_tol = "
      << options.rel_tol << ", abs_tol = " << options.abs_tol;
    throw InputError(m.str());
  }
  if (!(options.step >= 0.0) || !std::isfinite(options.step)) {
    std::ostringstream m;
    m << "check_jacobian: step must be finite and >= 0 (0: automatic), got " << options.step;
    throw InputError(m.str());
  }
  if (!x.allFinite()) throw InputError("check_jacobian: x must be finite");
  if (options.steps.size() != 0) {
    if (options.steps.size() != x.size()) {
      std::ostringstream m;
      m << "check_jacobian: steps must have one entry per input (" << x.size() << "), got "
        << options.steps.size();
      throw InputError(m.str());
    }
    for (int j = 0; j < options.steps.size(); ++j) {
      if (!(options.steps[j] > 0.0) || !std::isfinite(options.steps[j])) {
        std::ostringstream m;
        m << "check_jacobian: steps[" << j << "] must be finite and > 0, got " << options.steps[j];
        throw InputError(m.str());
      }
    }
  }
  const Eigen::VectorXd f0 = f(x);
  if (analytic.rows() != f0.size() || analytic.cols() != x.size()) {
    std::ostringstream m;
    m << "check_jacobian: analytic Jacobian must be " << f0.size() << " x " << x.size()
      << " (outputs x inputs), got " << analytic.rows() << " x " << analytic.cols();
    throw InputError(m.str());
  }
  const double eps = std::numeric_limits<double>::epsilon();
  const int m = static_cast<int>(f0.size());
  const int n = static_cast<int>(x.size());
  auto central = [&](int j, double h) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    const double hh = xp[j] - xm[j];  // the step actually taken (rounding of x + h)
    return Eigen::VectorXd((f(xp) - f(xm)) / hh);
  };
  auto excess = [&](double a, double b) {
    const double scale = std::max(std::abs(a), std::abs(b));
    return std::abs(a - b) / (options.abs_tol + options.rel_tol * scale);
  };
  DerivativeCheckReport rep;
  rep.max_error = 0.0;
  Eigen::MatrixXd numeric(m, n);
  for (int j = 0; j < n; ++j) {
    const double h = options.steps.size() != 0 ? options.steps[j]
                     : options.step > 0.0      ? options.step
                                               : std::cbrt(eps) * std::max(std::abs(x[j]), 1.0);
    Eigen::VectorXd d = central(j, h);
    bool all_ok = true;
    for (int i = 0; i < m; ++i) all_ok = all_ok && excess(analytic(i, j), d[i]) <= 1.0;
    if (!all_ok) {
      // One Richardson step removes the O(h^2) term: (4 D(h/2) - D(h)) / 3.
      const Eigen::VectorXd d2 = central(j, 0.5 * h);
      const Eigen::VectorXd dr = (4.0 * d2 - d) / 3.0;
      for (int i = 0; i < m; ++i) {
        if (excess(analytic(i, j), dr[i]) < excess(analytic(i, j), d[i])) d[i] = dr[i];
      }
    }
    numeric.col(j) = d;
  }
  std::ostringstream text;
  text.precision(10);
  int failures = 0;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      const double e = excess(analytic(i, j), numeric(i, j));
      if (rep.worst_row < 0 || !(e <= rep.max_error)) {
        rep.max_error = std::isfinite(e) ? e : std::numeric_limits<double>::infinity();
        rep.worst_row = i;
        rep.worst_col = j;
      }
      if (!(e <= 1.0)) {
        if (failures < 20) {
          text << "entry (" << i << ", " << j << "): analytic " << analytic(i, j)
               << ", finite difference " << numeric(i, j) << ", difference "
               << analytic(i, j) - numeric(i, j) << " (" << e << " x tolerance)\n";
        }
        ++failures;
      }
    }
  }
  rep.ok = failures == 0;
  if (rep.ok) {
    text << "Jacobian " << m << " x " << n << " OK: worst entry (" << rep.worst_row << ", "
         << rep.worst_col << ") at " << rep.max_error << " x tolerance (rel_tol " << options.rel_tol
         << ", abs_tol " << options.abs_tol << ")";
  } else {
    text << failures << " of " << m * n << " entries fail; worst entry (" << rep.worst_row << ", "
         << rep.worst_col << ") at " << rep.max_error << " x tolerance (rel_tol " << options.rel_tol
         << ", abs_tol " << options.abs_tol << ")";
  }
  rep.text = text.str();
  return rep;
}

inline DerivativeCheckReport check_jacobian_scaled(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, const Eigen::VectorXd& x,
    const Eigen::MatrixXd& analytic, const Eigen::VectorXd& input_scale,
    const Eigen::VectorXd& output_scale, const DerivativeCheckOptions& options) {
  auto positive = [](const Eigen::VectorXd& v) {
    for (int i = 0; i < v.size(); ++i) {
      if (!(v[i] > 0.0) || !std::isfinite(v[i])) return false;
    }
    return true;
  };
  if (input_scale.size() != x.size() || output_scale.size() != analytic.rows() ||
      analytic.cols() != x.size()) {
    std::ostringstream m;
    m << "check_jacobian_scaled: input_scale must have " << x.size() << " entries and output_scale "
      << analytic.rows() << " (analytic is " << analytic.rows() << " x " << analytic.cols()
      << "), got " << input_scale.size() << " and " << output_scale.size();
    throw InputError(m.str());
  }
  if (!positive(input_scale) || !positive(output_scale)) {
    throw InputError("check_jacobian_scaled: every scale must be finite and > 0");
  }
  const Eigen::VectorXd y = x.cwiseQuotient(input_scale);
  const Eigen::MatrixXd scaled =
      output_scale.cwiseInverse().asDiagonal() * analytic * input_scale.asDiagonal();
  DerivativeCheckOptions o = options;
  if (o.steps.size() == input_scale.size()) o.steps = o.steps.cwiseQuotient(input_scale);
  return check_jacobian(
      [&](const Eigen::VectorXd& yy) {
        return Eigen::VectorXd(f(yy.cwiseProduct(input_scale)).cwiseQuotient(output_scale));
      },
      y, scaled, o);
}

}  // namespace targetkit::test_support
