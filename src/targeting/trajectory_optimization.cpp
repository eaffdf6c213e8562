#include "targetkit/targeting/trajectory_optimization.hpp"

#include <fmt/format.h>

#include <algorithm>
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
  positive("condensation_tolerance", o.condensation_tolerance);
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
  nd_ = layout_.design_size() - slack_count_;
  md_ = static_cast<int>(sys0.f.size());
  const std::vector<std::string>& names = sys0.row_names;
  row_tol_ = sys0.tol;
  std::vector<int> sense(static_cast<std::size_t>(md_), 0);
  for (int i = 0; i < md_; ++i) {
    const double d = sys1.df.row(i).tail(slack_count_).sum();
    if (d != 0.0) sense[static_cast<std::size_t>(i)] = d > 0.0 ? 1 : -1;
  }
  scale_ = VecX::Ones(nd_);
  origin_ = VecX::Zero(nd_);
  VecX x0 = VecX::Zero(nd_);
  std::vector<bool> is_epoch(static_cast<std::size_t>(nd_), false);
  const VecX lle = options.lyapunov_scaling ? local_lyapunov_weights(start, l1.ends)
                                            : VecX::Ones(layout_.point_count());
  for (int i = 0; i < layout_.point_count(); ++i) {
    const auto& p = start[static_cast<std::size_t>(i)];
    const double f = 1.0 / std::sqrt(lle[i]);
    for (int c = 0; c < 3; ++c) {
      const int j = layout_.design_r(i, c);
      if (j >= 0) {
        scale_[j] = options.position_scale * f;
        x0[j] = p.r[c] / scale_[j];
      }
    }
    const int j = layout_.design_t(i);
    if (j >= 0) {
      // Epochs as offsets from the start (x = (t - t_start) / scale): absolute TDB seconds
      // (~1e9) would put Ipopt's relative bound push and relaxation at minutes.
      scale_[j] = options.time_scale * f;
      origin_[j] = p.t;
      is_epoch[static_cast<std::size_t>(j)] = true;
      x0[j] = 0.0;
    }
  }
  constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  VecX lower = VecX::Constant(nd_, -kUnbounded);
  VecX upper = VecX::Constant(nd_, kUnbounded);
  if (options.fix_coast_epochs && options.epoch_separation > 0.0) {
    const double s = options.epoch_separation;
    for (int i = 1; i < layout_.point_count(); ++i) {
      const int j = layout_.design_t(i);
      if (j < 0) continue;
      const auto& prev = start[static_cast<std::size_t>(i - 1)];
      if (!prev.free_epoch) lower[j] = (prev.t + s - origin_[j]) / scale_[j];
      if (i + 1 < layout_.point_count()) {
        const auto& next = start[static_cast<std::size_t>(i) + 1];
        if (!next.free_epoch) upper[j] = (next.t - s - origin_[j]) / scale_[j];
      }
      if (!(lower[j] < x0[j] && x0[j] < upper[j])) {
        throw InputError(fmt::format(
            "trajectory optimization: patch point {} is within epoch_separation = {} s of a "
            "neighbour at the start",
            start[static_cast<std::size_t>(i)].name, s));
      }
    }
  }
  indep_.resize(static_cast<std::size_t>(nd_));
  for (int j = 0; j < nd_; ++j) indep_[static_cast<std::size_t>(j)] = j;
  kept_rows_.resize(static_cast<std::size_t>(md_));
  for (int i = 0; i < md_; ++i) kept_rows_[static_cast<std::size_t>(i)] = i;
  if (options.condense_coast_points) {
    choose_condensation(start, sys0, sense);
    // The Newton trials need the eliminated rows only: the constraints of the kept rows alone
    // (the lunar altitude rows, whose closest approaches cost a propagation each) wait until
    // it stops.
    defer_rows_.assign(static_cast<std::size_t>(md_), false);
    for (const int i : kept_rows_) defer_rows_[static_cast<std::size_t>(i)] = true;
  }
  if (options.curvature_scaling) {
    // Units from the curvature of Σ|ΔV_k| through the first derivatives alone: with
    // J_k = dΔV_k/dx (reduced by S when condensed), H ≈ Σ J_kᵀ (I − û_k û_kᵀ) J_k / |ΔV_k| (the
    // norm's curvature; the second derivatives of ΔV_k(x) are left out). Each independent
    // column is rescaled so that H_jj = 1 objective unit per unit².
    const auto& lay = sys0.layout;
    const MatX s0 = dep_.empty() ? MatX() : reduction(scaled_jacobian(sys0.df));
    const int ni = static_cast<int>(indep_.size());
    MatX h = MatX::Zero(ni, ni);
    for (int k = 0; k < lay.point_count(); ++k) {
      const auto& p = start[static_cast<std::size_t>(k)];
      if (!p.maneuver || p.burn) continue;
      const Vec3 dv = delta_v(p);
      const double m = dv.norm();
      if (!(m > 0.0)) continue;
      const MatX jf = (sys0.v.middleRows(lay.v_plus(k), 3) - sys0.v.middleRows(lay.v_minus(k), 3))
                          .leftCols(nd_) *
                      scale_.asDiagonal();
      MatX jk = jf(Eigen::all, indep_);
      if (!dep_.empty()) jk += jf(Eigen::all, dep_) * s0;
      const Vec3 u = dv / m;
      const Mat3 proj = Mat3::Identity() - u * u.transpose();
      h += jk.transpose() * proj * jk / m;
    }
    for (int j = 0; j < ni; ++j) {
      const double hjj = h(j, j);
      if (!(hjj > 0.0) || !std::isfinite(hjj)) continue;
      const int c = indep_[static_cast<std::size_t>(j)];
      const double f = 1.0 / std::sqrt(hjj);
      scale_[c] *= f;
      x0[c] /= f;
      lower[c] /= f;
      upper[c] /= f;
    }
  }
  // The reduced problem: the kept rows and the independent columns.
  n_ = static_cast<int>(indep_.size());
  m_ = static_cast<int>(kept_rows_.size());
  x0_ = x0(indep_);
  lower_ = lower(indep_);
  upper_ = upper(indep_);
  out_scale_ = scale_(indep_);
  base_factor_ = VecX(n_);
  for (int j = 0; j < n_; ++j) {
    const int c = indep_[static_cast<std::size_t>(j)];
    base_factor_[j] =
        (is_epoch[static_cast<std::size_t>(c)] ? options.time_scale : options.position_scale) /
        scale_[c];
  }
  for (const int i : kept_rows_) {
    row_names_.push_back(names[static_cast<std::size_t>(i)]);
    sense_.push_back(sense[static_cast<std::size_t>(i)]);
  }
  if (dep_.empty()) {
    for (int i = 0; i < m_; ++i) {
      for (int j = 0; j < n_; ++j) {
        if (sys0.df(i, j) != 0.0 || sys1.df(i, j) != 0.0) structure_.emplace_back(i, j);
      }
    }
  } else {
    // The reduced Jacobian J_KI + J_KD S is dense in general.
    for (int i = 0; i < m_; ++i) {
      for (int j = 0; j < n_; ++j) structure_.emplace_back(i, j);
    }
    Evaluation first;
    first.points = start;
    first.design = x0;
    first.level1_sensitivity = level1_sensitivity(sys0);
    anchors_.push_back({x0_, x0(dep_), reduction(scaled_jacobian(sys0.df)), std::move(first)});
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

int TargeterNlp::epoch_variable(int point) const {
  if (point < 0 || point >= layout_.point_count()) return -1;
  const int column = layout_.design_t(point);
  if (column < 0) return -1;
  const auto it = std::find(indep_.begin(), indep_.end(), column);
  return it == indep_.end() ? -1 : static_cast<int>(it - indep_.begin());
}

void TargeterNlp::set_smoothing(double epsilon) {
  if (!(epsilon >= 0.0) || !std::isfinite(epsilon)) {
    throw InputError(
        fmt::format("trajectory optimization: smoothing must be >= 0, got {}", epsilon));
  }
  epsilon_ = epsilon;
  cached_x_.reset();
  recent_.clear();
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
  // Ipopt comes back to an accepted iterate after rejected trials: a few recent evaluations are
  // kept (with condensation an evaluation is a Newton solve whose start depends on the history).
  for (const auto& [rx, re] : recent_) {
    if (rx.size() == x.size() && rx == x) {
      cached_ = re;
      return cached_;
    }
  }
  cached_ = Evaluation{};
  fill(x, cached_);
  // Successes only: a failed trial must not push out the iterate Ipopt asks for next. Only when
  // condensed: without condensation an evaluation is Level I from the last success, and its
  // re-evaluation is the documented behaviour.
  if (cached_.ok && !dep_.empty()) {
    if (recent_.size() >= kRecentEvaluations) recent_.pop_front();
    recent_.emplace_back(x, cached_);
  }
  return cached_;
}

MatX TargeterNlp::scaled_jacobian(const MatX& df) const {
  return row_tol_.cwiseInverse().asDiagonal() * df.leftCols(nd_) * scale_.asDiagonal();
}

MatX TargeterNlp::level1_sensitivity(const Level2System& sys) const {
  const auto& lay = sys.layout;
  const int n = lay.point_count();
  MatX out = MatX::Zero(kLevel1Rows * n, nd_);
  for (int k = 0; k < n; ++k) {
    out.middleRows(kLevel1Rows * k, 3) = sys.v.block(lay.v_plus(k), 0, 3, nd_);
    if (lay.has_burn(k)) {
      out.middleRows(kLevel1Rows * k + 3, 3) = sys.v.block(lay.burn_direction(k), 0, 3, nd_);
      out.row(kLevel1Rows * k + 6) = sys.v.block(lay.burn_duration(k), 0, 1, nd_);
    }
  }
  return out * scale_.asDiagonal();
}

MatX TargeterNlp::reduction(const MatX& jacobian) const {
  return -jacobian(cont_rows_, dep_).partialPivLu().solve(MatX(jacobian(cont_rows_, indep_)));
}

void TargeterNlp::choose_condensation(const std::vector<PatchPoint>& start,
                                      const Level2System& sys0, const std::vector<int>& sense) {
  // A velocity-continuity row of point k writes U on v_k^- (and v_k^+) only: its point is the
  // one whose v^- column it touches. Condensed: the rows of a pure coast point (no impulse, no
  // burn) whose three position components are design columns; those columns are dependent.
  const auto& lay = sys0.layout;
  std::vector<bool> dependent(static_cast<std::size_t>(nd_), false);
  std::vector<bool> eliminated(static_cast<std::size_t>(md_), false);
  // Number of the three position components of point k that are design columns.
  auto free_components = [&](int k) {
    int n = 0;
    for (int c = 0; c < 3; ++c) n += lay.design_r(k, c) >= 0 ? 1 : 0;
    return n;
  };
  for (int i = 0; i < md_; ++i) {
    if (sys0.row_roles[static_cast<std::size_t>(i)] != ConstraintRole::VelocityContinuity) continue;
    int k = -1;
    for (int q = 0; q < lay.point_count() && k < 0; ++q) {
      for (int c = 0; c < 3; ++c) {
        if (sys0.u(i, lay.v_minus(q) + c) != 0.0) k = q;
      }
    }
    if (k < 0) continue;
    const auto& p = start[static_cast<std::size_t>(k)];
    if (p.maneuver || p.burn || free_components(k) < 3) continue;
    eliminated[static_cast<std::size_t>(i)] = true;
    for (int c = 0; c < 3; ++c) dependent[static_cast<std::size_t>(lay.design_r(k, c))] = true;
  }
  // A fixed outgoing velocity at a point with fixed position and epoch (a fixed initial state)
  // starts a coast chain whose end is the next point that is not a condensed coast point: with
  // the fixed state, that point's position is dependent too (it lies on the fixed trajectory).
  // The targeter's own constraints follow the continuity rows (all_constraints).
  int row = 0;
  for (int i = 0; i < md_; ++i) {
    if (sys0.row_roles[static_cast<std::size_t>(i)] == ConstraintRole::VelocityContinuity)
      row = i + 1;
  }
  for (const auto& c : targeter_->constraints()) {
    const auto* fixed = dynamic_cast<const FixedVelocity*>(c.get());
    const int first = row;
    row += c->rows();
    if (fixed == nullptr || !fixed->outgoing()) continue;
    const int k = fixed->point();
    if (lay.design_t(k) >= 0 || free_components(k) > 0) continue;
    int q = k + 1;
    while (q < lay.point_count() && lay.design_r(q, 0) >= 0 &&
           dependent[static_cast<std::size_t>(lay.design_r(q, 0))]) {
      ++q;
    }
    if (q >= lay.point_count() || free_components(q) < 3) continue;
    for (int r = first; r < first + 3; ++r) eliminated[static_cast<std::size_t>(r)] = true;
    for (int cc = 0; cc < 3; ++cc) dependent[static_cast<std::size_t>(lay.design_r(q, cc))] = true;
  }
  // The equality targets on the last point alone (e.g. the entry interface): eliminated with
  // the last point's free position and epoch when there are as many of those as rows.
  const int last = lay.point_count() - 1;
  const int block_begin = lay.v_minus(last);
  const int block_end = lay.m_plus(last) + 1;
  std::vector<int> end_rows;
  for (int i = 0; i < md_; ++i) {
    if (eliminated[static_cast<std::size_t>(i)] || sense[static_cast<std::size_t>(i)] != 0 ||
        sys0.row_roles[static_cast<std::size_t>(i)] != ConstraintRole::Target) {
      continue;
    }
    bool on_last = false, elsewhere = false;
    for (int c = 0; c < sys0.u.cols(); ++c) {
      if (sys0.u(i, c) == 0.0) continue;
      (c >= block_begin && c < block_end ? on_last : elsewhere) = true;
    }
    if (on_last && !elsewhere) end_rows.push_back(i);
  }
  std::vector<int> end_columns;
  for (int c = 0; c < 3; ++c) {
    if (lay.design_r(last, c) >= 0) end_columns.push_back(lay.design_r(last, c));
  }
  if (lay.design_t(last) >= 0) end_columns.push_back(lay.design_t(last));
  bool end_free = true;
  for (const int j : end_columns) end_free = end_free && !dependent[static_cast<std::size_t>(j)];
  if (end_free && !end_rows.empty() && end_rows.size() == end_columns.size()) {
    for (const int i : end_rows) eliminated[static_cast<std::size_t>(i)] = true;
    for (const int j : end_columns) dependent[static_cast<std::size_t>(j)] = true;
  }
  indep_.clear();
  dep_.clear();
  kept_rows_.clear();
  cont_rows_.clear();
  for (int j = 0; j < nd_; ++j)
    (dependent[static_cast<std::size_t>(j)] ? dep_ : indep_).push_back(j);
  for (int i = 0; i < md_; ++i) {
    (eliminated[static_cast<std::size_t>(i)] ? cont_rows_ : kept_rows_).push_back(i);
  }
  if (dep_.size() != cont_rows_.size()) {
    throw Error(fmt::format(
        "trajectory optimization: condensation paired {} continuity rows with {} positions",
        cont_rows_.size(), dep_.size()));
  }
}

void TargeterNlp::fill(const VecX& x, Evaluation& e) const {
  if (x.size() != n_ || !x.allFinite()) {
    e.message = fmt::format("{} finite variables expected", n_);
    return;
  }
  if (dep_.empty()) {
    fill_design(x, e);
    return;
  }
  // The dependent positions x_D solve the eliminated rows g_E(x_I, x_D) = 0 (Newton, the other
  // design columns held); S = dx_D/dx_I = -J_ED^-1 J_EI.
  const double goal = options_.condensation_tolerance;
  // Newton starts: the first-order prediction x_D + S (x_I - x_I,a) from the nearest of the
  // recent successes a, then its x_D itself.
  const Anchor& near =
      *std::min_element(anchors_.begin(), anchors_.end(), [&](const Anchor& l, const Anchor& r) {
        return (x - l.xi).squaredNorm() < (x - r.xi).squaredNorm();
      });
  std::vector<VecX> starts;
  starts.emplace_back(near.xd + near.s * (x - near.xi));
  starts.push_back(near.xd);
  VecX xd;
  Evaluation f;
  double norm = std::numeric_limits<double>::infinity();
  std::string why;
  for (const VecX& s0 : starts) {
    // Level I from the anchor's own converged points (its burn solutions): the branch it was on.
    xd = s0;
    norm = newton_condensation(x, xd, f, near.start);
    if (norm <= goal) break;
    why = f.ok ? "" : f.message;
  }
  if (!(norm <= goal)) {
    e.message = fmt::format(
        "the condensed rows (coast continuity, fixed initial velocity, end targets) do not close "
        "with the free columns held (Newton from {} starts; last: largest residual {:.3g} of "
        "their tolerance, at most {:.3g}){}",
        starts.size(), norm, goal, why.empty() ? "" : ": " + why);
    return;
  }
  if (!complete(f)) {
    e.message = f.message;
    return;
  }
  const MatX s = reduction(f.jacobian);
  e.objective = f.objective;
  e.gradient = VecX(f.gradient(indep_)) + s.transpose() * VecX(f.gradient(dep_));
  e.g = f.g(kept_rows_);
  e.jacobian = MatX(f.jacobian(kept_rows_, indep_)) + MatX(f.jacobian(kept_rows_, dep_)) * s;
  if (!e.gradient.allFinite() || !e.jacobian.allFinite()) {
    e.message = "non-finite reduced derivatives (singular continuity block)";
    return;
  }
  Evaluation start;
  start.points = f.points;
  start.design = f.design;
  start.level1_sensitivity = f.level1_sensitivity;
  e.design = std::move(f.design);
  e.level1_sensitivity = std::move(f.level1_sensitivity);
  e.points = std::move(f.points);
  e.ends = std::move(f.ends);
  e.ok = true;
  if (anchors_.size() >= kRecentEvaluations) anchors_.erase(anchors_.begin());
  anchors_.push_back({x, xd, s, std::move(start)});
}

double TargeterNlp::newton_condensation(const VecX& x, VecX& xd, Evaluation& f,
                                        const Evaluation& from) const {
  const double goal = options_.condensation_tolerance;
  VecX xf(nd_);
  xf(indep_) = x;
  auto at = [&](const VecX& d, Evaluation& out, const Evaluation& start) {
    xf(dep_) = d;
    out = Evaluation{};
    fill_design(xf, out, &start, true);
    return out.ok ? out.g(cont_rows_).lpNorm<Eigen::Infinity>()
                  : std::numeric_limits<double>::infinity();
  };
  double norm = at(xd, f, from);
  if (!f.ok) return norm;
  for (int steps = 0; steps < kCondensationIterations && !(norm <= goal); ++steps) {
    VecX step = -f.jacobian(cont_rows_, dep_).partialPivLu().solve(VecX(f.g(cont_rows_)));
    if (!step.allFinite()) break;
    bool decreased = false;
    for (int h = 0; h <= kCondensationHalvings && !decreased; ++h, step *= 0.5) {
      Evaluation trial;
      const double trial_norm = at(xd + step, trial, f);
      if (trial_norm < norm) {
        xd += step;
        norm = trial_norm;
        f = std::move(trial);
        decreased = true;
      }
    }
    if (!decreased) break;
  }
  return norm;
}

bool TargeterNlp::complete(Evaluation& e) const {
  if (!e.pending) return true;
  Level2System& sys = *e.pending;
  try {
    targeter_->complete_level2_system(e.points, VecX::Zero(slack_count_), sys);
  } catch (const NumericalError& err) {
    ++failures_;
    e.message = err.what();
    return false;
  }
  e.g = sys.f.cwiseQuotient(row_tol_);
  e.jacobian = scaled_jacobian(sys.df);
  e.pending.reset();
  if (!e.g.allFinite() || !e.jacobian.allFinite()) {
    ++failures_;
    e.message = "non-finite constraints or derivatives";
    return false;
  }
  return true;
}

void TargeterNlp::fill_design(const VecX& x, Evaluation& e, const Evaluation* from,
                              bool defer) const {
  if (x.size() != nd_ || !x.allFinite()) {
    e.message = fmt::format("{} finite variables expected", nd_);
    return;
  }
  std::vector<PatchPoint> pts = from ? from->points : warm_;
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
  if (from && from->design.size() == nd_ &&
      from->level1_sensitivity.rows() == kLevel1Rows * layout_.point_count()) {
    // Level I from the first-order prediction of its solution, e.g. v⁺ + (dv⁺/dX)(X - X_from):
    // its Newton then starts a second-order error away. A predicted burn that does not fit its
    // arc keeps the solution of `from`.
    const VecX d = from->level1_sensitivity * (x - from->design);
    for (int k = 0; k < layout_.point_count(); ++k) {
      auto& p = pts[static_cast<std::size_t>(k)];
      const auto& q = from->points[static_cast<std::size_t>(k)];
      const Eigen::Index row = static_cast<Eigen::Index>(kLevel1Rows) * k;
      if (!p.burn) {
        p.v_plus = q.v_plus + d.segment<3>(row);
        continue;
      }
      if (!q.burn) continue;
      Burn b = *q.burn;
      b.control() += d.segment<3>(row + 3);
      if (!b.whole_arc) b.duration += d[row + 6];
      const double available =
          k + 1 < layout_.point_count() ? pts[static_cast<std::size_t>(k) + 1].t - p.t : 0.0;
      const bool fits = b.whole_arc ? b.duration <= available : b.duration < available;
      if (b.duration > 0.0 && fits && b.control().allFinite()) {
        p.burn = b;
        if (b.velocity_design) p.v_plus = q.v_plus + d.segment<3>(row);
      }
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
    sys = targeter_->level2_system(pts, l1.ends, VecX::Zero(slack_count_),
                                   defer && !defer_rows_.empty() ? &defer_rows_ : nullptr);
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
  const MatX v = sys.v.leftCols(nd_);
  e.g = sys.f.cwiseQuotient(row_tol_);
  e.jacobian = scaled_jacobian(sys.df);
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
  if (!dep_.empty()) {
    e.design = x;
    e.level1_sensitivity = level1_sensitivity(sys);
  }
  if (!sys.deferred.empty()) e.pending = std::make_shared<Level2System>(std::move(sys));
  warm_ = std::move(pts);
}

}  // namespace targetkit::targeting
