#pragma once
// The Level II design vector X_II of a problem as a plain vector for the finite-difference checks
// of DF = U V: free positions divided by `position_unit`, free epochs, then the slacks.
#include <vector>

#include "targetkit/targeting/level2_layout.hpp"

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

}  // namespace targetkit::targeting::level2_fd
