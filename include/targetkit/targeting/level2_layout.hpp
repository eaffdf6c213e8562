#pragma once
/// @file Index maps of the Level II vectors.
///
/// Intermediate vector (York & Howell eq. 31, reordered by patch point, extended with the mass
/// and the burn parameters of Scarritt, Marchand & Weeks sec. III):
///   𝒳 = [ block_0, block_1, ..., slack_0, slack_1, ... ],
///   block_i = [ v_i^-, r_i, v_i^+, t_i, m_i^-, m_i^+ (, u_i, Δt_i if a burn starts at P_i) ]
/// (12 entries per patch point, 16 where a burn starts: its direction u (3) and duration),
/// then the slack variables of the inequality constraints. m_i^- is the mass arriving at P_i,
/// m_i^+ the mass leaving it (they differ by an impulsive maneuver's propellant).
/// Design vector X_II = the free components of r_i and t_i of every patch point (in point
/// order, x y z t) followed by every slack variable. V = d𝒳/dX_II, U = dF/d𝒳, DF = U V.
#include <vector>

#include "targetkit/targeting/patch_point.hpp"

namespace targetkit::targeting {

class Level2Layout {
 public:
  static constexpr int kBlock = 12;      ///< entries of a point without a burn
  static constexpr int kBurnBlock = 16;  ///< entries of a point where a burn starts
  Level2Layout() = default;
  Level2Layout(const std::vector<PatchPoint>& points, int slack_count);

  [[nodiscard]] int point_count() const { return n_; }
  [[nodiscard]] int slack_count() const { return slacks_; }
  /// First index of v_i^-, r_i, v_i^+ (3 entries each) and the index of t_i in 𝒳.
  [[nodiscard]] int v_minus(int i) const { return start(i); }
  [[nodiscard]] int r(int i) const { return start(i) + 3; }
  [[nodiscard]] int v_plus(int i) const { return start(i) + 6; }
  [[nodiscard]] int t(int i) const { return start(i) + 9; }
  /// Index of the arriving mass m_i^- and the leaving mass m_i^+ in 𝒳.
  [[nodiscard]] int m_minus(int i) const { return start(i) + 10; }
  [[nodiscard]] int m_plus(int i) const { return start(i) + 11; }
  /// True if a burn starts at P_i (its entries exist).
  [[nodiscard]] bool has_burn(int i) const { return start(i + 1) - start(i) == kBurnBlock; }
  /// First index of the burn direction u_i (3 entries) and index of the duration, or -1.
  [[nodiscard]] int burn_direction(int i) const { return has_burn(i) ? start(i) + 12 : -1; }
  [[nodiscard]] int burn_duration(int i) const { return has_burn(i) ? start(i) + 15 : -1; }
  /// Index of slack j in 𝒳.
  [[nodiscard]] int slack(int j) const { return start(n_) + j; }
  [[nodiscard]] int intermediate_size() const { return start(n_) + slacks_; }

  /// Column of component c of r_i in X_II, or -1 if that component is held fixed.
  [[nodiscard]] int design_r(int i, int c) const {
    return design_r_[static_cast<std::size_t>(3 * i + c)];
  }
  /// Column of t_i in X_II, or -1 if the epoch is held fixed.
  [[nodiscard]] int design_t(int i) const { return design_t_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] int design_slack(int j) const { return slack_begin_ + j; }
  [[nodiscard]] int design_size() const { return slack_begin_ + slacks_; }

 private:
  [[nodiscard]] int start(int i) const { return start_[static_cast<std::size_t>(i)]; }
  int n_ = 0;
  int slacks_ = 0;
  int slack_begin_ = 0;
  std::vector<int> start_{0};  ///< first index of each point's block; start_[n] = end
  std::vector<int> design_r_;
  std::vector<int> design_t_;
};

}  // namespace targetkit::targeting
