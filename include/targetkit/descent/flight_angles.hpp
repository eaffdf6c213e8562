#pragma once
/// @file Flight-path angle, thrust pitch and azimuth, and angle of attack in a local
/// (east, north, up) frame: the one home of these angles, for the sampled descent solution
/// (the powered_descent kind's trajectory) and the closed-loop landing's samples
/// (sim::local_angles, sim::LandingSample).
#include <string>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/descent/solution.hpp"

namespace targetkit::descent {

/// Pitch above the local horizontal [rad] and azimuth from north toward east, in [0, 2 pi)
/// [rad], of a direction.
struct DirectionAngles {
  double pitch_rad = 0.0;
  double azimuth_rad = 0.0;
};

/// The angles of a direction given by its (east, north, up) components; (0, 0) for d = 0, and
/// azimuth 0 for a vertical d (horizontal part at most 1e-12 |d|).
DirectionAngles enu_direction_angles(const Vec3& d_enu);

/// Angle of attack [rad]: between the thrust acceleration and the opposite of the velocity (0:
/// thrust straight against the velocity), in [0, pi]; 0 when either vector is zero. Any axes,
/// the same for both vectors.
double angle_of_attack_rad(const Vec3& thrust_accel, const Vec3& velocity);

/// One sample of a descent solution in its topocentric frame (X east, Y north, Z up; flat):
/// the powered_descent kind's trajectory row (angles in degrees).
struct FlatSample {
  double t_s = 0.0;
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  double range_m = 0.0;                ///< horizontal distance from the target, hypot(X, Y)
  double speed_mps = 0.0;              ///< |v|
  double flight_path_angle_deg = 0.0;  ///< pitch of the velocity (0 at rest)
  double thrust_pitch_deg = 0.0;       ///< of the thrust acceleration (0 without thrust)
  double thrust_azimuth_deg = 0.0;     ///< of the thrust acceleration, [0, 360)
  double angle_of_attack_deg = 0.0;
  double time_to_go_s = 0.0;
  double thrust_accel_mps2 = 0.0;  ///< |a_T|
};

/// `count` >= 2 samples evenly spaced from the start of the arc to the time of flight, from
/// the closed-form state (DescentSolution::state_at). @throws InputError unless count >= 2.
std::vector<FlatSample> flat_samples(const DescentSolution& solution, int count);
/// The first twelve trajectory.csv columns of the descent and landing samples: t_s, east_m,
/// north_m, altitude_m, range_m, speed_mps, flight_path_angle_deg, thrust_pitch_deg,
/// thrust_azimuth_deg, angle_of_attack_deg, time_to_go_s, thrust_accel_mps2.
const std::vector<std::string>& flight_sample_columns();
/// trajectory.csv's column names of a FlatSample, in the order of to_row():
/// flight_sample_columns(), then vx_mps, vy_mps, vz_mps.
const std::vector<std::string>& flat_sample_columns();
std::vector<double> to_row(const FlatSample& sample);

}  // namespace targetkit::descent
