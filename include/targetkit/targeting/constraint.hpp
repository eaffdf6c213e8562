#pragma once
/// @file Level II constraints. A constraint is added to the targeter by writing its error rows
/// F and its rows of U = dF/d𝒳 (partials with respect to the intermediate vector, see
/// level2_layout.hpp); V and the solver are untouched (York & Howell eq. 32, "hybrid" method).
/// Inequalities are turned into equalities with slack variables (York & Howell eq. 35).
#include <string>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/core/types.hpp"
#include "targetkit/targeting/level2_layout.hpp"
#include "targetkit/targeting/patch_point.hpp"

namespace targetkit::targeting {

/// What a constraint sees when it is evaluated.
struct ConstraintContext {
  const std::vector<PatchPoint>& points;  ///< Level-I-converged patch points (v_minus filled)
  const Level2Layout& layout;
  const VecX& slacks;    ///< every slack variable of the problem
  int slack_offset = 0;  ///< index of this constraint's first slack in `slacks`
};

/// What a constraint's rows are to the targeter (a trait: no name or type matching).
enum class ConstraintRole {
  /// A target of the problem: each row is a value of the iteration history, and records() go
  /// into SolveResult::constraints.
  Target,
  /// The velocity continuity the targeter adds at every interior non-maneuver point: its rows
  /// are summed into the history's velocity_discontinuity_norm_mps and not recorded.
  VelocityContinuity
};

class Constraint {
 public:
  virtual ~Constraint() = default;
  /// Short name, e.g. "entry_interface", "delta_v_sum".
  [[nodiscard]] virtual std::string name() const = 0;
  /// Number of scalar equations.
  [[nodiscard]] virtual int rows() const = 0;
  /// Number of slack variables this constraint appends to 𝒳 and X_II.
  [[nodiscard]] virtual int slack_count() const { return 0; }
  /// Checks patch-point indices against the problem. @throws InputError
  virtual void validate(const std::vector<PatchPoint>& points) const = 0;
  /// Initial slack values from the initial guess (this constraint's entries of `slacks`,
  /// starting at context.slack_offset).
  virtual void initialize_slacks(const ConstraintContext& /*context*/, VecX& /*slacks*/) const {}
  /// Error rows F (size rows()) and U rows (rows() x layout.intermediate_size(), zeroed on
  /// entry).
  virtual void evaluate(const ConstraintContext& context, Eigen::Ref<VecX> f,
                        Eigen::Ref<MatX> u) const = 0;
  /// Convergence tolerance of each row, in the units of F.
  [[nodiscard]] virtual VecX tolerances() const = 0;
  /// Achieved and target values for the result, in display units (km, deg, m/s, ...).
  [[nodiscard]] virtual std::vector<ConstraintRecord> records(
      const ConstraintContext& context) const = 0;
  /// Typical magnitude of each slack variable (the Level II update weighs slack j by
  /// 1/(slack_scale option * slack_scales()[j])^2). Default 1.
  [[nodiscard]] virtual VecX slack_scales() const { return VecX::Ones(slack_count()); }
  /// Names of the error rows for the iteration history (default name()[i]).
  [[nodiscard]] virtual std::vector<std::string> row_names() const;
  /// What the rows are to the targeter (default: a target).
  [[nodiscard]] virtual ConstraintRole role() const { return ConstraintRole::Target; }
};

}  // namespace targetkit::targeting
