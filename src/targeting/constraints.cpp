#include "targetkit/targeting/constraints.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "targetkit/core/error.hpp"
#include "targetkit/core/roots.hpp"

namespace targetkit::targeting {
namespace {

void check_point(const char* what, int point, const std::vector<PatchPoint>& points) {
  const int n = static_cast<int>(points.size());
  if (point < 0 || point >= n) {
    throw InputError(
        fmt::format("{}: patch point index must be in [0, {}], got {}", what, n - 1, point));
  }
}

void check_tolerance(const char* what, double tolerance) {
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) {
    throw InputError(fmt::format("{}: tolerance must be > 0 and finite, got {}", what, tolerance));
  }
}

// Arguments of a minimum-altitude row (MinimumAltitude, ArcMinimumAltitude), named at the call.
struct AltitudeRow {
  double body_radius = 0.0, min_altitude = 0.0, scale = 0.0, tolerance = 0.0;
};

void check_altitude_row(const char* what, const AltitudeRow& row) {
  const auto [body_radius, min_altitude, scale, tolerance] = row;
  check_tolerance(what, tolerance);
  if (!(body_radius > 0.0)) {
    throw InputError(fmt::format("{}: body radius must be > 0, got {}", what, body_radius));
  }
  if (!(body_radius + min_altitude > 0.0)) {
    throw InputError(fmt::format("{}: radius + altitude must be > 0, got {} + {}", what,
                                 body_radius, min_altitude));
  }
  if (!(scale > 0.0)) throw InputError(fmt::format("{}: scale must be > 0, got {}", what, scale));
}

const PatchPoint& at(const ConstraintContext& c, int i) {
  return c.points[static_cast<std::size_t>(i)];
}

std::string point_label(const ConstraintContext& c, int i) {
  const auto& name = at(c, i).name;
  return name.empty() ? std::to_string(i) : name;
}

/// The sample closest to the body and its neighbours: the bracket a periapsis search on an arc
/// starts from (ArcMinimumAltitude, coast and burn arcs).
struct SampleBracket {
  std::size_t closest = 0, lo = 0, hi = 0;
};

template <class Distance>
SampleBracket closest_sample(std::size_t n, Distance distance) {
  SampleBracket b;
  double best = distance(0);
  for (std::size_t i = 1; i < n; ++i) {
    const double d = distance(i);
    if (d < best) {
      best = d;
      b.closest = i;
    }
  }
  b.lo = b.closest == 0 ? 0 : b.closest - 1;
  b.hi = std::min(b.closest + 1, n - 1);
  return b;
}

}  // namespace

// ---------------------------------------------------------------- velocity continuity
VelocityContinuity::VelocityContinuity(int point, double tolerance)
    : point_(point), tolerance_(tolerance) {
  check_tolerance("velocity continuity", tolerance);
}
std::string VelocityContinuity::name() const {
  return "velocity_continuity_" + std::to_string(point_);
}
void VelocityContinuity::validate(const std::vector<PatchPoint>& points) const {
  check_point("velocity continuity", point_, points);
  if (point_ == 0 || point_ + 1 == static_cast<int>(points.size())) {
    throw InputError(fmt::format("velocity continuity: point must be interior (in [1, {}]), got {}",
                                 static_cast<int>(points.size()) - 2, point_));
  }
}
void VelocityContinuity::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                                  Eigen::Ref<MatX> u) const {
  const auto& p = at(c, point_);
  f = p.v_minus - p.v_plus;
  u.block<3, 3>(0, c.layout.v_minus(point_)).setIdentity();
  u.block<3, 3>(0, c.layout.v_plus(point_)) = -Mat3::Identity();
}
VecX VelocityContinuity::tolerances() const { return VecX::Constant(3, tolerance_); }
std::vector<ConstraintRecord> VelocityContinuity::records(const ConstraintContext& c) const {
  const auto& p = at(c, point_);
  const double dv = (p.v_minus - p.v_plus).norm();
  return {{"velocity_discontinuity_" + point_label(c, point_) + "_mps", dv, 0.0, tolerance_,
           dv <= std::sqrt(3.0) * tolerance_, "equality"}};
}

// ---------------------------------------------------------------- fixed velocity
FixedVelocity::FixedVelocity(int point, const Vec3& velocity, bool outgoing, double tolerance)
    : point_(point), velocity_(velocity), outgoing_(outgoing), tolerance_(tolerance) {
  check_tolerance("fixed velocity", tolerance);
  if (!velocity.allFinite()) throw InputError("fixed velocity: velocity must be finite");
}
void FixedVelocity::validate(const std::vector<PatchPoint>& points) const {
  check_point("fixed velocity", point_, points);
  const int n = static_cast<int>(points.size());
  if (outgoing_ && point_ == n - 1) {
    throw InputError(fmt::format(
        "fixed velocity: the outgoing velocity needs a point in [0, {}], got {}", n - 2, point_));
  }
  if (!outgoing_ && point_ == 0) {
    throw InputError("fixed velocity: the incoming velocity needs a point in [1, " +
                     std::to_string(n - 1) + "], got 0");
  }
}
void FixedVelocity::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                             Eigen::Ref<MatX> u) const {
  const auto& p = at(c, point_);
  f = (outgoing_ ? p.v_plus : p.v_minus) - velocity_;
  const int col = outgoing_ ? c.layout.v_plus(point_) : c.layout.v_minus(point_);
  u.block<3, 3>(0, col).setIdentity();
}
VecX FixedVelocity::tolerances() const { return VecX::Constant(3, tolerance_); }
std::vector<ConstraintRecord> FixedVelocity::records(const ConstraintContext& c) const {
  const auto& p = at(c, point_);
  const double e = ((outgoing_ ? p.v_plus : p.v_minus) - velocity_).norm();
  return {{"fixed_velocity_error_" + point_label(c, point_) + "_mps", e, 0.0, tolerance_,
           e <= std::sqrt(3.0) * tolerance_, "equality"}};
}

// ---------------------------------------------------------------- epoch bounds
EpochBounds::EpochBounds(int point, std::optional<double> lower, std::optional<double> upper,
                         double tolerance)
    : point_(point), lower_(lower), upper_(upper), tolerance_(tolerance) {
  check_tolerance("epoch bounds", tolerance);
  if (!lower && !upper) throw InputError("epoch bounds: give a lower or an upper bound (got none)");
  if (lower && upper && *lower > *upper) {
    throw InputError(
        fmt::format("epoch bounds: lower bound {} s exceeds upper bound {} s", *lower, *upper));
  }
}
int EpochBounds::rows() const { return (lower_ ? 1 : 0) + (upper_ ? 1 : 0); }
void EpochBounds::validate(const std::vector<PatchPoint>& points) const {
  check_point("epoch bounds", point_, points);
}
VecX EpochBounds::slack_scales() const {
  const double width = (lower_ && upper_) ? std::max(*upper_ - *lower_, tolerance_) : 3600.0;
  return VecX::Constant(rows(), std::sqrt(width));
}
void EpochBounds::initialize_slacks(const ConstraintContext& c, VecX& slacks) const {
  const double t = at(c, point_).t;
  int j = c.slack_offset;
  if (upper_) slacks[j++] = std::sqrt(std::max(*upper_ - t, 10.0 * tolerance_));
  if (lower_) slacks[j++] = std::sqrt(std::max(t - *lower_, 10.0 * tolerance_));
}
void EpochBounds::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                           Eigen::Ref<MatX> u) const {
  const double t = at(c, point_).t;
  int row = 0;
  int j = c.slack_offset;
  if (upper_) {
    const double psi = c.slacks[j];
    f[row] = t - *upper_ + psi * psi;
    u(row, c.layout.t(point_)) = 1.0;
    u(row, c.layout.slack(j)) = 2.0 * psi;
    ++row;
    ++j;
  }
  if (lower_) {
    const double psi = c.slacks[j];
    f[row] = *lower_ - t + psi * psi;
    u(row, c.layout.t(point_)) = -1.0;
    u(row, c.layout.slack(j)) = 2.0 * psi;
  }
}
VecX EpochBounds::tolerances() const { return VecX::Constant(rows(), tolerance_); }
std::vector<ConstraintRecord> EpochBounds::records(const ConstraintContext& c) const {
  const double t = at(c, point_).t;
  std::vector<ConstraintRecord> out;
  const std::string label = "epoch_" + point_label(c, point_) + "_s";
  if (upper_)
    out.push_back({label, t, *upper_, tolerance_, t <= *upper_ + tolerance_, "upper_bound"});
  if (lower_)
    out.push_back({label, t, *lower_, tolerance_, t >= *lower_ - tolerance_, "lower_bound"});
  return out;
}

// ---------------------------------------------------------------- ΔV sum
DeltaVSumLimit::DeltaVSumLimit(double max_delta_v, double tolerance)
    : max_(max_delta_v), tolerance_(tolerance) {
  check_tolerance("delta-v sum", tolerance);
  if (!(max_delta_v > 0.0) || !std::isfinite(max_delta_v)) {
    throw InputError(
        fmt::format("delta-v sum: max_delta_v must be > 0 and finite, got {}", max_delta_v));
  }
}
double DeltaVSumLimit::delta_v_sum(const std::vector<PatchPoint>& points) {
  double s = 0.0;
  for (const auto& p : points) {
    if (p.maneuver) s += delta_v(p).norm();
    if (p.burn) s += p.burn->delta_v(p.mass);
  }
  return s;
}
void DeltaVSumLimit::validate(const std::vector<PatchPoint>& points) const {
  for (const auto& p : points) {
    if (p.maneuver || p.burn) return;
  }
  throw InputError("delta-v sum: the problem has no maneuver or burn point (mark at least one)");
}
VecX DeltaVSumLimit::slack_scales() const { return VecX::Constant(1, std::sqrt(max_)); }
void DeltaVSumLimit::initialize_slacks(const ConstraintContext& c, VecX& slacks) const {
  slacks[c.slack_offset] = std::sqrt(std::max(max_ - delta_v_sum(c.points), 0.01 * max_));
}
double DeltaVSumLimit::delta_v_sum_partials(const std::vector<PatchPoint>& points,
                                            const Level2Layout& layout, Eigen::Ref<MatX> u) {
  double sum = 0.0;
  for (int k = 0; k < layout.point_count(); ++k) {
    const auto& p = points[static_cast<std::size_t>(k)];
    if (p.burn) {
      // Finite burn (Scarritt, Marchand & Weeks eqs. 22-23): ΔV from the rocket equation with
      // the mass the burn starts with; the chain rule through V carries the mass coupling
      // to every earlier burn's duration (eqs. 46-49).
      sum += p.burn->delta_v(p.mass);
      u(0, layout.burn_duration(k)) = p.burn->delta_v_per_duration(p.mass);
      u(0, layout.m_plus(k)) = p.burn->delta_v_per_mass(p.mass);
      // Throttle angles: the mass flow depends on γ (T = T_max sin²γ).
      u.block<1, 3>(0, layout.burn_direction(k)) = p.burn->delta_v_per_control(p.mass).transpose();
      continue;
    }
    if (!p.maneuver) continue;
    const Vec3 dv = delta_v(p);
    const double m = dv.norm();
    sum += m;
    if (m > 0.0) {
      const Vec3 unit = dv / m;
      u.block<1, 3>(0, layout.v_plus(k)) = unit.transpose();
      u.block<1, 3>(0, layout.v_minus(k)) = -unit.transpose();
    }
  }
  return sum;
}
void DeltaVSumLimit::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                              Eigen::Ref<MatX> u) const {
  const double psi = c.slacks[c.slack_offset];
  const double sum = delta_v_sum_partials(c.points, c.layout, u);
  f[0] = sum - max_ + psi * psi;
  u(0, c.layout.slack(c.slack_offset)) = 2.0 * psi;
}
VecX DeltaVSumLimit::tolerances() const { return VecX::Constant(1, tolerance_); }
std::vector<ConstraintRecord> DeltaVSumLimit::records(const ConstraintContext& c) const {
  const double s = delta_v_sum(c.points);
  return {{"delta_v_sum_mps", s, max_, tolerance_, s <= max_ + tolerance_, "upper_bound"}};
}

// ---------------------------------------------------------------- apse
ApseConstraint::ApseConstraint(int point, BodyTrack body, std::string body_name, double tolerance)
    : point_(point),
      body_(std::move(body)),
      body_name_(std::move(body_name)),
      tolerance_(tolerance) {
  check_tolerance("apse", tolerance);
}
void ApseConstraint::validate(const std::vector<PatchPoint>& points) const {
  check_point("apse", point_, points);
}
void ApseConstraint::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                              Eigen::Ref<MatX> u) const {
  const auto& p = at(c, point_);
  const bool last = point_ + 1 == c.layout.point_count();
  const Vec3& v = last ? p.v_minus : p.v_plus;
  const Vec6 b = body_.state_at(p.t);
  const Vec3 dr = p.r - b.head<3>();
  const Vec3 dv = v - b.tail<3>();
  f[0] = dr.dot(dv);                                      // York & Howell eq. 33
  u.block<1, 3>(0, c.layout.r(point_)) = dv.transpose();  // eq. 34
  u.block<1, 3>(0, last ? c.layout.v_minus(point_) : c.layout.v_plus(point_)) = dr.transpose();
  u(0, c.layout.t(point_)) = -b.tail<3>().dot(dv) - dr.dot(body_.acceleration_at(p.t));
}
VecX ApseConstraint::tolerances() const { return VecX::Constant(1, tolerance_); }
std::vector<ConstraintRecord> ApseConstraint::records(const ConstraintContext& c) const {
  const auto& p = at(c, point_);
  const bool last = point_ + 1 == c.layout.point_count();
  const Vec6 b = body_.state_at(p.t);
  const double val = (p.r - b.head<3>()).dot((last ? p.v_minus : p.v_plus) - b.tail<3>());
  return {{"apse_" + body_name_ + "_" + point_label(c, point_) + "_m2ps", val, 0.0, tolerance_,
           std::abs(val) <= tolerance_, "equality"}};
}

// ---------------------------------------------------------------- minimum altitude
MinimumAltitude::MinimumAltitude(int point, BodyTrack body, std::string body_name,
                                 double body_radius, double min_altitude, double scale,
                                 double tolerance)
    : point_(point),
      body_(std::move(body)),
      body_name_(std::move(body_name)),
      radius_(body_radius),
      altitude_(min_altitude),
      scale_(scale),
      tolerance_(tolerance) {
  check_altitude_row("minimum altitude", {.body_radius = body_radius,
                                          .min_altitude = min_altitude,
                                          .scale = scale,
                                          .tolerance = tolerance});
}
void MinimumAltitude::validate(const std::vector<PatchPoint>& points) const {
  check_point("minimum altitude", point_, points);
}
VecX MinimumAltitude::slack_scales() const { return VecX::Constant(1, radius_ + altitude_); }
void MinimumAltitude::initialize_slacks(const ConstraintContext& c, VecX& slacks) const {
  const auto& p = at(c, point_);
  const double d2 = (p.r - body_.state_at(p.t).head<3>()).squaredNorm();
  const double rmin = radius_ + altitude_;
  // Met: the slack that makes the row exact. Violated or active: zero, so that the row acts as
  // the equality |r - r_b| = r_min and Level II moves the point (a floor of 1e-2 r_min, as
  // before, made the row -ψ²/2 with ψ halving per iteration and large ψ steps overshoot when
  // r_min is large, e.g. at GEO radius).
  slacks[c.slack_offset] = std::sqrt(std::max(d2 - rmin * rmin, 0.0));
}
void MinimumAltitude::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                               Eigen::Ref<MatX> u) const {
  const auto& p = at(c, point_);
  const Vec6 b = body_.state_at(p.t);
  const Vec3 dr = p.r - b.head<3>();
  const double psi = c.slacks[c.slack_offset];
  const double rmin = radius_ + altitude_;
  const double s2 = 1.0 / (scale_ * scale_);
  f[0] = s2 * 0.5 * (dr.squaredNorm() - rmin * rmin - psi * psi);  // York & Howell eq. 35
  u.block<1, 3>(0, c.layout.r(point_)) = s2 * dr.transpose();      // eq. 36
  u(0, c.layout.t(point_)) = -s2 * dr.dot(b.tail<3>());
  u(0, c.layout.slack(c.slack_offset)) = -s2 * psi;
}
VecX MinimumAltitude::tolerances() const { return VecX::Constant(1, tolerance_); }
std::vector<ConstraintRecord> MinimumAltitude::records(const ConstraintContext& c) const {
  const auto& p = at(c, point_);
  const double h = (p.r - body_.state_at(p.t).head<3>()).norm() - radius_;
  // The row's tolerance as a distance: F changes by r_min δ / scale² for a distance δ.
  const double delta = tolerance_ * scale_ * scale_ / (radius_ + altitude_);
  return {{"altitude_" + body_name_ + "_" + point_label(c, point_) + "_km", h / 1000.0,
           altitude_ / 1000.0, delta / 1000.0, h >= altitude_ - delta, "lower_bound"}};
}

}  // namespace targetkit::targeting

namespace targetkit::targeting {

// ---------------------------------------------------------------- propellant budget
PropellantBudget::PropellantBudget(double budget, double tolerance)
    : budget_(budget), tolerance_(tolerance) {
  check_tolerance("propellant budget", tolerance);
  if (!(budget > 0.0) || !std::isfinite(budget)) {
    throw InputError(
        fmt::format("propellant budget: the budget must be > 0 and finite, got {}", budget));
  }
}
double PropellantBudget::used(const std::vector<PatchPoint>& points) {
  return points.front().mass - points.back().mass_minus;
}
void PropellantBudget::validate(const std::vector<PatchPoint>& points) const {
  if (!(points.front().mass > 0.0)) {
    throw InputError(
        fmt::format("propellant budget: the initial mass (patch point 0) must be > 0, got {}",
                    points.front().mass));
  }
  if (!(budget_ < points.front().mass)) {
    throw InputError(
        fmt::format("propellant budget: the budget {} must be less than the initial mass {}",
                    budget_, points.front().mass));
  }
}
VecX PropellantBudget::slack_scales() const { return VecX::Constant(1, std::sqrt(budget_)); }
void PropellantBudget::initialize_slacks(const ConstraintContext& c, VecX& slacks) const {
  slacks[c.slack_offset] = std::sqrt(std::max(budget_ - used(c.points), 0.01 * budget_));
}
void PropellantBudget::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                                Eigen::Ref<MatX> u) const {
  const double psi = c.slacks[c.slack_offset];
  const int last = c.layout.point_count() - 1;
  f[0] = used(c.points) - budget_ + psi * psi;
  u(0, c.layout.m_minus(last)) = -1.0;  // the initial mass is fixed
  u(0, c.layout.slack(c.slack_offset)) = 2.0 * psi;
}
VecX PropellantBudget::tolerances() const { return VecX::Constant(1, tolerance_); }
std::vector<ConstraintRecord> PropellantBudget::records(const ConstraintContext& c) const {
  const double s = used(c.points);
  return {{"propellant_kg", s, budget_, tolerance_, s <= budget_ + tolerance_, "upper_bound"}};
}

BodyTrack ephemeris_track(std::shared_ptr<const Ephemeris> eph, Body target, Body center) {
  BodyTrack b;
  if (target == center) return b;
  b.state = [eph, target, center](double t) {
    return eph->state(target, center, Epoch::from_tdb_seconds(t));
  };
  b.acceleration = [eph = std::move(eph), target, center](double t) {
    const double h = 10.0;
    const Vec3 vp = eph->state(target, center, Epoch::from_tdb_seconds(t + h)).tail<3>();
    const Vec3 vm = eph->state(target, center, Epoch::from_tdb_seconds(t - h)).tail<3>();
    return Vec3((vp - vm) / (2 * h));
  };
  return b;
}

}  // namespace targetkit::targeting

namespace targetkit::targeting {

// ---------------------------------------------------------------- arc minimum altitude
ArcMinimumAltitude::ArcMinimumAltitude(int arc, std::shared_ptr<const ArcPropagator> propagator,
                                       BodyTrack body, std::string body_name, double body_radius,
                                       double min_altitude, double scale, double tolerance)
    : arc_(arc),
      propagator_(std::move(propagator)),
      body_(std::move(body)),
      body_name_(std::move(body_name)),
      radius_(body_radius),
      altitude_(min_altitude),
      scale_(scale),
      tolerance_(tolerance) {
  check_altitude_row("arc minimum altitude", {.body_radius = body_radius,
                                              .min_altitude = min_altitude,
                                              .scale = scale,
                                              .tolerance = tolerance});
  if (!propagator_) throw InputError("arc minimum altitude: propagator is null");
}

void ArcMinimumAltitude::validate(const std::vector<PatchPoint>& points) const {
  check_point("arc minimum altitude", arc_, points);
  if (arc_ + 1 >= static_cast<int>(points.size())) {
    throw InputError(fmt::format("arc minimum altitude: arc must be in [0, {}], got {}",
                                 static_cast<int>(points.size()) - 2, arc_));
  }
}

ArcMinimumAltitude::Closest ArcMinimumAltitude::closest(const std::vector<PatchPoint>& points,
                                                        bool with_partials) const {
  const auto& p = points[static_cast<std::size_t>(arc_)];
  if (p.burn) return closest_on_burn_arc(points, with_partials);
  const auto& q = points[static_cast<std::size_t>(arc_) + 1];
  const Vec6 x0 = make_state(p.r, p.v_plus);
  auto rel = [this](double t, const Vec6& x) { return Vec6(x - body_.state_at(t)); };
  // g = (r - r_b)·(v - v_b) and dg/dt = |v - v_b|² + (r - r_b)·(a - a_b).
  auto g_of = [&](double t, const Vec6& x, double* dg) {
    const Vec6 d = rel(t, x);
    if (dg) {
      const Vec3 a = propagator_->derivative(t, x).tail<3>() - body_.acceleration_at(t);
      *dg = d.tail<3>().squaredNorm() + d.head<3>().dot(a);
    }
    return d.head<3>().dot(d.tail<3>());
  };
  constexpr int kSamples = 24;
  const auto s = propagator_->sample(p.t, x0, q.t, kSamples);
  const SampleBracket sb = closest_sample(
      s.size(), [&](std::size_t i) { return rel(s[i].first, s[i].second).head<3>().norm(); });
  const std::size_t i_min = sb.closest, lo = sb.lo, hi = sb.hi;
  Closest out;
  double ta = s[lo].first, tb = s[hi].first;
  const double ga = g_of(ta, s[lo].second, nullptr), gb = g_of(tb, s[hi].second, nullptr);
  if (ga < 0.0 && gb > 0.0) {
    // Periapsis in (ta, tb): Newton on g from the smallest sample, kept inside the bracket.
    const double t_from = s[lo].first;
    const Vec6 x_from = s[lo].second;
    double t = s[i_min].first;
    if (!(t > ta && t < tb)) t = 0.5 * (ta + tb);
    for (int it = 0; it < 60; ++it) {
      const Vec6 x = propagator_->propagate(t_from, x_from, t, false).x;
      double dg = 0.0;
      const double g = g_of(t, x, &dg);
      if (g < 0.0)
        ta = t;
      else
        tb = t;
      double tn = dg > 0.0 ? t - g / dg : 0.5 * (ta + tb);
      if (!(tn > ta && tn < tb)) tn = 0.5 * (ta + tb);
      // To 1e-6 s (near the resolution of TDB seconds): the partials assume (r - r_b)·(v - v_b)
      // = 0 at t*, and a residual δt leaves |v| δt ρ̂·v̂ ~ 1e-4 m/s in dρ/dt_k at 1e-4 s.
      const bool done = std::abs(tn - t) < 1e-6 || tb - ta < 1e-6;
      t = tn;
      if (done) break;
    }
    const ArcEnd e = propagator_->propagate(p.t, x0, t, with_partials);
    const Vec3 d = rel(t, e.x).head<3>();
    out.rho = d.norm();
    out.t = t;
    if (with_partials) {
      const Vec3 n = d / out.rho;
      out.d_state.head<3>() = n.transpose() * e.stm.block<3, 3>(0, 0);
      out.d_state.segment<3>(3) = n.transpose() * e.stm.block<3, 3>(0, 3);
      const Vec6 f0 = propagator_->derivative(p.t, x0);
      out.d_state(6) = -n.dot((e.stm * f0).head<3>());
    }
    return out;
  }
  // No periapsis inside: the closer arc end.
  return closest_arc_end(points, with_partials);
}

ArcMinimumAltitude::Closest ArcMinimumAltitude::closest_on_burn_arc(
    const std::vector<PatchPoint>& points, bool with_partials) const {
  const auto& p = points[static_cast<std::size_t>(arc_)];
  const auto& q = points[static_cast<std::size_t>(arc_) + 1];
  const Burn& burn = *p.burn;
  const Vec6 x0 = make_state(p.r, p.v_plus);
  const double t_burn_end = p.t + burn.duration;
  auto rel = [this](double t, const Vec6& x) { return Vec6(x - body_.state_at(t)); };
  // The arc flown from P_k to t: inside the burn a thrust arc of t - t_k, after it the split arc.
  // Inside the burn t is first rounded to t_k + (t - t_k), the end of that thrust arc.
  auto on_arc = [&](double t) { return t < t_burn_end ? p.t + (t - p.t) : t; };
  auto fly = [&](double t, bool partials) {
    if (t < t_burn_end) {
      Burn piece = burn;
      piece.duration = t - p.t;
      return propagator_->propagate_burn(p.t, x0, p.mass, piece, p.t + piece.duration, partials);
    }
    return propagator_->propagate_burn(p.t, x0, p.mass, burn, t, partials);
  };
  auto g_at = [&](double t) {
    const Vec6 d = rel(on_arc(t), fly(t, false).x);
    return d.head<3>().dot(d.tail<3>());
  };
  constexpr int kSamples = 24;
  const auto s = propagator_->sample_arc(p.t, x0, p.mass, &burn, q.t, kSamples);
  const SampleBracket sb =
      closest_sample(s.size(), [&](std::size_t i) { return rel(s[i].t, s[i].x).head<3>().norm(); });
  Closest out;
  auto g_of_sample = [&](const ArcSample& a) {
    const Vec6 d = rel(a.t, a.x);
    return d.head<3>().dot(d.tail<3>());
  };
  const double ga = g_of_sample(s[sb.lo]), gb = g_of_sample(s[sb.hi]);
  if (ga < 0.0 && gb > 0.0) {
    // Periapsis in (ta, tb): a bracketed root of g (smooth across the burn end, where position
    // and velocity are continuous), to 1e-6 s as the coast case (core/roots.hpp).
    const RootInterval root =
        bracketed_root(g_at, {.a = s[sb.lo].t, .fa = ga, .b = s[sb.hi].t, .fb = gb}, 1e-6, 100);
    const double t = on_arc(0.5 * (root.lo + root.hi));
    const ArcEnd e = fly(t, with_partials);
    const Vec3 d = rel(t, e.x).head<3>();
    out.rho = d.norm();
    out.t = t;
    if (with_partials) {
      const Vec3 n = d / out.rho;
      out.d_state.head<3>() = n.transpose() * e.stm7.block<3, 3>(0, 0);
      out.d_state.segment<3>(3) = n.transpose() * e.stm7.block<3, 3>(0, 3);
      out.d_burn(0) = n.dot(e.stm7.block<3, 1>(0, 6));
      out.d_burn.segment<3>(1) = n.transpose() * e.burn_partials.block<3, 3>(0, 0);
      // After the burn end the state at t* moves with Δt (the burn end's jump carried on);
      // before it, it does not. Moving t_k at a fixed duration moves the burn end with it.
      const double d_duration = t < t_burn_end ? 0.0 : n.dot(e.burn_partials.block<3, 1>(0, 3));
      out.d_burn(4) = d_duration;
      out.d_state(6) = -n.dot((e.stm7 * e.start_derivative).head<3>()) + d_duration;
    }
    return out;
  }
  // No periapsis inside: the closer arc end (as on a coast arc).
  return closest_arc_end(points, with_partials);
}

ArcMinimumAltitude::Closest ArcMinimumAltitude::closest_arc_end(
    const std::vector<PatchPoint>& points, bool with_partials) const {
  const auto& p = points[static_cast<std::size_t>(arc_)];
  const auto& q = points[static_cast<std::size_t>(arc_) + 1];
  Closest out;
  const Vec3 dp = p.r - body_.state_at(p.t).head<3>();
  const Vec3 dq = q.r - body_.state_at(q.t).head<3>();
  const bool start = dp.norm() <= dq.norm();
  const Vec3 d = start ? dp : dq;
  const double t = start ? p.t : q.t;
  out.rho = d.norm();
  out.t = t;
  out.end_point = start ? arc_ : arc_ + 1;
  if (with_partials) {
    const Vec3 n = d / out.rho;
    out.d_state.head<3>() = n.transpose();
    out.d_state(6) = -n.dot(body_.state_at(t).tail<3>());
  }
  return out;
}

VecX ArcMinimumAltitude::slack_scales() const { return VecX::Constant(1, radius_ + altitude_); }

void ArcMinimumAltitude::initialize_slacks(const ConstraintContext& c, VecX& slacks) const {
  const double rho = closest(c.points, false).rho;
  const double rmin = radius_ + altitude_;
  slacks[c.slack_offset] = std::sqrt(std::max(rho * rho - rmin * rmin, 0.0));
}

void ArcMinimumAltitude::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                                  Eigen::Ref<MatX> u) const {
  const Closest cl = closest(c.points, true);
  const double psi = c.slacks[c.slack_offset];
  const double rmin = radius_ + altitude_;
  const double s2 = 1.0 / (scale_ * scale_);
  f[0] = s2 * 0.5 * (cl.rho * cl.rho - rmin * rmin - psi * psi);
  const double k = s2 * cl.rho;  // dF/dρ
  if (cl.end_point < 0) {
    u.block<1, 3>(0, c.layout.r(arc_)) = k * cl.d_state.head<3>();
    u.block<1, 3>(0, c.layout.v_plus(arc_)) = k * cl.d_state.segment<3>(3);
    u(0, c.layout.t(arc_)) = k * cl.d_state(6);
    if (c.layout.has_burn(arc_)) {
      u(0, c.layout.m_plus(arc_)) = k * cl.d_burn(0);
      u.block<1, 3>(0, c.layout.burn_direction(arc_)) = k * cl.d_burn.segment<3>(1);
      u(0, c.layout.burn_duration(arc_)) = k * cl.d_burn(4);
    }
  } else {
    u.block<1, 3>(0, c.layout.r(cl.end_point)) = k * cl.d_state.head<3>();
    u(0, c.layout.t(cl.end_point)) = k * cl.d_state(6);
  }
  u(0, c.layout.slack(c.slack_offset)) = -s2 * psi;
}

VecX ArcMinimumAltitude::tolerances() const { return VecX::Constant(1, tolerance_); }

std::vector<ConstraintRecord> ArcMinimumAltitude::records(const ConstraintContext& c) const {
  const double h = closest(c.points, false).rho - radius_;
  return {{"arc_altitude_" + body_name_ + "_" + point_label(c, arc_) + "_" +
               point_label(c, arc_ + 1) + "_km",
           h / 1000.0, altitude_ / 1000.0, tolerance_, h >= altitude_ - 1.0, "lower_bound"}};
}

}  // namespace targetkit::targeting
