#pragma once
/// @file The two-level targeter (TLT): Level I (per arc, times fixed, Newton on the outgoing
/// velocity to reach the next position) and Level II (patch-point positions and epochs, to make
/// velocity continuous at non-maneuver points and meet the constraints), after Marchand, Howell
/// & Wilson (2007), Scarritt, Marchand & Weeks (sec. III) and York & Howell (TLT-LT).
///
/// One global iteration = one Level II update followed by Level I reconvergence of every arc.
#include <memory>
#include <string>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/targeting/arc_propagator.hpp"
#include "targetkit/targeting/constraint.hpp"
#include "targetkit/targeting/level2_layout.hpp"
#include "targetkit/targeting/patch_point.hpp"

namespace targetkit::targeting {

/// Level I settings (units of the arc propagator).
struct Level1Options {
  int max_iterations = 30;
  double position_tolerance = 1.0;  ///< |r_{k+1} - r_{k+1}^-| at convergence [m]
  /// Line-search attenuation s = 0.8^j until the position error decreases (York & Howell,
  /// "Line search attenuation").
  bool line_search = true;
  int max_line_search_steps = 30;
  /// Largest velocity change in one Newton step (0: unlimited) [m/s]; the step is scaled down.
  double max_velocity_step = 0.0;
};

/// How Level II picks one update among the infinitely many (York & Howell eq. 37).
enum class Level2Weighting {
  MinimumNorm,    ///< W = diag(1/position_scale^2, 1/time_scale^2, 1/slack_scale^2)
  LocalLyapunov,  ///< as MinimumNorm times the LLE of each patch point (York & Howell eq. 40-41)
};

struct TargeterOptions {
  Level1Options level1;
  int max_iterations = 40;           ///< global iterations
  double velocity_tolerance = 1e-3;  ///< velocity continuity [m/s]
  double position_scale = 1000.0;    ///< position unit of the minimum-norm update [m]
  double time_scale = 1.0;           ///< time unit of the minimum-norm update [s]
  double slack_scale = 1.0;          ///< slack unit of the minimum-norm update
  Level2Weighting weighting = Level2Weighting::MinimumNorm;
  /// Largest change of one patch-point position / epoch in one Level II update (0: none);
  /// the whole update is scaled down to respect it.
  double max_position_step = 0.0;
  double max_time_step = 0.0;
  /// When Level I fails after a Level II update, the update is scaled by this factor and
  /// retried, at most `max_backtracks` times.
  double backtrack_factor = 0.5;
  int max_backtracks = 8;
  /// Level II line search on the scaled constraint norm (York & Howell advise against it by
  /// default, since Level II gains show only after Level I reconvergence).
  bool level2_line_search = false;
  /// Stop as diverged when the scaled constraint norm exceeds this multiple of its best value.
  double divergence_factor = 1e8;
  /// Stop as stalled when the best scaled norm has not dropped below stall_ratio times itself
  /// in `stall_iterations` consecutive iterations.
  int stall_iterations = 10;
  double stall_ratio = 0.9;
  /// Specific impulse for the mass feed-forward of impulsive maneuvers [s]; 0: mass constant.
  double impulsive_isp_s = 0.0;
};

/// The Level II linear system at one iterate.
struct Level2System {
  Level2Layout layout;
  VecX f;    ///< constraint errors
  VecX tol;  ///< tolerance of each row
  MatX u;    ///< dF/d𝒳
  MatX v;    ///< d𝒳/dX_II
  MatX df;   ///< U V
  std::vector<std::string> row_names;
  std::vector<ConstraintRole> row_roles;  ///< the role of each row's constraint
  /// Per constraint (all of them, continuity rows first): not evaluated yet (its rows of f, U
  /// and DF zero; TwoLevelTargeter::complete_level2_system evaluates them). Empty: none.
  std::vector<bool> deferred;
};

/// Result of one Level I pass over all arcs.
struct Level1Report {
  bool converged = true;
  int worst_arc = -1;
  int total_iterations = 0;
  double max_initial_error = 0.0;  ///< largest position discontinuity before correction
  double max_final_error = 0.0;
  std::string message;
  std::vector<ArcEnd> ends;  ///< per arc, at the converged velocity
};

struct TargeterResult {
  SolveResult result;              ///< status, message, history, constraints (maneuvers empty)
  std::vector<PatchPoint> points;  ///< final patch points
  VecX slacks;
  std::vector<ArcEnd> ends;  ///< final arc ends
};

class TwoLevelTargeter {
 public:
  /// @throws InputError if `propagator` is null or an option is out of range.
  TwoLevelTargeter(std::shared_ptr<const ArcPropagator> propagator, TargeterOptions options = {});

  /// Appends a Level II constraint (beyond velocity continuity, which is automatic).
  void add_constraint(std::shared_ptr<const Constraint> constraint);
  [[nodiscard]] const std::vector<std::shared_ptr<const Constraint>>& constraints() const {
    return constraints_;
  }
  [[nodiscard]] const TargeterOptions& options() const { return options_; }
  [[nodiscard]] const ArcPropagator& propagator() const { return *propagator_; }
  [[nodiscard]] const std::shared_ptr<const ArcPropagator>& propagator_ptr() const {
    return propagator_;
  }

  /// Runs global iterations from `guess` until every constraint row is within tolerance.
  /// Never throws for a numerical failure: stall, divergence, Level I failure or an integrator
  /// error end the run with status NotConverged and the history so far.
  /// @throws InputError for an invalid problem (fewer than 2 points, epochs not increasing,
  /// a maneuver at the first or last point, a non-finite value, a bad constraint index).
  [[nodiscard]] TargeterResult solve(std::vector<PatchPoint> guess) const;

  /// Level I on every arc in order, with mass feed-forward; fills v_minus. Public for tests.
  Level1Report level1(std::vector<PatchPoint>& points) const;
  /// Level II system at Level-I-converged points (`ends` from level1()). Public for tests.
  /// With `defer_rows` (one flag per row of the system), a constraint all of whose rows are
  /// flagged is left out (Level2System::deferred): a caller that needs other rows first (the
  /// optimizer's condensation Newton) evaluates the expensive ones only where it stops.
  [[nodiscard]] Level2System level2_system(const std::vector<PatchPoint>& points,
                                           const std::vector<ArcEnd>& ends, const VecX& slacks,
                                           const std::vector<bool>* defer_rows = nullptr) const;
  /// Evaluates the deferred constraints of `sys` (built by level2_system at the same points and
  /// slacks): their rows of f, U and DF = U V, as level2_system would have written them.
  void complete_level2_system(const std::vector<PatchPoint>& points, const VecX& slacks,
                              Level2System& sys) const;
  /// Initial slack values for `points`.
  [[nodiscard]] VecX initial_slacks(const std::vector<PatchPoint>& points) const;
  /// The records solve() reports at its answer (every target constraint's, then the largest
  /// velocity discontinuity), at Level-I-converged `points` (v_minus filled) with `slacks`,
  /// without iterating.
  [[nodiscard]] std::vector<ConstraintRecord> records(const std::vector<PatchPoint>& points,
                                                      const VecX& slacks) const;
  /// Diagonal of W for the Level II update (York & Howell eq. 37, 40).
  [[nodiscard]] VecX level2_weights(const std::vector<PatchPoint>& points,
                                    const std::vector<ArcEnd>& ends,
                                    const Level2Layout& layout) const;

 private:
  std::vector<std::shared_ptr<const Constraint>> all_constraints(
      const std::vector<PatchPoint>& points) const;
  void validate(const std::vector<PatchPoint>& points) const;

  std::shared_ptr<const ArcPropagator> propagator_;
  TargeterOptions options_;
  std::vector<std::shared_ptr<const Constraint>> constraints_;
};

/// Level I on one coast arc: Newton on the free components of v_plus of `from` so that the
/// arc reaches `r_target` at `t_target` (times fixed), minimum-norm update
/// dv = B^T (B B^T)^{-1} (r_target - r^-) with B = dr(t1)/dv(t0) from the STM
/// (Scarritt, Marchand & Weeks eq. 5 with an impulsive arc; York & Howell eq. 17), optional
/// line search s = 0.8^j. Returns the arc end at the final velocity.
struct Level1ArcReport {
  bool converged = false;
  int iterations = 0;
  double initial_error = 0.0;
  double final_error = 0.0;
  std::string message;
  ArcEnd end;
};
Level1ArcReport correct_arc(const ArcPropagator& propagator, const PatchPoint& from, Vec3& v_plus,
                            double t_target, const Vec3& r_target, const Level1Options& options);

/// The Level I design of a burn arc, in this order: v^+ (3, if Burn::velocity_design), the
/// controls (3, Burn::control()), the duration (1, unless Burn::whole_arc): 3 to 7 entries,
/// fixed-capacity (no heap allocation).
using BurnDesignVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 7, 1>;
using BurnDesignRows = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 7>;
using BurnDesignColumns = Eigen::Matrix<double, 7, Eigen::Dynamic, 0, 7, 7>;
using BurnDesignInverse = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 7, 3>;

/// Number of Level I design entries of a burn arc.
int burn_design_size(const Burn& burn);
/// d[r v m](t_{k+1}) / d(design) of a burn arc from its ArcEnd: the v^+ columns of the 7x7 STM,
/// the control columns and the duration column of ArcEnd::burn_partials.
BurnDesignColumns burn_design_columns(const Burn& burn, const ArcEnd& end);

/// Level I on one burn arc (Scarritt, Marchand & Weeks eqs. 4-6; York & Howell eq. 8): Newton
/// on the burn design so that the arc from [r_k; v_plus] with mass `from.mass` reaches
/// `r_target` at `t_target`:
///   δy = W^-1 M^T (M W^-1 M^T)^-1 δr,   M = [B_k (if v^+ is designed), dr/dc, B_{k,T} (a_T^- -
///   a_T^+) (split arcs)] (eq. 6),
/// W from burn_design_weights(), a direction renormalized after each step, a split arc's
/// duration kept inside (0, t_target - t_k), a thrust arc's duration set to t_target - t_k,
/// optional line search. `v_plus` is updated only with Burn::velocity_design.
Level1ArcReport correct_burn_arc(const ArcPropagator& propagator, const PatchPoint& from,
                                 Vec3& v_plus, Burn& burn, double t_target, const Vec3& r_target,
                                 const Level1Options& options);

/// Weights of the burn design in the minimum-norm Level I step and its Level II linearization.
/// Direction controls: v^+ by 1, u by the burn's ideal ΔV squared (c ln(m / (m - ṁ Δt)), so that
/// a turn of the direction counts as the velocity change it makes) and Δt by the thrust
/// acceleration (T / m)², so that the minimum norm is taken in velocity units. Throttle angles:
/// every entry 1 (York & Howell's plain minimum norm in nondimensional units).
BurnDesignVector burn_design_weights(const Burn& burn, double mass);

/// Local-Lyapunov-exponent weight of every patch point (York & Howell eqs. 39-41):
/// Λ_i = ln ||Φ(t_{i+1}, t_i) Φ(t_i, t_{i-1})||₂ / |t_{i+1} - t_{i-1}| (one arc at the ends),
/// normalized by the smallest (their Figure 8). `ends` are the arc ends of Level I.
/// @throws InputError if there is not one arc end per arc.
VecX local_lyapunov_weights(const std::vector<PatchPoint>& points, const std::vector<ArcEnd>& ends);

/// Weighted minimum-norm solution of DF dX = -F (York & Howell eq. 37):
///   dX = -W^{-1} DF^T (DF W^{-1} DF^T)^{-1} F,   W = diag(weights), weights > 0.
/// Computed through a complete orthogonal decomposition of DF W^{-1/2}, which also gives the
/// weighted least-squares minimum-norm answer when DF has fewer columns than rows or is rank
/// deficient. @throws InputError on a size mismatch or a non-positive weight.
VecX weighted_minimum_norm_step(const MatX& df, const VecX& f, const VecX& weights);

/// Level II partials of one coast arc p -> f with STM Phi(t_f, t_p) = [A B; C D]
/// (Marchand, Howell & Wilson 2007; Scarritt, Marchand & Weeks eq. 20 with a coast arc;
/// York & Howell eq. 26, 30 with zero burn):
///   dv_p^+/dr_p = -B^-1 A,            dv_p^+/dt_p = B^-1 A v_p^+ + a_p^+,
///   dv_p^+/dr_f =  B^-1,              dv_p^+/dt_f = -B^-1 v_f^-,
///   dv_f^-/dr_p =  C - D B^-1 A,      dv_f^-/dt_p = -(C - D B^-1 A) v_p^+,
///   dv_f^-/dr_f =  D B^-1,            dv_f^-/dt_f = a_f^- - D B^-1 v_f^-.
/// Columns: [r_p (3), t_p, r_f (3), t_f].
struct CoastArcPartials {
  MatN<3, 8> v_plus_start;  ///< d v_p^+ / d(r_p, t_p, r_f, t_f)
  MatN<3, 8> v_minus_end;   ///< d v_f^- / d(r_p, t_p, r_f, t_f)
};
/// @throws NumericalError if B is singular.
CoastArcPartials coast_arc_partials(const Mat6& stm, const Vec3& v_plus_start,
                                    const Vec3& a_plus_start, const Vec3& v_minus_end,
                                    const Vec3& a_minus_end);

}  // namespace targetkit::targeting
