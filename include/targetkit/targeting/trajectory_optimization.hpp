#pragma once
/// @file Optimization on the two-level targeter's own discretization (no NLP solver here; the
/// Ipopt driver is in targeting/optimization/). The variables are the targeter's Level II design
/// X_II without its slacks: the free patch-point positions and epochs. At every value of X_II
/// Level I is re-converged (impulsive: the outgoing velocities; finite: the burn directions and
/// durations), so the constraints are the Level II rows F(X_II) (velocity continuity and every
/// targeter constraint), their Jacobian is the targeter's DF = U V from the analytic STMs and
/// constraint partials, and the objective (ΣΔV or propellant) is differentiated by the same
/// chain (its row of U times V). A slack row F = g + s ψ² (s = ±1 times a positive factor)
/// becomes the inequality s g <= 0 at ψ = 0.
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace targetkit::targeting {

/// What is minimized.
enum class OptimizationObjective {
  DeltaVSum,   ///< Σ|ΔV| of the impulses plus Σ c ln(m/(m - ṁΔt)) of the burns [m/s]
  Propellant,  ///< m_0 - m_{N-1}^- [kg]
};

/// Settings of the optimizer (scenario block `optimization:`, docs/methods-optimization.md).
struct TrajectoryOptimizationOptions {
  OptimizationObjective objective = OptimizationObjective::DeltaVSum;
  int max_iterations = 300;  ///< Ipopt iterations
  double tolerance = 1e-8;   ///< Ipopt `tol` (overall NLP error, scaled)
  /// Largest |F_i| / tol_i (targeter tolerance of row i) accepted at the answer.
  double constraint_tolerance = 0.1;
  /// Largest dual infeasibility ‖∇f + Jᵀλ‖∞ accepted at the answer, in objective units per
  /// optimizer variable unit (m/s per km and per s for ΣΔV).
  double dual_tolerance = 1e-6;
  double position_scale = 1000.0;  ///< one optimizer variable unit of a position [m]
  double time_scale = 1.0;         ///< one optimizer variable unit of an epoch [s]
  /// Divide each patch point's units by the square root of its local-Lyapunov-exponent weight
  /// (York & Howell eqs. 39-41, as the targeter's LLE weighting): fast, sensitive points (low
  /// lunar orbit) get small units, slow ones (an apoapsis) large ones.
  bool lyapunov_scaling = false;
  int hessian_memory = 50;  ///< limited-memory (L-BFGS) Hessian pairs
  /// Initial L-BFGS Hessian σ I (objective units per variable unit squared).
  double hessian_initial_value = 10.0;
  double max_cpu_time_s = 0.0;  ///< 0: no limit
  /// Level I position tolerance inside the optimization [m]. Not below the integrator's noise
  /// floor on the longest arc (Orion: a few 1e-4 m over the 3-day return), where Level I's line
  /// search stops without a decrease.
  double level1_position_tolerance = 1e-3;
  /// Lowest altitude above the Moon's mean radius [m] that the TEI chain's optimization
  /// (optimize_tei) allows: an ArcMinimumAltitude row on every free arc (coast or burn) near the
  /// Moon, and the re-flight's closest approach is checked against it. The targeter's answer stays
  /// near its guess and needs no such row; an optimizer left without it takes the flyby under the
  /// lunar surface.
  double min_lunar_altitude = 90e3;
  /// Successive solves: up to this many fresh Ipopt solves (new L-BFGS memory and barrier), each
  /// from the targeter's re-convergence of the previous solve's last iterate when every targeter
  /// constraint is met there; each runs up to max_iterations.
  int restarts = 0;
  /// Hold the epoch of every coast point (neither a maneuver nor a burn, nor the last point).
  /// Sliding a coast point along its trajectory changes no constraint and not the objective: at
  /// a feasible point each such epoch is an exact null direction of the NLP (the targeter's
  /// minimum-norm Level II update copes with it, a Newton-type optimizer does not).
  bool fix_coast_epochs = false;
  /// Hold the epoch of every point between two whole-arc thrust arcs (a junction inside a run
  /// of thrust arcs). Sliding such a point along its trajectory only moves where the
  /// piecewise-constant controls switch: a near-null direction of the NLP along which a
  /// quasi-Newton method crawls (the low-thrust DRO members are made of such runs).
  bool fix_thrust_junction_epochs = false;
  /// With fix_coast_epochs: each free maneuver or burn epoch bounded to
  /// [t_prev + s, t_next - s] by the (held) epochs of its neighbours [s]; 0: no bounds.
  double epoch_separation = 0.0;
  /// Smoothed impulsive objective Σ(√(|ΔV_k|² + ε²) − ε), solved in turn for each ε of this
  /// list [m/s] (each solve warm-started from the last), then for the exact Σ|ΔV| only if the
  /// last ε is 0. Empty: the exact Σ|ΔV| (ε = 0). Burn terms are never smoothed.
  std::vector<double> smoothing;
  /// With fix_coast_epochs and epoch_separation: when a maneuver epoch ends within
  /// 1.5 epoch_separation of a held neighbour (at or near its bound), re-spread the coast points
  /// (respread_coast_points) and solve again, up to this many times.
  int respreads = 0;
  /// Eliminate the positions of the pure coast points (no impulse, no burn, all three
  /// components free) with their velocity-continuity rows: inside every evaluation a Newton
  /// solve on those rows (the other design columns held) closes the coast chains, and the
  /// implicit-function theorem (S = -J_ED^-1 J_EI from the same DF) gives the reduced gradient
  /// and Jacobian. The optimizer then sees the maneuver, burn and end points only, on the
  /// continuity manifold of the coasts.
  bool condense_coast_points = false;
  /// With condense_coast_points: the Newton solve of the eliminated rows stops at this fraction
  /// of their targeter tolerances. Its residual is the evaluation's noise (a coast point of a
  /// day-long arc moves by ~1 m per 1e-5 m/s of continuity residual).
  double condensation_tolerance = 1e-2;
  /// Variable units from the curvature of the impulsive terms Σ|ΔV_k| at the start (first
  /// derivatives only: H ≈ Σ J_kᵀ (I − û_k û_kᵀ) J_k / |ΔV_k|): each free column's unit is
  /// 1/√H_jj, where the objective curves by one objective unit per unit².
  bool curvature_scaling = false;
  /// Hessian of the Lagrangian given to Ipopt (scenario key `hessian`): false, Ipopt's own
  /// limited-memory BFGS (hessian_memory pairs through a low-rank update of its KKT system);
  /// true, a dense Powell-damped BFGS matrix of all the pairs, passed to Ipopt as the Hessian,
  /// with a second one for Ipopt's restoration phase (docs/methods-optimization.md, "Dense
  /// quasi-Newton Hessian"). Both start from hessian_initial_value times the identity. Meant for
  /// the condensed problems, whose few variables make a dense matrix cheap.
  bool dense_hessian = false;
};

/// The objective of a Level-I-converged point set: Σ|ΔV| and the burns' rocket-equation ΔV
/// (DeltaVSumLimit::delta_v_sum) or the propellant used (PropellantBudget::used).
[[nodiscard]] double optimization_objective(OptimizationObjective objective,
                                            const std::vector<PatchPoint>& points);

/// The coast points between consecutive anchors (the first and last points, maneuvers, burns,
/// held epochs) moved to equally spaced epochs between their anchors, each state propagated
/// from the latest original point at or before its new epoch, with its burn if it has one (so the
/// points stay on the Level-I-converged trajectory, up to its continuity residuals). Runs that
/// start with a thrust arc, or whose first new epoch would fall inside the burn that starts the
/// run, or with a held position component, are left as they are. @throws NumericalError if a
/// propagation fails.
std::vector<PatchPoint> respread_coast_points(const ArcPropagator& propagator,
                                              const std::vector<PatchPoint>& points);

/// The NLP seen by the solver: scaled variables x_j = (X_II_j - origin_j) / scale_j (origin: the
/// start's epoch for an epoch column, 0 for a position), scaled constraints
/// g_i = F_i / tol_i, objective in its own units. Evaluations are cached on x; the Level I
/// warm start is the last successful evaluation.
class TargeterNlp {
 public:
  /// @param targeter the problem (its propagator, options and constraints); a copy with the
  /// Level I tolerance of `options` is used for the evaluations.
  /// @param start Level-I-converged patch points (e.g. the targeter's answer).
  /// @throws InputError if the start's Level I does not converge or an option is out of range.
  TargeterNlp(const TwoLevelTargeter& targeter, std::vector<PatchPoint> start,
              const TrajectoryOptimizationOptions& options);

  [[nodiscard]] int variables() const { return n_; }
  [[nodiscard]] int constraints() const { return m_; }
  /// Scaled start x_0.
  [[nodiscard]] const VecX& start() const { return x0_; }
  /// Bounds of the scaled constraints: [0, 0] for an equality, [-inf, 0] or [0, inf] for a
  /// slack row. `infinity` is the value standing for an unbounded side.
  void constraint_bounds(VecX& lower, VecX& upper, double infinity) const;
  [[nodiscard]] const std::vector<std::string>& row_names() const { return row_names_; }
  /// +1 (s g <= 0 with s = 1), -1, or 0 (equality) per row.
  [[nodiscard]] const std::vector<int>& row_sense() const { return sense_; }
  /// Scale of each variable (x = (X_II - origin) / scale).
  [[nodiscard]] const VecX& variable_scales() const { return out_scale_; }
  /// Per variable: its base unit (position_scale or time_scale) over its scale, so that a
  /// derivative per variable unit times this is the derivative per base unit (1 unless
  /// lyapunov_scaling or curvature_scaling changed the units).
  [[nodiscard]] const VecX& base_unit_factors() const { return base_factor_; }
  /// The solver variable of patch point `point`'s epoch, or -1 when that epoch is held or
  /// eliminated by condensation.
  [[nodiscard]] int epoch_variable(int point) const;
  /// Number of design columns eliminated by condense_coast_points (0 without it).
  [[nodiscard]] int condensed_variables() const { return static_cast<int>(dep_.size()); }
  /// Scaled variable bounds (±infinity where unbounded; epoch_separation).
  void variable_bounds(VecX& lower, VecX& upper, double infinity) const;
  /// Smoothing ε of the impulsive terms of the objective [m/s] (0: exact Σ|ΔV|).
  void set_smoothing(double epsilon);
  [[nodiscard]] double smoothing() const { return epsilon_; }
  /// The points of an evaluation with the epoch flags of the caller's start restored.
  [[nodiscard]] std::vector<PatchPoint> with_start_flags(std::vector<PatchPoint> points) const;

  /// Everything at one x.
  struct Evaluation {
    bool ok = false;
    std::string message;  ///< why not ok (Level I failure, epochs out of order, ...)
    double objective = 0.0;
    VecX gradient;  ///< d objective / dx
    VecX g;         ///< scaled constraints
    MatX jacobian;  ///< dg/dx (dense; jacobian_structure() lists the nonzeros)
    std::vector<PatchPoint> points;
    std::vector<ArcEnd> ends;
    /// With condensation: the design columns evaluated (solver units) and the derivatives of
    /// Level I's solution with respect to them (from V), from which Level I's next start is
    /// predicted: rows 7k..7k+2 dv⁺_k/dX, 7k+3..7k+5 the burn controls', 7k+6 the burn
    /// duration's (zero at a point without a burn).
    VecX design;
    MatX level1_sensitivity;
    /// A trial of the condensation's Newton: its Level II system with the constraints that
    /// touch only kept rows deferred (their rows of g and the Jacobian not yet written);
    /// completed where the Newton stops.
    std::shared_ptr<Level2System> pending;
  };
  /// Evaluates (Level I, Level II system, objective) at x, or returns the cached evaluation.
  const Evaluation& evaluate(const VecX& x) const;
  /// Nonzero entries (row, column) of the Jacobian, from the analytic pattern at the start:
  /// the entries of DF that are nonzero there (exact zeros of U V are structural).
  [[nodiscard]] const std::vector<std::pair<int, int>>& jacobian_structure() const {
    return structure_;
  }
  /// Objective of a Level-I-converged point set (ΣΔV or propagant, per the options).
  [[nodiscard]] double objective_of(const std::vector<PatchPoint>& points) const;
  /// The targeter used for the evaluations (tight Level I).
  [[nodiscard]] const TwoLevelTargeter& targeter() const { return *targeter_; }
  /// Number of evaluations that ran Level I, and of those that failed.
  [[nodiscard]] int evaluation_count() const { return evaluations_; }
  [[nodiscard]] int failed_evaluation_count() const { return failures_; }

 private:
  /// Newton on the eliminated rows: at most this many steps, each halved at most this many times.
  static constexpr int kCondensationIterations = 6;
  static constexpr int kCondensationHalvings = 3;
  std::shared_ptr<TwoLevelTargeter> targeter_;
  TrajectoryOptimizationOptions options_;
  Level2Layout layout_;  ///< of the start (the design columns do not change)
  int n_ = 0, m_ = 0, slack_count_ = 0;
  int nd_ = 0, md_ = 0;  ///< design columns (without slacks) and Level II rows
  VecX x0_, out_scale_;  ///< the solver's variables (the independent design columns)
  VecX base_factor_;     ///< base unit / scale per solver variable
  VecX scale_, origin_;  ///< per design column
  std::vector<std::string> row_names_;
  std::vector<int> sense_;
  VecX row_tol_;  ///< per Level II row
  /// Condensation: independent and dependent design columns, kept and eliminated rows (without
  /// condensation: all columns independent, all rows kept).
  std::vector<int> indep_, dep_, kept_rows_, cont_rows_;
  /// A successful condensed evaluation: x_I, its x_D, S = dx_D/dx_I and its Level-I-converged
  /// points, design and velocity sensitivities (Newton and Level I start from the nearest one).
  struct Anchor {
    VecX xi, xd;
    MatX s;
    Evaluation start;  ///< points, design and level1_sensitivity only
  };
  static constexpr std::size_t kRecentEvaluations = 4;
  mutable std::vector<Anchor> anchors_;
  mutable std::deque<std::pair<VecX, Evaluation>> recent_;  ///< the last evaluations
  std::vector<std::pair<int, int>> structure_;
  mutable std::vector<PatchPoint> warm_;
  mutable std::optional<VecX> cached_x_;
  mutable Evaluation cached_;
  mutable int evaluations_ = 0, failures_ = 0;
  double epsilon_ = 0.0;  ///< smoothing of the impulsive |ΔV| terms [m/s]
  std::vector<bool>
      held_epoch_;      ///< per point: epoch held by fix_coast_epochs or fix_thrust_junction_epochs
  VecX lower_, upper_;  ///< scaled variable bounds (±inf: none)
  void fill(const VecX& x, Evaluation& e) const;
  /// dg/dx at all design columns: DF (slack columns dropped) with rows over their tolerances and
  /// columns times their scales.
  [[nodiscard]] MatX scaled_jacobian(const MatX& df) const;
  /// S = dx_D/dx_I = -J_ED^-1 J_EI from a scaled design Jacobian (condensation).
  [[nodiscard]] MatX reduction(const MatX& jacobian) const;
  /// Rows of Evaluation::level1_sensitivity per point.
  static constexpr int kLevel1Rows = 7;
  /// Evaluation::level1_sensitivity (solver units) from a Level II system.
  [[nodiscard]] MatX level1_sensitivity(const Level2System& sys) const;
  /// One evaluation at all design columns (no condensation). With `from` (an evaluation with
  /// design and level1_sensitivity), Level I starts from its points with their v⁺ and burns
  /// moved to first order to x; else from the last evaluation's points.
  /// With `defer`, the constraints whose rows are all kept rows are left to complete()
  /// (Evaluation::pending).
  void fill_design(const VecX& x, Evaluation& e, const Evaluation* from = nullptr,
                   bool defer = false) const;
  /// Writes the deferred rows of a pending evaluation; false (with e.message) if they fail.
  bool complete(Evaluation& e) const;
  std::vector<bool> defer_rows_;  ///< per Level II row: not eliminated (condensation)
  /// Newton on the eliminated rows from x_D (updated in place) at fixed x_I, Level I started
  /// from `from`, then from the current iterate; f: the evaluation at the final x_D.
  /// @return the largest eliminated residual (infinity if f failed).
  double newton_condensation(const VecX& x, VecX& xd, Evaluation& f, const Evaluation& from) const;
  void choose_condensation(const std::vector<PatchPoint>& start, const Level2System& sys0,
                           const std::vector<int>& sense);
};

/// One Ipopt solve of an optimization (a smoothing stage or a restart).
struct TrajectoryOptimizationStage {
  double smoothing = 0.0;  ///< ε of the impulsive terms [m/s]
  std::string ipopt_status;
  int iterations = 0;
  double objective = 0.0;  ///< exact objective (Σ|ΔV|, not smoothed) of its answer
  double dual_infeasibility = 0.0;
  double constraint_violation = 0.0;
};

/// Outcome of an optimization (targeting/optimization/ipopt_trajectory_optimizer.hpp).
struct TrajectoryOptimizationResult {
  SolveStatus status = SolveStatus::NotConverged;
  std::string message;
  std::string ipopt_status;  ///< Ipopt's return status by name, e.g. "Solve_Succeeded"
  int iterations = 0;
  int evaluations = 0;         ///< Level I passes
  int failed_evaluations = 0;  ///< of those, Level I failures (Ipopt cut the step)
  double objective_start = 0.0;
  double objective = 0.0;
  std::string objective_name;  ///< "delta_v_sum_mps" or "propellant_kg"
  /// Certificates at the answer, unscaled: dual infeasibility ‖∇f + Jᵀλ‖∞ (objective units
  /// per base unit, position_scale and time_scale: m/s per km and per s by default),
  /// complementarity, and the largest constraint violation |F_i| / tol_i.
  double dual_infeasibility = 0.0;
  double complementarity = 0.0;
  double constraint_violation = 0.0;
  int variables = 0;
  int constraint_rows = 0;
  int jacobian_nonzeros = 0;
  /// Ipopt ended at a trial point where Level I fails: the answer is its last accepted iterate.
  bool last_accepted_iterate = false;
  /// Ipopt stopped at its acceptable level and the certificates above are those of
  /// least-squares multipliers (least_squares_stationarity), which meet the tolerances.
  bool least_squares_multipliers = false;
  /// The dual infeasibility with Ipopt's own multipliers (the same as dual_infeasibility
  /// unless least_squares_multipliers).
  double ipopt_dual_infeasibility = 0.0;
  /// The answer with Level I converged, in targeter form (points, ends, slacks from the
  /// inequality margins), so that reports, re-flights and primer vectors treat it as a
  /// targeter solution; result.history holds one record per Ipopt iteration.
  TargeterResult solved;
  std::vector<double> multipliers;                  ///< λ per constraint row (scaled rows)
  std::vector<TrajectoryOptimizationStage> stages;  ///< the solves, in order (the last: this)
};

}  // namespace targetkit::targeting
