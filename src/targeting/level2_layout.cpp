#include "targetkit/targeting/level2_layout.hpp"

#include "targetkit/targeting/constraint.hpp"

namespace targetkit::targeting {

Level2Layout::Level2Layout(const std::vector<PatchPoint>& points, int slack_count)
    : n_(static_cast<int>(points.size())), slacks_(slack_count) {
  design_r_.assign(3 * static_cast<std::size_t>(n_), -1);
  design_t_.assign(static_cast<std::size_t>(n_), -1);
  start_.assign(static_cast<std::size_t>(n_) + 1, 0);
  for (int i = 0; i < n_; ++i) {
    start_[static_cast<std::size_t>(i) + 1] =
        start_[static_cast<std::size_t>(i)] +
        (points[static_cast<std::size_t>(i)].burn ? kBurnBlock : kBlock);
  }
  int column = 0;
  for (int i = 0; i < n_; ++i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    for (int c = 0; c < 3; ++c) {
      if (p.free_position[static_cast<std::size_t>(c)])
        design_r_[3 * static_cast<std::size_t>(i) + static_cast<std::size_t>(c)] = column++;
    }
    if (p.free_epoch) design_t_[static_cast<std::size_t>(i)] = column++;
  }
  slack_begin_ = column;
}

std::vector<std::string> Constraint::row_names() const {
  std::vector<std::string> names;
  const int n = rows();
  names.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    names.push_back(n == 1 ? name() : name() + "[" + std::to_string(i) + "]");
  return names;
}

}  // namespace targetkit::targeting
