#pragma once
/// @file The built-in Level II constraints: velocity continuity, fixed velocity (with fixed
/// position and epoch this is the fixed initial state), epoch bounds, maneuver ΔV-sum limit,
/// apse and minimum altitude (York & Howell eqs. 33-36). The entry-interface constraint is in
/// entry_interface_constraint.hpp.
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/constraint.hpp"

namespace targetkit::targeting {

/// Position and velocity of a body relative to the propagator's origin, in propagator axes
/// and units, as functions of propagator time; acceleration for the epoch partials.
/// Empty functions stand for a body fixed at the origin (the central body of the model).
struct BodyTrack {
  std::function<Vec6(double t)> state;
  std::function<Vec3(double t)> acceleration;
  [[nodiscard]] Vec6 state_at(double t) const { return state ? state(t) : Vec6::Zero(); }
  [[nodiscard]] Vec3 acceleration_at(double t) const {
    return acceleration ? acceleration(t) : Vec3::Zero();
  }
};

/// The state of `target` relative to `center` on an ephemeris, as a function of TDB seconds
/// since J2000, with the acceleration by central differences of the ephemeris velocity (10 s
/// steps; used only in the epoch partials). Empty (the origin) when target == center.
BodyTrack ephemeris_track(std::shared_ptr<const Ephemeris> eph, Body target, Body center);

/// v_k^- - v_k^+ = 0 at an interior patch point that is not a maneuver
/// (Level II constraint of the TLT; York & Howell eq. 18). The targeter adds these itself.
class VelocityContinuity final : public Constraint {
 public:
  /// @param tolerance [propagator velocity units], > 0
  VelocityContinuity(int point, double tolerance);
  [[nodiscard]] std::string name() const override;
  [[nodiscard]] int rows() const override { return 3; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;
  [[nodiscard]] ConstraintRole role() const override { return ConstraintRole::VelocityContinuity; }
  [[nodiscard]] int point() const { return point_; }

 private:
  int point_;
  double tolerance_;
};

/// Holds the outgoing (or incoming) velocity of a patch point at a given value:
/// F = v_k^+ - v_target. With the point's position and epoch held fixed (PatchPoint freedom
/// flags) this is the fixed-initial-state constraint.
class FixedVelocity final : public Constraint {
 public:
  /// @param outgoing true: v_k^+, false: v_k^-; @param tolerance > 0
  FixedVelocity(int point, const Vec3& velocity, bool outgoing, double tolerance);
  /// Names carry the point ("fixed_velocity@0"), so that two of a kind are told apart.
  [[nodiscard]] std::string name() const override {
    return "fixed_velocity@" + std::to_string(point_);
  }
  [[nodiscard]] int rows() const override { return 3; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;
  [[nodiscard]] int point() const { return point_; }
  [[nodiscard]] bool outgoing() const { return outgoing_; }

 private:
  int point_;
  Vec3 velocity_;
  bool outgoing_;
  double tolerance_;
};

/// t_lo <= t_k <= t_hi as two equalities with slacks:
///   t_k - t_hi + psi_hi^2 = 0,   t_lo - t_k + psi_lo^2 = 0   (slack form of York & Howell eq. 35)
/// Either bound may be absent.
class EpochBounds final : public Constraint {
 public:
  /// @throws InputError if both bounds are absent or lo > hi.
  EpochBounds(int point, std::optional<double> lower, std::optional<double> upper,
              double tolerance);
  [[nodiscard]] std::string name() const override {
    return "epoch_bounds@" + std::to_string(point_);
  }
  [[nodiscard]] VecX slack_scales() const override;
  [[nodiscard]] int rows() const override;
  [[nodiscard]] int slack_count() const override { return rows(); }
  void validate(const std::vector<PatchPoint>& points) const override;
  void initialize_slacks(const ConstraintContext& c, VecX& slacks) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;

 private:
  int point_;
  std::optional<double> lower_, upper_;
  double tolerance_;
};

/// Maneuver ΔV-sum limit (Scarritt, Marchand & Weeks sec. III.C):
///   sum_k |v_k^+ - v_k^-| + sum_j ΔV_j - dv_max + psi^2 = 0
/// over the impulsive maneuver points k and the burns j, ΔV_j = -c ln(1 - ṁ Δt_j / m_j^+)
/// (eq. 22). Impulsive: dF/dv_k^+ = u_k^T, dF/dv_k^- = -u_k^T (u_k = ΔV_k/|ΔV_k|); burns:
/// dF/dΔt_j (eq. 23) and dF/dm_j^+, chained by V through the mass coupling (eqs. 46-49);
/// dF/dpsi = 2 psi.
/// The slack starts at sqrt(max(dv_max - sum, 0.01 dv_max)) so that it can move.
class DeltaVSumLimit final : public Constraint {
 public:
  /// @param max_delta_v > 0 [propagator velocity units]; @param tolerance > 0
  DeltaVSumLimit(double max_delta_v, double tolerance);
  [[nodiscard]] std::string name() const override { return "delta_v_sum"; }
  [[nodiscard]] int rows() const override { return 1; }
  [[nodiscard]] int slack_count() const override { return 1; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void initialize_slacks(const ConstraintContext& c, VecX& slacks) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;
  /// Sum of |ΔV| over the maneuver points.
  [[nodiscard]] static double delta_v_sum(const std::vector<PatchPoint>& points);
  /// The ΔV sum and its partials dΣ/d𝒳 written into row 0 of `u` (1 x intermediate size,
  /// zeroed on entry): the row of evaluate() without the slack (also the optimizer's objective).
  static double delta_v_sum_partials(const std::vector<PatchPoint>& points,
                                     const Level2Layout& layout, Eigen::Ref<MatX> u);
  [[nodiscard]] VecX slack_scales() const override;

 private:
  double max_;
  double tolerance_;
};

/// Propellant budget (mass units of the propagator, kg for the SI models) with a slack:
///   (m_0 - m_{N-1}^-) - budget + psi^2 = 0,
/// dF/dm_{N-1}^- = -1 (the initial mass is fixed), dF/dpsi = 2 psi. The mass chain of Level II
/// (burn durations, impulsive propellant) carries it to the positions and epochs.
class PropellantBudget final : public Constraint {
 public:
  /// @param budget > 0 [mass]; @param tolerance > 0 [mass]
  PropellantBudget(double budget, double tolerance);
  [[nodiscard]] std::string name() const override { return "propellant_budget"; }
  [[nodiscard]] int rows() const override { return 1; }
  [[nodiscard]] int slack_count() const override { return 1; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void initialize_slacks(const ConstraintContext& c, VecX& slacks) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;
  [[nodiscard]] VecX slack_scales() const override;
  /// Propellant used: initial mass less the mass arriving at the last point.
  [[nodiscard]] static double used(const std::vector<PatchPoint>& points);
  [[nodiscard]] double budget() const { return budget_; }

 private:
  double budget_;
  double tolerance_;
};

/// Apse with respect to a body (York & Howell eq. 33-34): F = (r_k - r_b)^T (v_k - v_b) = 0,
/// dF/dr = (v - v_b)^T, dF/dv = (r - r_b)^T, dF/dt = -(v_b)^T (v - v_b) - (r - r_b)^T a_b.
/// Uses v_k^+ (v_k^- at the last point).
class ApseConstraint final : public Constraint {
 public:
  ApseConstraint(int point, BodyTrack body, std::string body_name, double tolerance);
  [[nodiscard]] std::string name() const override {
    return "apse_" + body_name_ + "@" + std::to_string(point_);
  }
  [[nodiscard]] int rows() const override { return 1; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;

 private:
  int point_;
  BodyTrack body_;
  std::string body_name_;
  double tolerance_;
};

/// Minimum distance from a body (spherical, radius + altitude = `min_radius`) with a slack
/// (York & Howell eq. 35-36): F = |r_k - r_b|^2/2 - min_radius^2/2 - psi^2/2 = 0.
/// `scale` (a length) divides F by scale^2 to keep the row balanced.
class MinimumAltitude final : public Constraint {
 public:
  MinimumAltitude(int point, BodyTrack body, std::string body_name, double body_radius,
                  double min_altitude, double scale, double tolerance);
  [[nodiscard]] std::string name() const override {
    return "min_altitude_" + body_name_ + "@" + std::to_string(point_);
  }
  [[nodiscard]] VecX slack_scales() const override;
  [[nodiscard]] int rows() const override { return 1; }
  [[nodiscard]] int slack_count() const override { return 1; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void initialize_slacks(const ConstraintContext& c, VecX& slacks) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;

 private:
  int point_;
  BodyTrack body_;
  std::string body_name_;
  double radius_, altitude_, scale_, tolerance_;
};

/// Minimum distance from a body along a whole arc (coast or burn), P_k to P_{k+1}, with a slack:
/// F = (ρ² - r_min² - ψ²) / (2 scale²), ρ = min over [t_k, t_{k+1}] of |r(t) - r_b(t)| (the form
/// of MinimumAltitude, York & Howell eq. 35, with the arc's closest approach for |r_k - r_b|).
/// The arc is propagated from [r_k; v_k^+] at t_k. Closest approach at an interior periapsis t*
/// ((r - r_b)·(v - v_b) = 0, located by a safeguarded Newton iteration from 24 samples): by the
/// envelope theorem dρ = ρ̂ᵀ (Φ_rr δr_k + Φ_rv δv_k^+ - (Φ f(t_k, x_k^+))_r δt_k) with Φ = Φ(t*,
/// t_k) (no t* term); at an arc end j: dρ = ρ̂ᵀ (δr_j - v_b δt_j). Patch-point rows miss what
/// an arc does between its points (a departure hyperbola whose periapsis lies after the impulse).
/// A burn arc (split or thrust arc from P_k) is flown with its burn from [r_k; v_k^+; m_k^+]; its
/// periapsis is the bracketed root (TOMS 748, core/roots.hpp) of the same function (the thrust
/// acceleration is not needed), and with s = [r; v; m] and Φ₇ = ds(t*)/ds(t_k):
/// dρ = ρ̂ᵀ (Φ₇ δs_k + G δc + (t* > T) (g_Δt δΔt + g_Δt δt_k) - (Φ₇ ṡ(t_k))_r δt_k), G the
/// control columns and g_Δt the duration column of ArcEnd::burn_partials at t* (T = t_k + Δt, the
/// burn end; before it the state at t* does not depend on Δt).
class ArcMinimumAltitude final : public Constraint {
 public:
  /// @param arc index k of the arc's first point (a coast or a burn arc)
  /// @param propagator the targeter's propagator (the arcs are flown with it, burns included)
  /// @throws InputError as MinimumAltitude, or for a null propagator.
  ArcMinimumAltitude(int arc, std::shared_ptr<const ArcPropagator> propagator, BodyTrack body,
                     std::string body_name, double body_radius, double min_altitude, double scale,
                     double tolerance);
  [[nodiscard]] std::string name() const override {
    return "min_altitude_arc_" + body_name_ + "@" + std::to_string(arc_);
  }
  [[nodiscard]] VecX slack_scales() const override;
  [[nodiscard]] int rows() const override { return 1; }
  [[nodiscard]] int slack_count() const override { return 1; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void initialize_slacks(const ConstraintContext& c, VecX& slacks) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;

  /// The arc's closest approach: distance ρ, time t*, and dρ/d[r_k; v_k^+; t_k] (interior) or
  /// dρ/d[r_j; t_j] at the end j (`end_point` = k or k + 1; -1 for an interior periapsis); on a
  /// burn arc with an interior periapsis also dρ/d[m_k^+; controls (3); duration] (`d_burn`).
  struct Closest {
    double rho = 0.0, t = 0.0;
    int end_point = -1;
    Eigen::Matrix<double, 1, 7> d_state = Eigen::Matrix<double, 1, 7>::Zero();
    Eigen::Matrix<double, 1, 5> d_burn = Eigen::Matrix<double, 1, 5>::Zero();
  };
  [[nodiscard]] Closest closest(const std::vector<PatchPoint>& points, bool with_partials) const;

 private:
  int arc_;
  std::shared_ptr<const ArcPropagator> propagator_;
  BodyTrack body_;
  std::string body_name_;
  double radius_, altitude_, scale_, tolerance_;
  [[nodiscard]] Closest closest_on_burn_arc(const std::vector<PatchPoint>& points,
                                            bool with_partials) const;
  [[nodiscard]] Closest closest_arc_end(const std::vector<PatchPoint>& points,
                                        bool with_partials) const;
};

}  // namespace targetkit::targeting
