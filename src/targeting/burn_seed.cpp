#include "targetkit/targeting/burn_seed.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"

namespace targetkit::targeting {
namespace {

bool held(const PatchPoint& p) {
  return !p.free_epoch && !p.free_position[0] && !p.free_position[1] && !p.free_position[2];
}

}  // namespace

BurnSeed seed_finite_burns(const ArcPropagator& propagator, const std::vector<PatchPoint>& points,
                           std::vector<BurnSeedRequest> requests, const BurnSeedOptions& options) {
  if (!(options.placement >= 0.0 && options.placement <= 1.0)) {
    throw InputError(
        fmt::format("burn seed: placement must be in [0, 1], got {}", options.placement));
  }
  if (!(options.margin >= 0.0)) {
    throw InputError(fmt::format("burn seed: margin must be >= 0, got {}", options.margin));
  }
  const int n = static_cast<int>(points.size());
  std::sort(requests.begin(), requests.end(),
            [](const BurnSeedRequest& a, const BurnSeedRequest& b) { return a.point < b.point; });
  struct Planned {
    int point;
    double t_ign;
    Vec6 x_ign;
    Burn burn;
  };
  std::vector<Planned> plan;
  double mass = points.front().mass;
  if (!(mass > 0.0)) {
    throw InputError(fmt::format("burn seed: the initial mass must be > 0, got {}", mass));
  }
  for (const auto& rq : requests) {
    if (rq.point <= 0 || rq.point >= n - 1) {
      throw InputError(
          fmt::format("burn seed: maneuver index {} is not an interior patch point", rq.point));
    }
    const PatchPoint& p = points[static_cast<std::size_t>(rq.point)];
    if (!p.maneuver && !p.burn) {
      throw InputError(
          fmt::format("burn seed: patch point {} ({}) is neither an impulsive maneuver nor a burn",
                      rq.point, p.name));
    }
    // Reference epoch, velocity change and the incoming state at a known epoch.
    double t_ref = p.t, dv = 0.0;
    Vec3 dir = Vec3::UnitX();
    const Vec6 x_in = make_state(p.r, p.v_minus);
    if (p.burn) {
      t_ref = p.t + 0.5 * p.burn->duration;
      dv = p.burn->delta_v(p.mass);
      Mat3 rot = Mat3::Identity();
      if (p.burn->axes.axes == dynamics::ThrustAxes::Vnb) {
        rot = vnb_to_icrf_matrix(make_state(p.r - p.burn->axes.vnb_center, p.v_minus));
      }
      dir = (rot * p.burn->direction).normalized();
    } else {
      const Vec3 d = delta_v(p);
      dv = d.norm();
      if (dv > 0.0) dir = d / dv;
    }
    Burn b = rq.burn;
    const double c = b.engine_parameters.exhaust_velocity;
    if (!(b.engine_parameters.thrust > 0.0) || !(c > 0.0)) {
      throw InputError(
          fmt::format("burn seed: engine '{}' needs thrust > 0 and Isp > 0", b.engine));
    }
    const double propellant = mass * (1.0 - std::exp(-dv / c));
    b.duration = propellant / b.mass_flow();
    if (!(b.duration > 0.0)) {
      throw InputError(
          fmt::format("burn seed: the maneuver at {} has no ΔV to turn into a burn", p.name));
    }
    // Earliest ignition: after the previous held point or the previous seeded burn.
    double earliest = points.front().t + options.margin;
    for (int i = 1; i < rq.point; ++i) {
      if (held(points[static_cast<std::size_t>(i)]))
        earliest = std::max(earliest, points[static_cast<std::size_t>(i)].t + options.margin);
    }
    if (!plan.empty()) {
      earliest = std::max(earliest, plan.back().t_ign + plan.back().burn.duration + options.margin);
    }
    const double t_ign = std::max(t_ref - options.placement * b.duration, earliest);
    const double t_known = p.t;  // epoch of x_in
    Vec6 x_ign = x_in;
    if (t_ign != t_known) x_ign = propagator.propagate(t_known, x_in, t_ign, false).x;
    Mat3 rot = Mat3::Identity();
    if (b.axes.axes == dynamics::ThrustAxes::Vnb) {
      rot = vnb_to_icrf_matrix(
          make_state(x_ign.head<3>() - b.axes.vnb_center, Vec3(x_ign.tail<3>())));
    }
    b.direction = rot.transpose() * dir;
    plan.push_back({rq.point, t_ign, x_ign, b});
    mass -= propellant;
  }
  // Rebuild the list: drop free points inside a burn's span (with margins), replace the
  // maneuver points by the burn points.
  BurnSeed out;
  for (int i = 0; i < n; ++i) {
    const PatchPoint& p = points[static_cast<std::size_t>(i)];
    const Planned* mine = nullptr;
    bool inside = false;
    for (const auto& pl : plan) {
      if (pl.point == i) mine = &pl;
      const double lo = pl.t_ign - options.margin;
      const double hi = pl.t_ign + pl.burn.duration + options.margin;
      if (pl.point != i && p.t > lo && p.t < hi) inside = true;
    }
    if (mine) {
      PatchPoint q = p;
      q.t = mine->t_ign;
      q.r = mine->x_ign.head<3>();
      q.v_minus = q.v_plus = mine->x_ign.tail<3>();
      q.maneuver = false;
      q.burn = mine->burn;
      out.burn_points.push_back(static_cast<int>(out.points.size()));
      out.points.push_back(q);
      continue;
    }
    if (inside) {
      if (held(p) || i == 0 || i == n - 1 || p.maneuver || p.burn) {
        throw InputError(fmt::format(
            "burn seed: patch point {} ({}) lies inside a seeded burn and cannot be removed "
            "(held, first, last or a maneuver)",
            i, p.name));
      }
      out.removed.push_back(p.name);
      continue;
    }
    out.points.push_back(p);
  }
  // The requests were sorted by point; burn_points follow that order.
  return out;
}

}  // namespace targetkit::targeting
