#include "targetkit/targeting/entry_interface_constraint.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::targeting {

EntryInterfaceConstraint::EntryInterfaceConstraint(int point, EntryTargets targets,
                                                   BodyTrack origin)
    : point_(point), targets_(targets), origin_(std::move(origin)) {
  if (!(targets_.altitude_tolerance_m > 0.0) || !(targets_.angle_tolerance_rad > 0.0)) {
    throw InputError(
        fmt::format("entry interface: tolerances must be > 0, got altitude {} m, angle {} rad",
                    targets_.altitude_tolerance_m, targets_.angle_tolerance_rad));
  }
  if (!(std::abs(targets_.flight_path_angle_rad) <= 0.5 * constants::kPi)) {
    throw InputError(
        fmt::format("entry interface: flight_path_angle_deg must be in [-90, 90], got {}",
                    targets_.flight_path_angle_rad * constants::kRadToDeg));
  }
  if (!std::isfinite(targets_.altitude_m) || !std::isfinite(targets_.longitude_rad) ||
      !std::isfinite(targets_.azimuth_rad)) {
    throw InputError("entry interface: altitude, longitude and azimuth must be finite");
  }
}

void EntryInterfaceConstraint::validate(const std::vector<PatchPoint>& points) const {
  const int n = static_cast<int>(points.size());
  if (point_ < 1 || point_ >= n) {
    throw InputError(
        fmt::format("entry interface: patch point must be in [1, {}], got {}", n - 1, point_));
  }
}

Vec6 EntryInterfaceConstraint::earth_state(const PatchPoint& p) const {
  Vec6 x;
  x << p.r, p.v_minus;
  return x + origin_.state_at(p.t);
}

EntryState EntryInterfaceConstraint::achieved(const PatchPoint& p) const {
  return icrf_to_entry(earth_state(p), Epoch::from_tdb_seconds(p.t), targets_.velocity);
}

void EntryInterfaceConstraint::evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f,
                                        Eigen::Ref<MatX> u) const {
  const auto& p = c.points[static_cast<std::size_t>(point_)];
  const Vec6 x = earth_state(p);
  const EarthRotation rot = earth_rotation(Epoch::from_tdb_seconds(p.t));
  const EntryState e = icrf_to_entry(x, rot, targets_.velocity);
  const MatN<6, 7> j = icrf_to_entry_jacobian(x, rot, targets_.velocity);
  f[0] = e.altitude_m - targets_.altitude_m;
  f[1] = wrap_pi(e.longitude_rad - targets_.longitude_rad);
  f[2] = wrap_pi(e.azimuth_rad - targets_.azimuth_rad);
  f[3] = e.flight_path_angle_rad - targets_.flight_path_angle_rad;
  // Rows of the entry Jacobian in the order of F: altitude 0, longitude 1, azimuth 5, fpa 4.
  const int rows[4] = {0, 1, 5, 4};
  Vec6 origin_rate = Vec6::Zero();
  if (origin_.state) {
    const Vec6 o = origin_.state_at(p.t);
    origin_rate << o.tail<3>(), origin_.acceleration_at(p.t);
  }
  for (int i = 0; i < 4; ++i) {
    const auto jr = j.row(rows[i]);
    u.block<1, 3>(i, c.layout.r(point_)) = jr.segment<3>(0);
    u.block<1, 3>(i, c.layout.v_minus(point_)) = jr.segment<3>(3);
    u(i, c.layout.t(point_)) = jr[6] + jr.head<6>().dot(origin_rate);
  }
}

VecX EntryInterfaceConstraint::tolerances() const {
  VecX t(4);
  t << targets_.altitude_tolerance_m, targets_.angle_tolerance_rad, targets_.angle_tolerance_rad,
      targets_.angle_tolerance_rad;
  return t;
}

std::vector<std::string> EntryInterfaceConstraint::row_names() const {
  return {"entry_altitude_m", "entry_longitude_rad", "entry_azimuth_rad",
          "entry_flight_path_angle_rad"};
}

std::vector<ConstraintRecord> EntryInterfaceConstraint::records(const ConstraintContext& c) const {
  const auto& p = c.points[static_cast<std::size_t>(point_)];
  const EntryState e = achieved(p);
  const double d = constants::kRadToDeg;
  const double at = targets_.angle_tolerance_rad * d;
  auto wrap_near = [](double value, double target) { return target + wrap_pi(value - target); };
  const double lon = wrap_near(e.longitude_rad, targets_.longitude_rad) * d;
  const double az = wrap_near(e.azimuth_rad, targets_.azimuth_rad) * d;
  return {
      {"entry_altitude_km", e.altitude_m / 1000.0, targets_.altitude_m / 1000.0,
       targets_.altitude_tolerance_m / 1000.0,
       std::abs(e.altitude_m - targets_.altitude_m) <= targets_.altitude_tolerance_m, "equality"},
      {"entry_longitude_deg", lon, targets_.longitude_rad * d, at,
       std::abs(lon - targets_.longitude_rad * d) <= at, "equality"},
      {"entry_azimuth_deg", az, targets_.azimuth_rad * d, at,
       std::abs(az - targets_.azimuth_rad * d) <= at, "equality"},
      {"entry_flight_path_angle_deg", e.flight_path_angle_rad * d,
       targets_.flight_path_angle_rad * d, at,
       std::abs(e.flight_path_angle_rad - targets_.flight_path_angle_rad) <=
           targets_.angle_tolerance_rad,
       "equality"},
  };
}

}  // namespace targetkit::targeting
