#pragma once
// Helpers of the finite-difference checks of the targeter's partials: the Level II design vector
// X_II as a plain vector (free positions divided by `position_unit`, free epochs, then the
// slacks), the constraint errors F(X_II) through Level I, and a column-block comparison.
#include <gtest/gtest.h>

#include <functional>
#include <initializer_list>
#include <vector>

#include "derivative_check.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/targeting/level2_layout.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting::level2_fd {

inline VecX design_vector(const Level2Layout& lay, const std::vector<PatchPoint>& pts,
                          const VecX& slacks, double position_unit) {
  VecX x(lay.design_size());
  for (int i = 0; i < lay.point_count(); ++i) {
    const auto& p = pts[static_cast<std::size_t>(i)];
    for (int c = 0; c < 3; ++c) {
      if (lay.design_r(i, c) >= 0) x[lay.design_r(i, c)] = p.r[c] / position_unit;
    }
    if (lay.design_t(i) >= 0) x[lay.design_t(i)] = p.t;
  }
  for (int j = 0; j < lay.slack_count(); ++j) x[lay.design_slack(j)] = slacks[j];
  return x;
}

// The inverse of design_vector: writes y into the points and slacks.
inline void write_design(const Level2Layout& lay, const VecX& y, double position_unit,
                         std::vector<PatchPoint>& pts, VecX& slacks) {
  for (int i = 0; i < lay.point_count(); ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    for (int c = 0; c < 3; ++c) {
      if (lay.design_r(i, c) >= 0) p.r[c] = position_unit * y[lay.design_r(i, c)];
    }
    if (lay.design_t(i) >= 0) p.t = y[lay.design_t(i)];
  }
  for (int j = 0; j < lay.slack_count(); ++j) slacks[j] = y[lay.design_slack(j)];
}

// F(X_II): writes y into a copy of `base`, re-runs Level I and returns the constraint errors
// (what DF = U V linearizes). Throws NumericalError if Level I fails.
inline std::function<VecX(const VecX&)> errors_through_level1(const TwoLevelTargeter& tlt,
                                                              const std::vector<PatchPoint>& base,
                                                              const VecX& slacks,
                                                              const Level2Layout& lay,
                                                              double position_unit) {
  return [&tlt, base, slacks, lay, position_unit](const VecX& y) {
    auto q = base;
    VecX s = slacks;
    write_design(lay, y, position_unit, q, s);
    const auto r = tlt.level1(q);
    if (!r.converged) throw NumericalError(r.message);
    return tlt.level2_system(q, r.ends, s).f;
  };
}

// A named range of columns of a Jacobian.
struct ColumnBlock {
  const char* name;
  int first, count;
};

// Checks each block of columns of `analytic` (d fun / d y) against central differences of `fun`
// in those entries of y, with the matching entries of `steps`.
inline void expect_column_blocks(const std::function<VecX(const VecX&)>& fun, const VecX& y,
                                 const MatX& analytic, std::initializer_list<ColumnBlock> blocks,
                                 const VecX& steps, double rel_tol, double abs_tol) {
  for (const ColumnBlock& blk : blocks) {
    auto part = [&](const VecX& z) {
      VecX yy = y;
      yy.segment(blk.first, blk.count) = z;
      return fun(yy);
    };
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.rel_tol = rel_tol;
    opt.abs_tol = abs_tol;
    opt.steps = steps.segment(blk.first, blk.count);
    const auto rep = targetkit::test_support::check_jacobian(
        part, y.segment(blk.first, blk.count), analytic.middleCols(blk.first, blk.count), opt);
    EXPECT_TRUE(rep.ok) << blk.name << ": " << rep.text;
  }
}

}  // namespace targetkit::targeting::level2_fd
