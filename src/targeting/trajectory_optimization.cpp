#include "targetkit/targeting/trajectory_optimization.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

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
  if (!(o.epoch_separation >= 0.0) || !std::isfinite(o.epoch_separation)) {
    throw InputError(fmt::format("trajectory optimization: epoch_separation must be >= 0, got {}",
                                 o.epoch_separation));
  }
  for (const double e : o.smoothing) {
    if (!(e >= 0.0) || !std::isfinite(e)) {
      throw InputError(
          fmt::format("trajectory optimization: every smoothing value must be >= 0, got {}", e));
    }
  }
  if (!(o.max_cpu_time_s >= 0.0)) {
    throw InputError(fmt::format("trajectory optimization: max_cpu_time_s must be >= 0, got {}",
                                 o.max_cpu_time_s));
  }
}

}  // namespace

std::vector<PatchPoint> respread_coast_points(const ArcPropagator& propagator,
                                              const std::vector<PatchPoint>& points) {
  std::vector<PatchPoint> out = points;
  const int n = static_cast<int>(points.size());
  auto anchor = [&](int i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    return i == 0 || i == n - 1 || p.maneuver || p.burn || !p.free_epoch;
  };
  int a = 0;
  for (int b = 1; b < n; ++b) {
    if (!anchor(b)) continue;
    const auto& first = points[static_cast<std::size_t>(a)];
    const double ta = first.t;
    const double tb = points[static_cast<std::size_t>(b)].t;
    // After a burn anchor the run is spread over the coast after the burn end: the first new
    // epoch must come after it.
    bool movable =
        b - a >= 2 && (!first.burn || (!first.burn->whole_arc &&
                                       ta + (tb - ta) / (b - a) > ta + first.burn->duration));
    for (int i = a + 1; i < b; ++i) {
      const auto& p = points[static_cast<std::size_t>(i)];
      movable = movable && p.free_position[0] && p.free_position[1] && p.free_position[2];
    }
    if (movable) {
      for (int i = a + 1; i < b; ++i) {
        const double t = ta + (tb - ta) * (i - a) / (b - a);
        int j = a;
        while (j + 1 < b && points[static_cast<std::size_t>(j) + 1].t <= t) ++j;
        const auto& from = points[static_cast<std::size_t>(j)];
        const ArcEnd end =
            from.burn ? propagator.propagate_burn(from.t, make_state(from.r, from.v_plus),
                                                  from.mass, *from.burn, t, false)
                      : propagator.propagate(from.t, make_state(from.r, from.v_plus), t, false);
        auto& p = out[static_cast<std::size_t>(i)];
        p.t = t;
        p.r = end.x.head<3>();
        p.v_minus = p.v_plus = end.x.tail<3>();
      }
    }
    a = b;
  }
  return out;
}

TargeterNlp::TargeterNlp(const TwoLevelTargeter& targeter, std::vector<PatchPoint> start,
                         const TrajectoryOptimizationOptions& options)
    : options_(options) {
  check_options(options);
  TargeterOptions to = targeter.options();
  to.level1.position_tolerance = options.level1_position_tolerance;
  targeter_ = std::make_shared<TwoLevelTargeter>(targeter.propagator_ptr(), to);
  for (const auto& c : targeter.constraints()) targeter_->add_constraint(c);
  held_epoch_.assign(start.size(), false);
  const auto whole = [](const PatchPoint& q) { return q.burn && q.burn->whole_arc; };
  for (std::size_t i = 1; i + 1 < start.size(); ++i) {
    auto& p = start[i];
    const bool coast = !p.maneuver && !p.burn;
    const bool junction = whole(p) && whole(start[i - 1]);
    if (p.free_epoch &&
        ((options.fix_coast_epochs && coast) || (options.fix_thrust_junction_epochs && junction))) {
      p.free_epoch = false;
      held_epoch_[i] = true;
    }
  }
  if (!options.smoothing.empty()) epsilon_ = options.smoothing.front();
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
  origin_ = VecX::Zero(n_);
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
      // Epochs as offsets from the start (x = (t - t_start) / scale): absolute TDB seconds
      // (~1e9) would put Ipopt's relative bound push and relaxation at minutes.
      scale_[j] = options.time_scale * f;
      origin_[j] = p.t;
      x0_[j] = 0.0;
    }
  }
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  lower_ = VecX::Constant(n_, -kUnbounded);
  upper_ = VecX::Constant(n_, kUnbounded);
  if (options.fix_coast_epochs && options.epoch_separation > 0.0) {
    const double s = options.epoch_separation;
    for (int i = 1; i < layout_.point_count(); ++i) {
      const int j = layout_.design_t(i);
      if (j < 0) continue;
      const auto& prev = start[static_cast<std::size_t>(i - 1)];
      if (!prev.free_epoch) lower_[j] = (prev.t + s - origin_[j]) / scale_[j];
      if (i + 1 < layout_.point_count()) {
        const auto& next = start[static_cast<std::size_t>(i) + 1];
        if (!next.free_epoch) upper_[j] = (next.t - s - origin_[j]) / scale_[j];
      }
      if (!(lower_[j] < x0_[j] && x0_[j] < upper_[j])) {
        throw InputError(fmt::format(
            "trajectory optimization: patch point {} is within epoch_separation = {} s of a "
            "neighbour at the start",
            start[static_cast<std::size_t>(i)].name, s));
      }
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

void TargeterNlp::variable_bounds(VecX& lower, VecX& upper, double infinity) const {
  lower = lower_.cwiseMax(-infinity);
  upper = upper_.cwiseMin(infinity);
}

void TargeterNlp::set_smoothing(double epsilon) {
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon)) {
    throw InputError(
        fmt::format("trajectory optimization: smoothing must be >= 0, got {}", epsilon));
  }
  epsilon_ = epsilon;
  cached_x_.reset();
}

std::vector<PatchPoint> TargeterNlp::with_start_flags(std::vector<PatchPoint> points) const {
  for (std::size_t i = 0; i < points.size() && i < held_epoch_.size(); ++i) {
    if (held_epoch_[i]) points[i].free_epoch = true;
  }
  return points;
}

double optimization_objective(OptimizationObjective objective,
                              const std::vector<PatchPoint>& points) {
  return objective == OptimizationObjective::DeltaVSum ? DeltaVSumLimit::delta_v_sum(points)
                                                       : PropellantBudget::used(points);
}

double TargeterNlp::objective_of(const std::vector<PatchPoint>& points) const {
  return optimization_objective(options_.objective, points);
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
    if (j >= 0) p.t = origin_[j] + x[j] * scale_[j];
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
    if (epsilon_ > 0.0) {
      // Σ(√(|ΔV|² + ε²) − ε) on the impulses: d/dΔV = ΔV / √(|ΔV|² + ε²).
      for (int k = 0; k < lay.point_count(); ++k) {
        const auto& p = pts[static_cast<std::size_t>(k)];
        if (!p.maneuver || p.burn) continue;
        const Vec3 dv = delta_v(p);
        const double m = dv.norm();
        const double h = std::hypot(m, epsilon_);
        e.objective += h - epsilon_ - m;
        u.block<1, 3>(0, lay.v_plus(k)) = (dv / h).transpose();
        u.block<1, 3>(0, lay.v_minus(k)) = (-dv / h).transpose();
      }
    }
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
