#include "targetkit/descent/problem.hpp"

#include <fmt/format.h>

#include <cmath>
#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/core/geodesy.hpp"

namespace targetkit::descent {

namespace {

void check_finite(const Vec3& v, const char* name) {
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(fmt::format("{}[{}] must be finite; received {}", name, i, v[i]));
    }
  }
}

}  // namespace

void validate(const DescentProblem& p, bool require_constant) {
  check_finite(p.position, "position");
  check_finite(p.velocity, "velocity");
  check_finite(p.target_position, "target_position");
  check_finite(p.target_velocity, "target_velocity");
  check_finite(p.gravity, "gravity");
  if (!std::isfinite(p.surface_z)) {
    throw InputError(fmt::format("surface_z must be finite; received {}", p.surface_z));
  }
  if (!std::isfinite(p.accel.max) || !(p.accel.max > 0.0)) {
    throw InputError(fmt::format(
        "accel.max (thrust acceleration a_Tmax) must be finite and > 0 m/s^2; received {}",
        p.accel.max));
  }
  if (!require_constant) {
    if (!std::isfinite(p.accel.min) || p.accel.min < 0.0) {
      throw InputError(fmt::format(
          "accel.min (thrust acceleration a_Tmin) must be finite and >= 0 m/s^2; received {}",
          p.accel.min));
    }
    if (p.accel.min > p.accel.max) {
      throw InputError(fmt::format("accel.min must be <= accel.max = {} m/s^2; received {}",
                                   p.accel.max, p.accel.min));
    }
  }
  const bool full = p.sigma.all_position() && p.sigma.all_velocity();
  const bool vel_only = p.sigma.no_position() && p.sigma.all_velocity();
  const bool any =
      !p.sigma.no_position() || p.sigma.velocity[0] || p.sigma.velocity[1] || p.sigma.velocity[2];
  if (!any) {
    throw InputError(fmt::format(
        "sigma (eq 6 switches): at least one final position or velocity component must be "
        "constrained; received position {}{}{} velocity {}{}{}",
        int(p.sigma.position[0]), int(p.sigma.position[1]), int(p.sigma.position[2]),
        int(p.sigma.velocity[0]), int(p.sigma.velocity[1]), int(p.sigma.velocity[2])));
  }
  if (!require_constant && !full && !vel_only) {
    throw InputError(fmt::format(
        "sigma (eq 6 switches): the bounded-thrust solver supports all position and all "
        "velocity on, or all position off and all velocity on (per-component switches: "
        "constant thrust acceleration only); received position {}{}{} velocity {}{}{}",
        int(p.sigma.position[0]), int(p.sigma.position[1]), int(p.sigma.position[2]),
        int(p.sigma.velocity[0]), int(p.sigma.velocity[1]), int(p.sigma.velocity[2])));
  }
}

Vec6 topocentric_state(double range_north_m, double range_east_m, double altitude_m,
                       double speed_mps, double flight_path_rad, double azimuth_rad) {
  const double v[] = {range_north_m, range_east_m,    altitude_m,
                      speed_mps,     flight_path_rad, azimuth_rad};
  const char* names[] = {"range_north_m", "range_east_m",    "altitude_m",
                         "speed_mps",     "flight_path_rad", "azimuth_rad"};
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(fmt::format("{} must be finite; received {}", names[i], v[i]));
    }
  }
  if (speed_mps < 0.0) {
    throw InputError(fmt::format("speed_mps must be >= 0; received {}", speed_mps));
  }
  Vec6 s;
  s << range_east_m, range_north_m, altitude_m,
      enu_velocity(speed_mps, flight_path_rad, azimuth_rad);
  return s;
}

}  // namespace targetkit::descent
