#pragma once
/// @file The fuel-optimal powered-descent subproblem of Rea & Bishop, section III: uniform
/// gravity, free final time, final position / velocity constraints with on/off switches
/// (eq 6) and thrust-acceleration magnitude bounds (eq 5), performance index int a_T dt (eq 2).
///
/// Frame: a flat topocentric frame, X east, Y north, Z up, origin at zero altitude (the
/// paper's "inertial frame" of section VI and the guidance frame of section XII). SI units.
#include <array>

#include "targetkit/core/types.hpp"

namespace targetkit::descent {

/// On/off switches sigma of Rea & Bishop eq 6 (true = the component is constrained).
struct ConstraintSwitches {
  std::array<bool, 3> position{true, true, true};  ///< sigma_Rx, sigma_Ry, sigma_Rz
  std::array<bool, 3> velocity{true, true, true};  ///< sigma_Vx, sigma_Vy, sigma_Vz

  [[nodiscard]] bool all_position() const { return position[0] && position[1] && position[2]; }
  [[nodiscard]] bool no_position() const { return !position[0] && !position[1] && !position[2]; }
  [[nodiscard]] bool all_velocity() const { return velocity[0] && velocity[1] && velocity[2]; }
};

/// Thrust-acceleration magnitude limits a_Tmin <= a_T <= a_Tmax [m/s^2], constant in time
/// (Rea & Bishop eq 5 with constant limits, section V).
struct ThrustAccelBounds {
  double min = 0.0;  ///< a_Tmin [m/s^2], >= 0
  double max = 0.0;  ///< a_Tmax [m/s^2], > 0, >= min
};

/// One powered-descent problem (Rea & Bishop section III).
struct DescentProblem {
  Vec3 position = Vec3::Zero();         ///< R_o [m], topocentric (X east, Y north, Z up)
  Vec3 velocity = Vec3::Zero();         ///< V_o [m/s], same frame
  Vec3 target_position = Vec3::Zero();  ///< R_fs [m]
  Vec3 target_velocity = Vec3::Zero();  ///< V_fs [m/s]
  ConstraintSwitches sigma;             ///< eq 6
  Vec3 gravity{0.0, 0.0, -1.635};       ///< uniform gravity g [m/s^2] (default: Table 3)
  ThrustAccelBounds accel{0.0, 5.5};    ///< thrust-acceleration bounds [m/s^2]
  /// Height of the surface in the Z axis [m]: a trajectory with Z below it anywhere on the
  /// arc is flagged (the solution itself is not constrained, paper section XIII item 4).
  double surface_z = 0.0;
};

/// Checks every field for finiteness and range.
/// @param require_constant  the constant-acceleration solver uses accel.max only and does
///        not look at accel.min.
/// @throws InputError naming the parameter, the valid range and the value received:
///         NaN/Inf anywhere, accel.max <= 0, accel.min < 0, accel.min > accel.max, no sigma
///         switch on at all, or (bounded solver, require_constant = false) a sigma combination
///         other than {all position, all velocity} or {no position, all velocity}.
void validate(const DescentProblem& problem, bool require_constant);

/// Topocentric state from the paper's Table 1 quantities (Rea & Bishop Table 1): range north
/// and east of the target [m], altitude [m], speed [m/s], flight-path angle gamma [rad]
/// (positive up) and azimuth psi [rad] (from north toward east).
/// Returns (position, velocity) stacked, X east, Y north, Z up.
/// @throws InputError for a NaN/Inf argument or a negative speed.
Vec6 topocentric_state(double range_north_m, double range_east_m, double altitude_m,
                       double speed_mps, double flight_path_rad, double azimuth_rad);

}  // namespace targetkit::descent
