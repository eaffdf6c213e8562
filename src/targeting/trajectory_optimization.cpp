#include "targetkit/targeting/trajectory_optimization.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/targeting/constraints.hpp"

namespace targetkit::targeting {

namespace {

void check_options(const TrajectoryOptimizationOptions& o) {
  auto positive = [](const char* what, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      throw InputError(fmt::format("trajectory optimization: {} must be > 0, got {}", what, v));
    }
  };
  positive("tolerance", o.tolerance);
  positive("constraint_tolerance", o.constraint_tolerance);
  positive("dual_tolerance", o.dual_tolerance);
  positive("position_scale", o.position_scale);
  positive("time_scale", o.time_scale);
  positive("level1_position_tolerance", o.level1_position_tolerance);
  positive("hessian_initial_value", o.hessian_initial_value);
  if (!(o.min_lunar_altitude > -constants::kMoonMeanRadius) ||
      !std::isfinite(o.min_lunar_altitude)) {
    throw InputError(fmt::format(
        "trajectory optimization: min_lunar_altitude must be > -{} m (the Moon's mean radius), "
        "got {}",
        constants::kMoonMeanRadius, o.min_lunar_altitude));
  }
  if (o.max_iterations < 1) {
    throw InputError(fmt::format("trajectory optimization: max_iterations must be >= 1, got {}",
                                 o.max_iterations));
  }
  if (o.hessian_memory < 1) {
    throw InputError(fmt::format("trajectory optimization: hessian_memory must be >= 1, got {}",
                                 o.hessian_memory));
  }
  if (!(o.max_cpu_time_s >= 0.0)) {
    throw InputError(fmt::format("trajectory optimization: max_cpu_time_s must be >= 0, got {}",
                                 o.max_cpu_time_s));
  }
}

}  // namespace

TargeterNlp::TargeterNlp(const TwoLevelTargeter& targeter, std::vector<PatchPoint> start,
                         const TrajectoryOptimizationOptions& options)
    : options_(options) {
  check_options(options);
  TargeterOptions to = targeter.options();
  to.level1.position_tolerance = options.level1_position_tolerance;
  targeter_ = std::make_shared<TwoLevelTargeter>(targeter.propagator_ptr(), to);
  for (const auto& c : targeter.constraints()) targeter_->add_constraint(c);
  const Level1Report l1 = targeter_->level1(start);
  if (!l1.converged) {
    throw InputError("trajectory optimization: Level I does not converge at the start: " +
                     l1.message);
  }
  slack_count_ = static_cast<int>(targeter_->initial_slacks(start).size());
  // Slack rows F = g + s k ψ² (k > 0): the sign of dF/dψ = 2 s k ψ at ψ = 1 gives s (not the
  // difference of F at ψ = 1 and 0, which rounds to zero when |g| >> k).
  const Level2System sys0 = targeter_->level2_system(start, l1.ends, VecX::Zero(slack_count_));
  const Level2System sys1 = targeter_->level2_system(start, l1.ends, VecX::Ones(slack_count_));
  layout_ = sys0.layout;
  n_ = layout_.design_size() - slack_count_;
  m_ = static_cast<int>(sys0.f.size());
  row_names_ = sys0.row_names;
  row_tol_ = sys0.tol;
  sense_.assign(static_cast<std::size_t>(m_), 0);
  for (int i = 0; i < m_; ++i) {
    const double d = sys1.df.row(i).tail(slack_count_).sum();
    if (d != 0.0) sense_[static_cast<std::size_t>(i)] = d > 0.0 ? 1 : -1;
  }
  scale_ = VecX::Ones(n_);
  x0_ = VecX::Zero(n_);
  const VecX lle = options.lyapunov_scaling ? local_lyapunov_weights(start, l1.ends)
                                            : VecX::Ones(layout_.point_count());
  for (int i = 0; i < layout_.point_count(); ++i) {
    const auto& p = start[static_cast<std::size_t>(i)];
    const double f = 1.0 / std::sqrt(lle[i]);
    for (int c = 0; c < 3; ++c) {
      const int j = layout_.design_r(i, c);
      if (j >= 0) {
        scale_[j] = options.position_scale * f;
        x0_[j] = p.r[c] / scale_[j];
      }
    }
    const int j = layout_.design_t(i);
    if (j >= 0) {
      scale_[j] = options.time_scale * f;
      x0_[j] = p.t / scale_[j];
    }
  }
  for (int i = 0; i < m_; ++i) {
    for (int j = 0; j < n_; ++j) {
      if (sys0.df(i, j) != 0.0 || sys1.df(i, j) != 0.0) structure_.emplace_back(i, j);
    }
  }
  warm_ = std::move(start);
}

void TargeterNlp::constraint_bounds(VecX& lower, VecX& upper, double infinity) const {
  lower.resize(m_);
  upper.resize(m_);
  for (int i = 0; i < m_; ++i) {
    const int s = sense_[static_cast<std::size_t>(i)];
    lower[i] = s > 0 ? -infinity : 0.0;
    upper[i] = s < 0 ? infinity : 0.0;
  }
}

double TargeterNlp::objective_of(const std::vector<PatchPoint>& points) const {
  return options_.objective == OptimizationObjective::DeltaVSum
             ? DeltaVSumLimit::delta_v_sum(points)
             : PropellantBudget::used(points);
}

const TargeterNlp::Evaluation& TargeterNlp::evaluate(const VecX& x) const {
  if (cached_x_ && cached_x_->size() == x.size() && *cached_x_ == x) return cached_;
  cached_x_ = x;
  cached_ = Evaluation{};
  fill(x, cached_);
  return cached_;
}

void TargeterNlp::fill(const VecX& x, Evaluation& e) const {
  if (x.size() != n_ || !x.allFinite()) {
    e.message = fmt::format("{} finite variables expected", n_);
    return;
  }
  std::vector<PatchPoint> pts = warm_;
  for (int i = 0; i < layout_.point_count(); ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    for (int c = 0; c < 3; ++c) {
      const int j = layout_.design_r(i, c);
      if (j >= 0) p.r[c] = x[j] * scale_[j];
    }
    const int j = layout_.design_t(i);
    if (j >= 0) p.t = x[j] * scale_[j];
    if (i > 0 && !(p.t > pts[static_cast<std::size_t>(i - 1)].t)) {
      e.message = fmt::format("epochs out of order at patch point {}", p.name);
      return;
    }
  }
  ++evaluations_;
  Level1Report l1;
  Level2System sys;
  try {
    l1 = targeter_->level1(pts);
    if (!l1.converged) {
      ++failures_;
      e.message = l1.message;
      return;
    }
    sys = targeter_->level2_system(pts, l1.ends, VecX::Zero(slack_count_));
  } catch (const NumericalError& err) {
    ++failures_;
    e.message = err.what();
    return;
  } catch (const InputError& err) {  // a burn that no longer fits its arc
    ++failures_;
    e.message = err.what();
    return;
  }
  const auto& lay = sys.layout;
  const MatX v = sys.v.leftCols(n_);
  e.g = sys.f.cwiseQuotient(row_tol_);
  e.jacobian = row_tol_.cwiseInverse().asDiagonal() * sys.df.leftCols(n_) * scale_.asDiagonal();
  if (options_.objective == OptimizationObjective::DeltaVSum) {
    MatX u = MatX::Zero(1, lay.intermediate_size());
    e.objective = DeltaVSumLimit::delta_v_sum_partials(pts, lay, u);
    e.gradient = (u * v).transpose().cwiseProduct(scale_);
  } else {
    e.objective = PropellantBudget::used(pts);
    e.gradient = -v.row(lay.m_minus(lay.point_count() - 1)).transpose().cwiseProduct(scale_);
  }
  if (!std::isfinite(e.objective) || !e.g.allFinite() || !e.jacobian.allFinite() ||
      !e.gradient.allFinite()) {
    ++failures_;
    e.message = "non-finite objective, constraints or derivatives";
    return;
  }
  e.ok = true;
  e.ends = l1.ends;
  e.points = pts;
  warm_ = std::move(pts);
}

}  // namespace targetkit::targeting
