// Flight angles in a local (east, north, up) frame and the sampled descent solution
// (descent/flight_angles.hpp).
#include "targetkit/descent/flight_angles.hpp"

#include <algorithm>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::descent {

using constants::kRadToDeg;
using constants::kTwoPi;

DirectionAngles enu_direction_angles(const Vec3& d) {
  DirectionAngles out;
  const double dn = d.norm();
  if (!(dn > 0.0)) return out;
  const double horizontal = std::hypot(d.x(), d.y());
  out.pitch_rad = std::atan2(d.z(), horizontal);
  double az = std::atan2(d.x(), d.y());
  if (az < 0.0) az += kTwoPi;
  out.azimuth_rad = horizontal > 1e-12 * dn ? az : 0.0;
  return out;
}

double angle_of_attack_rad(const Vec3& a, const Vec3& v) {
  const double an = a.norm(), vn = v.norm();
  if (!(an > 0.0 && vn > 0.0)) return 0.0;
  return std::acos(std::clamp(-a.dot(v) / (an * vn), -1.0, 1.0));
}

std::vector<FlatSample> flat_samples(const DescentSolution& sol, int count) {
  if (count < 2) {
    throw InputError("flat_samples: count must be at least 2, got " + std::to_string(count));
  }
  std::vector<FlatSample> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    const double t = sol.time_of_flight * i / (count - 1);
    const auto smp = sol.state_at(t);
    const Vec3& r = smp.position;
    const Vec3& v = smp.velocity;
    const Vec3& a = smp.thrust_accel;
    const DirectionAngles va = enu_direction_angles(v), aa = enu_direction_angles(a);
    FlatSample s;
    s.t_s = t;
    s.position_m = r;
    s.velocity_mps = v;
    s.range_m = std::hypot(r.x(), r.y());
    s.speed_mps = v.norm();
    s.flight_path_angle_deg = va.pitch_rad * kRadToDeg;
    s.thrust_pitch_deg = aa.pitch_rad * kRadToDeg;
    s.thrust_azimuth_deg = aa.azimuth_rad * kRadToDeg;
    s.angle_of_attack_deg = angle_of_attack_rad(a, v) * kRadToDeg;
    s.time_to_go_s = sol.time_of_flight - t;
    s.thrust_accel_mps2 = a.norm();
    out.push_back(s);
  }
  return out;
}

const std::vector<std::string>& flight_sample_columns() {
  static const std::vector<std::string> kColumns = {"t_s",
                                                    "east_m",
                                                    "north_m",
                                                    "altitude_m",
                                                    "range_m",
                                                    "speed_mps",
                                                    "flight_path_angle_deg",
                                                    "thrust_pitch_deg",
                                                    "thrust_azimuth_deg",
                                                    "angle_of_attack_deg",
                                                    "time_to_go_s",
                                                    "thrust_accel_mps2"};
  return kColumns;
}

const std::vector<std::string>& flat_sample_columns() {
  static const std::vector<std::string> kColumns = [] {
    std::vector<std::string> v = flight_sample_columns();
    v.insert(v.end(), {"vx_mps", "vy_mps", "vz_mps"});
    return v;
  }();
  return kColumns;
}

std::vector<double> to_row(const FlatSample& s) {
  return {s.t_s,
          s.position_m.x(),
          s.position_m.y(),
          s.position_m.z(),
          s.range_m,
          s.speed_mps,
          s.flight_path_angle_deg,
          s.thrust_pitch_deg,
          s.thrust_azimuth_deg,
          s.angle_of_attack_deg,
          s.time_to_go_s,
          s.thrust_accel_mps2,
          s.velocity_mps.x(),
          s.velocity_mps.y(),
          s.velocity_mps.z()};
}

}  // namespace targetkit::descent
