#include "targetkit/targeting/optimization/ipopt_trajectory_optimizer.hpp"

#include <fmt/format.h>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/core/result.hpp"

namespace targetkit::targeting {

void DampedBfgs::update(const VecX& at, double sigma, const VecX& grad, const MatX& jac,
                        const VecX& lambda, double b0) {
  const auto n = at.size();
  if (b.rows() != n) b = b0 * MatX::Identity(n, n);
  if (x.size() == n && x != at) {
    const VecX s = at - x;
    const VecX y = sigma * (grad - gradient) + (jac - jacobian).transpose() * lambda;
    const VecX bs = b * s;
    const double sbs = s.dot(bs);
    const double sy = s.dot(y);
    if (sbs > 0.0) {
      const double theta = sy >= 0.2 * sbs ? 1.0 : 0.8 * sbs / (sbs - sy);
      const VecX r = theta * y + (1.0 - theta) * bs;
      const double sr = s.dot(r);
      if (sr > 0.0) b += r * r.transpose() / sr - bs * bs.transpose() / sbs;
    }
  }
  x = at;
  gradient = grad;
  jacobian = jac;
}

StationarityCertificate least_squares_stationarity(const VecX& gradient, const MatX& jacobian,
                                                   const std::vector<int>& rows,
                                                   const std::vector<int>& sense,
                                                   const VecX& weights) {
  StationarityCertificate out;
  out.multipliers = VecX::Zero(jacobian.rows());
  std::vector<int> active = rows;
  const VecX wg = weights.cwiseProduct(gradient);
  for (;;) {
    MatX a(jacobian.cols(), static_cast<Eigen::Index>(active.size()));
    for (std::size_t k = 0; k < active.size(); ++k) {
      a.col(static_cast<Eigen::Index>(k)) =
          weights.cwiseProduct(jacobian.row(active[k]).transpose());
    }
    const VecX lambda = active.empty() ? VecX() : VecX(a.colPivHouseholderQr().solve(-wg));
    std::vector<int> keep;
    for (std::size_t k = 0; k < active.size(); ++k) {
      const int s = sense[static_cast<std::size_t>(active[k])];
      if (s * lambda[static_cast<Eigen::Index>(k)] >= 0.0) keep.push_back(active[k]);
    }
    if (keep.size() == active.size()) {
      out.multipliers.setZero();
      for (std::size_t k = 0; k < active.size(); ++k) {
        out.multipliers[active[k]] = lambda[static_cast<Eigen::Index>(k)];
      }
      out.dual_infeasibility = active.empty() ? wg.lpNorm<Eigen::Infinity>()
                                              : (wg + a * lambda).lpNorm<Eigen::Infinity>();
      return out;
    }
    out.dropped_rows += static_cast<int>(active.size() - keep.size());
    active = std::move(keep);
  }
}

namespace {

constexpr double kInf = 2e19;

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
      return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level:
      return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected:
      return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates:
      return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop:
      return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found:
      return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded:
      return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed:
      return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation:
      return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded:
      return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom:
      return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition:
      return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option:
      return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected:
      return "Invalid_Number_Detected";
    default:
      return "Internal_Error";
  }
}

class TargeterTnlp final : public Ipopt::TNLP {
 public:
  TargeterTnlp(const TargeterNlp& nlp, std::vector<IterationRecord>& history, bool dense_hessian,
               double initial_value)
      : nlp_(nlp), history_(history), dense_(dense_hessian), initial_value_(initial_value) {}

  // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): Ipopt::TNLP's signature
  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = nlp_.variables();
    m = nlp_.constraints();
    nnz_jac = static_cast<Ipopt::Index>(nlp_.jacobian_structure().size());
    nnz_h = dense_ ? n * (n + 1) / 2 : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                       Ipopt::Number* gl, Ipopt::Number* gu) override {
    VecX lo, hi;
    nlp_.variable_bounds(lo, hi, kInf);
    std::copy(lo.data(), lo.data() + n, xl);
    std::copy(hi.data(), hi.data() + n, xu);
    nlp_.constraint_bounds(lo, hi, kInf);
    for (Ipopt::Index i = 0; i < m; ++i) {
      gl[i] = lo[i];
      gu[i] = hi[i];
    }
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*,
                          Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override {
    if (init_x) std::copy(nlp_.start().data(), nlp_.start().data() + n, x);
    return true;
  }
  bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    const auto& e = at(n, x);
    if (e.ok) f = e.objective;
    return e.ok;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override {
    const auto& e = at(n, x);
    if (e.ok) std::copy(e.gradient.data(), e.gradient.data() + n, g);
    return e.ok;
  }
  bool eval_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m,
              Ipopt::Number* g) override {
    const auto& e = at(n, x);
    if (e.ok) std::copy(e.g.data(), e.g.data() + m, g);
    return e.ok;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index,
                  Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* vals) override {
    const auto& s = nlp_.jacobian_structure();
    if (vals == nullptr) {
      for (std::size_t k = 0; k < s.size(); ++k) {
        rows[k] = s[k].first;
        cols[k] = s[k].second;
      }
      return true;
    }
    const auto& e = at(n, x);
    if (!e.ok) return false;
    for (std::size_t k = 0; k < s.size(); ++k) vals[k] = e.jacobian(s[k].first, s[k].second);
    // Ipopt asks for the Jacobian at the iterates it accepts: the last of them is the fallback
    // when it ends at a trial point where Level I fails. Kept whole: Level I from another warm
    // start need not converge there again.
    accepted_ = e;
    return true;
  }
  // The dense quasi-Newton Hessian (TrajectoryOptimizationOptions::dense_hessian): a damped
  // BFGS matrix of the Lagrangian (DampedBfgs), updated whenever Ipopt asks at a new x. Ipopt's
  // restoration phase asks for the constraints' part alone (obj_factor 0), whose curvature is
  // another matrix: it has one of its own, so that neither spoils the other, and each learns
  // only from pairs inside its own phase.
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number obj_factor,
              Ipopt::Index m, const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows,
              Ipopt::Index* cols, Ipopt::Number* vals) override {
    if (vals == nullptr) {
      Ipopt::Index k = 0;
      for (Ipopt::Index i = 0; i < n; ++i) {
        for (Ipopt::Index j = 0; j <= i; ++j, ++k) {
          rows[k] = i;
          cols[k] = j;
        }
      }
      return true;
    }
    const auto& e = at(n, x);
    if (!e.ok) return false;
    const bool restoration = obj_factor == 0.0;
    DampedBfgs& q = restoration ? restoration_ : lagrangian_;
    // No secant pair spans the other phase: its step is the other phase's work, and its
    // multipliers are not this phase's (after a restoration the pair from the last iterate
    // before it took the main-engine benchmark's steps to 1e11 units).
    if (restoration != in_restoration_) q.x.resize(0);
    in_restoration_ = restoration;
    q.update(Eigen::Map<const VecX>(x, n), obj_factor, e.gradient, e.jacobian,
             Eigen::Map<const VecX>(lambda, m), initial_value_);
    Ipopt::Index k = 0;
    for (Ipopt::Index i = 0; i < n; ++i) {
      for (Ipopt::Index j = 0; j <= i; ++j, ++k) vals[k] = q.b(i, j);
    }
    return true;
  }
  // NOLINTNEXTLINE(bugprone-easily-swappable-parameters): Ipopt::TNLP's signature
  bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number obj,
                             Ipopt::Number inf_pr, Ipopt::Number inf_du, Ipopt::Number mu,
                             Ipopt::Number d_norm, Ipopt::Number, Ipopt::Number,
                             Ipopt::Number alpha_pr, Ipopt::Index ls_trials,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    IterationRecord r;
    r.iteration = iter;
    r.constraint_norm = inf_pr;
    r.step_norm = d_norm;
    r.note = mode == Ipopt::RestorationPhaseMode ? "restoration" : "";
    r.values = {{"objective", obj},
                {"dual_infeasibility", inf_du},
                {"barrier_mu", mu},
                {"step_fraction", alpha_pr},
                {"line_search_trials", ls_trials}};
    history_.push_back(r);
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x,
                         const Ipopt::Number* z_l, const Ipopt::Number* z_u, Ipopt::Index m,
                         const Ipopt::Number*, const Ipopt::Number* lambda, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_ = Eigen::Map<const VecX>(x, n);
    lambda_ = Eigen::Map<const VecX>(lambda, m);
    // Bound multipliers (zero where a variable has no bound).
    bound_ = Eigen::Map<const VecX>(z_u, n) - Eigen::Map<const VecX>(z_l, n);
  }
  [[nodiscard]] const VecX& x() const { return x_; }
  [[nodiscard]] const VecX& lambda() const { return lambda_; }
  [[nodiscard]] const VecX& bound_multipliers() const { return bound_; }
  /// The evaluation at the last iterate whose Jacobian Ipopt asked for (not ok before the first).
  [[nodiscard]] const TargeterNlp::Evaluation& last_accepted() const { return accepted_; }

 private:
  const TargeterNlp::Evaluation& at(Ipopt::Index n, const Ipopt::Number* x) {
    return nlp_.evaluate(Eigen::Map<const VecX>(x, n));
  }
  const TargeterNlp& nlp_;
  std::vector<IterationRecord>& history_;
  bool dense_ = false;
  double initial_value_ = 1.0;
  DampedBfgs lagrangian_, restoration_;
  bool in_restoration_ = false;  ///< the phase of the last Hessian asked for
  VecX x_, lambda_, bound_;
  TargeterNlp::Evaluation accepted_;
};

}  // namespace

std::string least_squares_note(const TrajectoryOptimizationResult& r) {
  if (!r.least_squares_multipliers) return {};
  return fmt::format(
      " with least-squares multipliers (Ipopt stopped at its acceptable level, its own "
      "multipliers at {:.2e})",
      r.ipopt_dual_infeasibility);
}

namespace {

// The message of a converged optimization of `solves` Ipopt solves (totals in `r`).
std::string converged_message(const TrajectoryOptimizationResult& r, int solves) {
  return fmt::format(
      "optimized in {}{}: {} {:.4f} -> {:.4f}, dual infeasibility {:.2e}{}, "
      "constraint violation {:.2e} of the tolerances",
      count_text(r.iterations, "Ipopt iteration"),
      solves > 1 ? fmt::format(" ({} solves)", solves) : std::string(), r.objective_name,
      r.objective_start, r.objective, r.dual_infeasibility, least_squares_note(r),
      r.constraint_violation);
}

// The first-order conditions at evaluation `e` (at x) with the best multipliers on the equality
// rows, the inequality rows at their bound (within `active_tolerance`, rows in tolerance units)
// and the variable bounds reached. Near a solution Ipopt's own multipliers, updated along
// quasi-Newton steps, can leave its dual infeasibility orders of magnitude above what the point
// has (the 49.71 N DRO member: 1.25e-3 kg per variable unit, the iterate unchanged to 1e-6 kg
// over its last 40 iterations). `complementarity`: max |λ_i g_i| over the inequality rows.
StationarityCertificate least_squares_certificate(const TargeterNlp& nlp,
                                                  const TargeterNlp::Evaluation& e, const VecX& x,
                                                  double active_tolerance,
                                                  double& complementarity) {
  const int m = nlp.constraints();
  VecX lo, hi;
  nlp.variable_bounds(lo, hi, kInf);
  std::vector<int> rows, sense = nlp.row_sense();
  for (int i = 0; i < m; ++i) {
    if (sense[static_cast<std::size_t>(i)] == 0 || std::abs(e.g[i]) <= active_tolerance) {
      rows.push_back(i);
    }
  }
  // A bound reached is a row of its own: +1 at an upper bound, -1 at a lower one.
  std::vector<std::pair<int, int>> bounds;
  for (int j = 0; j < nlp.variables(); ++j) {
    if (hi[j] < kInf && x[j] >= hi[j] - 1e-9 * std::max(1.0, std::abs(hi[j]))) {
      bounds.emplace_back(j, 1);
    } else if (lo[j] > -kInf && x[j] <= lo[j] + 1e-9 * std::max(1.0, std::abs(lo[j]))) {
      bounds.emplace_back(j, -1);
    }
  }
  MatX jac = MatX::Zero(m + static_cast<Eigen::Index>(bounds.size()), nlp.variables());
  jac.topRows(m) = e.jacobian;
  for (std::size_t k = 0; k < bounds.size(); ++k) {
    const int row = m + static_cast<int>(k);
    jac(row, bounds[k].first) = 1.0;
    rows.push_back(row);
    sense.push_back(bounds[k].second);
  }
  StationarityCertificate c =
      least_squares_stationarity(e.gradient, jac, rows, sense, nlp.base_unit_factors());
  complementarity = 0.0;
  for (int i = 0; i < m; ++i) {
    if (sense[static_cast<std::size_t>(i)] != 0) {
      complementarity = std::max(complementarity, std::abs(c.multipliers[i] * e.g[i]));
    }
  }
  return c;
}

TrajectoryOptimizationResult solve_once(const TwoLevelTargeter& targeter,
                                        const std::vector<PatchPoint>& start,
                                        const TrajectoryOptimizationOptions& options) {
  const TargeterNlp nlp(targeter, start, options);
  TrajectoryOptimizationResult out;
  out.objective_name =
      options.objective == OptimizationObjective::DeltaVSum ? "delta_v_sum_mps" : "propellant_kg";
  out.variables = nlp.variables();
  out.constraint_rows = nlp.constraints();
  out.jacobian_nonzeros = static_cast<int>(nlp.jacobian_structure().size());
  out.objective_start = nlp.objective_of(start);

  std::vector<IterationRecord> history;
  Ipopt::SmartPtr<TargeterTnlp> tnlp =
      new TargeterTnlp(nlp, history, options.dense_hessian, options.hessian_initial_value);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  auto opt = app->Options();
  opt->SetIntegerValue("print_level", 0);
  opt->SetStringValue("sb", "yes");
  // The dense Hessian goes to Ipopt as an exact one (it never sees second derivatives of ours).
  opt->SetStringValue("hessian_approximation", options.dense_hessian ? "exact" : "limited-memory");
  opt->SetIntegerValue("limited_memory_max_history", options.hessian_memory);
  opt->SetNumericValue("tol", options.tolerance);
  opt->SetNumericValue("constr_viol_tol", options.constraint_tolerance);
  // dual_tolerance is per base unit (position_scale, time_scale); in Ipopt's variables it is
  // never looser than that.
  const double largest_factor = nlp.base_unit_factors().maxCoeff();
  opt->SetNumericValue("dual_inf_tol", options.dual_tolerance / std::max(1.0, largest_factor));
  opt->SetIntegerValue("max_iter", options.max_iterations);
  opt->SetStringValue("mu_strategy", "adaptive");
  // A constant initial L-BFGS matrix: the default (s'y/s's) took a 12,000 km first step on the
  // Orion case and never recovered from the restoration phase.
  opt->SetStringValue("limited_memory_initialization", "constant");
  opt->SetNumericValue("limited_memory_init_val", options.hessian_initial_value);
  // Start where asked: the default push into the bounds' interior (1 % of a bound interval)
  // moves an epoch near its bound by minutes at a fixed position, where Level I fails.
  opt->SetNumericValue("bound_push", 1e-8);
  opt->SetNumericValue("bound_frac", 1e-8);
  if (options.max_cpu_time_s > 0.0) opt->SetNumericValue("max_cpu_time", options.max_cpu_time_s);
  // No options file: an ipopt.opt in the working directory would silently change the solve.
  Ipopt::ApplicationReturnStatus st = app->Initialize("");
  if (st == Ipopt::Solve_Succeeded) st = app->OptimizeTNLP(tnlp);
  out.ipopt_status = status_name(st);
  // Without statistics (an exit on an evaluation error) the iterations are those recorded.
  out.iterations = Ipopt::IsValid(app->Statistics())
                       ? app->Statistics()->IterationCount()
                       : std::max(0, static_cast<int>(history.size()) - 1);
  out.evaluations = nlp.evaluation_count();
  out.failed_evaluations = nlp.failed_evaluation_count();
  auto& res = out.solved.result;
  const bool ipopt_ok = st == Ipopt::Solve_Succeeded;
  if (tnlp->x().size() != nlp.variables()) {
    res.status = SolveStatus::NotConverged;
    res.message = fmt::format("optimization: Ipopt returned {} without a point", out.ipopt_status);
    res.history = history;
    out.status = res.status;
    out.message = res.message;
    return out;
  }
  const auto* end = &nlp.evaluate(tnlp->x());
  std::string fallback;
  if (!end->ok && tnlp->last_accepted().ok) {
    // Ipopt ended at a trial point where Level I fails: its last accepted iterate instead
    // (not an optimum; the status below says so).
    fallback = fmt::format(
        "; Ipopt ended at a point where {}, so its last accepted iterate is "
        "reported",
        end->message);
    end = &tnlp->last_accepted();
    out.last_accepted_iterate = true;
  }
  const auto& e = *end;
  if (!e.ok) {
    res.status = SolveStatus::NotConverged;
    res.message = fmt::format("optimization: Ipopt returned {} at a point where {}",
                              out.ipopt_status, e.message);
    res.history = history;
    out.status = res.status;
    out.message = res.message;
    return out;
  }
  // Certificates, recomputed at the answer from the same derivatives Ipopt used.
  out.multipliers.assign(tnlp->lambda().data(), tnlp->lambda().data() + tnlp->lambda().size());
  const VecX lagrangian =
      e.gradient + e.jacobian.transpose() * tnlp->lambda() + tnlp->bound_multipliers();
  out.dual_infeasibility =
      lagrangian.cwiseProduct(nlp.base_unit_factors()).lpNorm<Eigen::Infinity>();
  out.ipopt_dual_infeasibility = out.dual_infeasibility;
  for (int i = 0; i < nlp.constraints(); ++i) {
    const int s = nlp.row_sense()[static_cast<std::size_t>(i)];
    const double g = e.g[i];
    const double viol = s == 0 ? std::abs(g) : std::max(0.0, s * g);
    out.constraint_violation = std::max(out.constraint_violation, viol);
    if (s != 0) {
      out.complementarity = std::max(out.complementarity, std::abs(tnlp->lambda()[i] * g));
    }
  }
  out.objective = e.objective;
  // Ipopt at its acceptable level: the certificates again with least-squares multipliers
  // (least_squares_certificate); if they meet the tolerances the answer counts as converged.
  bool certified = false;
  if (st == Ipopt::Solved_To_Acceptable_Level && !out.last_accepted_iterate &&
      out.constraint_violation <= options.constraint_tolerance) {
    double complementarity = 0.0;
    const StationarityCertificate c =
        least_squares_certificate(nlp, e, tnlp->x(), options.constraint_tolerance, complementarity);
    if (c.dual_infeasibility <= options.dual_tolerance) {
      certified = true;
      out.dual_infeasibility = c.dual_infeasibility;
      out.complementarity = complementarity;
      out.least_squares_multipliers = true;
      out.multipliers.assign(c.multipliers.data(), c.multipliers.data() + nlp.constraints());
    }
  }
  // The targeter's own check of the answer (its tolerances, its records).
  out.solved = targeter.solve(nlp.with_start_flags(e.points));
  res.history = history;
  const int check_iterations = res.iterations;
  res.iterations = out.iterations;
  out.objective = nlp.objective_of(out.solved.points);
  const bool feasible = res.status == SolveStatus::Converged && check_iterations == 0;
  if ((ipopt_ok || certified) && feasible) {
    res.status = SolveStatus::Converged;
    res.message = converged_message(out, 1);
  } else {
    res.status = SolveStatus::NotConverged;
    res.message =
        !ipopt_ok ? fmt::format(
                        "optimization did not converge: Ipopt {} after {} "
                        "(dual infeasibility {:.2e}, constraint violation {:.2e})",
                        out.ipopt_status, count_text(out.iterations, "iteration"),
                        out.dual_infeasibility, out.constraint_violation)
                  : fmt::format(
                        "optimization: Ipopt {} but the targeter's check of the answer "
                        "needed {}: {}",
                        out.ipopt_status, count_text(check_iterations, "iteration"), res.message);
    res.message += fallback;
  }
  out.status = res.status;
  out.message = res.message;
  return out;
}

}  // namespace

TrajectoryOptimizationResult optimize_trajectory(const TwoLevelTargeter& targeter,
                                                 const std::vector<PatchPoint>& start,
                                                 const TrajectoryOptimizationOptions& options) {
  // Smoothing continuation: one solve per ε, each from the targeter's re-convergence of the
  // last answer.
  std::vector<double> eps = options.smoothing;
  if (eps.empty()) eps.push_back(0.0);
  std::vector<TrajectoryOptimizationStage> stages;
  auto one = [&](const std::vector<PatchPoint>& from, double e) {
    TrajectoryOptimizationOptions o = options;
    o.smoothing = {e};
    TrajectoryOptimizationResult r = solve_once(targeter, from, o);
    stages.push_back({e, r.ipopt_status, r.iterations, r.objective, r.dual_infeasibility,
                      r.constraint_violation});
    return r;
  };
  TrajectoryOptimizationResult out = one(start, eps.front());
  const double first_objective = out.objective_start;
  std::vector<IterationRecord> history = out.solved.result.history;
  int iterations = out.iterations, evaluations = out.evaluations, failed = out.failed_evaluations;
  auto append = [&](const TrajectoryOptimizationResult& next) {
    for (auto h : next.solved.result.history) {
      h.iteration += iterations;
      history.push_back(h);
    }
    iterations += next.iterations;
    evaluations += next.evaluations;
    failed += next.failed_evaluations;
  };
  // Counts a further solve and takes its answer; false (the last answer kept) when it ended
  // without a point to go on from.
  auto adopt = [&](TrajectoryOptimizationResult& next) {
    append(next);
    if (next.solved.points.empty()) return false;
    out = std::move(next);
    return true;
  };
  for (std::size_t k = 1; k < eps.size(); ++k) {
    if (out.solved.points.empty()) break;
    TrajectoryOptimizationResult next;
    try {
      next = one(out.solved.points, eps[k]);
    } catch (const InputError&) {
      break;  // Level I fails at the new start
    }
    if (!adopt(next)) break;
  }
  // An answer with a maneuver epoch on its bound (held coast neighbours) is re-spread and
  // solved again.
  auto on_bound = [&](const std::vector<PatchPoint>& pts) {
    if (!options.fix_coast_epochs || !(options.epoch_separation > 0.0)) return false;
    for (std::size_t i = 1; i < pts.size(); ++i) {
      if (!(pts[i].maneuver || pts[i].burn) || !pts[i].free_epoch) continue;
      const bool near_prev = !pts[i - 1].maneuver && !pts[i - 1].burn &&
                             pts[i].t - pts[i - 1].t < 1.5 * options.epoch_separation;
      const bool near_next = i + 1 < pts.size() && !pts[i + 1].maneuver && !pts[i + 1].burn &&
                             pts[i + 1].t - pts[i].t < 1.5 * options.epoch_separation;
      if (near_prev || near_next) return true;
    }
    return false;
  };
  for (int r = 0;
       r < options.respreads && !out.solved.points.empty() && on_bound(out.solved.points); ++r) {
    TrajectoryOptimizationResult next;
    try {
      next = one(respread_coast_points(targeter.propagator(), out.solved.points), eps.back());
    } catch (const Error&) {
      break;  // a propagation or Level I fails at the re-spread points
    }
    if (!adopt(next)) break;
  }
  for (int r = 0; r < options.restarts && out.ipopt_status != "Solve_Succeeded" &&
                  !out.least_squares_multipliers;
       ++r) {
    // A restart needs a Level-I-converged, targeter-feasible point: the targeter's check of the
    // last iterate.
    if (out.solved.points.empty() || out.solved.result.constraints.empty()) break;
    bool met = true;
    for (const auto& c : out.solved.result.constraints) met = met && c.satisfied;
    if (!met) break;
    TrajectoryOptimizationResult next;
    try {
      next = one(out.solved.points, eps.back());
    } catch (const InputError&) {
      break;  // Level I fails at the restart point
    }
    if (!adopt(next)) break;
  }
  out.objective_start = first_objective;
  out.iterations = iterations;
  out.evaluations = evaluations;
  out.failed_evaluations = failed;
  out.solved.result.history = std::move(history);
  out.solved.result.iterations = iterations;
  // The messages so far are the last solve's: of several, say the whole optimization's.
  const int solves = static_cast<int>(stages.size());
  if (solves > 1) {
    out.message = out.status == SolveStatus::Converged
                      ? converged_message(out, solves)
                      : fmt::format(
                            "after {} Ipopt solves ({} in all, {} {:.4f} -> "
                            "{:.4f}), the last: {}",
                            solves, count_text(iterations, "iteration"), out.objective_name,
                            first_objective, out.objective, out.message);
    out.solved.result.message = out.message;
  }
  out.stages = std::move(stages);
  return out;
}

}  // namespace targetkit::targeting
