#include "targetkit/sim/planet.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit::sim {

using constants::kPi;
using constants::kTwoPi;

void Planet::validate() const {
  if (!std::isfinite(gm) || !(gm > 0.0)) {
    throw InputError(fmt::format("planet gm must be finite and > 0 m^3/s^2; received {}", gm));
  }
  if (!std::isfinite(radius) || !(radius > 0.0)) {
    throw InputError(fmt::format("planet radius must be finite and > 0 m; received {}", radius));
  }
  if (!std::isfinite(rotation_rate)) {
    throw InputError(
        fmt::format("planet rotation_rate must be finite (rad/s); received {}", rotation_rate));
  }
}

Planet rea_bishop_moon() {
  // Rea & Bishop Table 4.
  Planet p;
  p.gm = 4.9028e3 * 1e9;
  p.radius = 1737.4e3;
  p.rotation_rate = kTwoPi / (655.728 * 3600.0);
  return p;
}

Mat3 inertial_to_fixed_matrix(const Planet& planet, double t) {
  const double a = planet.rotation_rate * t;
  const double c = std::cos(a), s = std::sin(a);
  Mat3 m;
  m << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

Vec6 inertial_to_fixed(const Vec6& x, const Planet& planet, double t) {
  const Mat3 m = inertial_to_fixed_matrix(planet, t);
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  Vec6 out;
  out.head<3>() = m * r;
  out.tail<3>() = m * (v - planet.spin().cross(r));
  return out;
}

Vec6 fixed_to_inertial(const Vec6& x, const Planet& planet, double t) {
  const Mat3 mt = inertial_to_fixed_matrix(planet, t).transpose();
  const Vec3 r = mt * x.head<3>();
  Vec6 out;
  out.head<3>() = r;
  out.tail<3>() = mt * x.tail<3>() + planet.spin().cross(r);
  return out;
}

SphericalPoint fixed_to_spherical(const Vec3& r, const Planet& planet) {
  const double n = r.norm();
  if (!std::isfinite(n) || n == 0.0) {
    throw InputError(
        fmt::format("planet-fixed position must be finite and non-zero; received ({}, {}, {}) m",
                    r.x(), r.y(), r.z()));
  }
  SphericalPoint p;
  p.latitude_rad = std::asin(std::clamp(r.z() / n, -1.0, 1.0));
  p.longitude_rad = std::atan2(r.y(), r.x());
  p.altitude_m = n - planet.radius;
  return p;
}

Vec3 spherical_to_fixed(double lat, double lon, double alt, const Planet& planet) {
  const double rr = planet.radius + alt;
  return {rr * std::cos(lat) * std::cos(lon), rr * std::cos(lat) * std::sin(lon),
          rr * std::sin(lat)};
}

TopocentricFrame topocentric_frame(double lat, double lon, const Planet& planet) {
  if (!std::isfinite(lat) || !(std::abs(lat) < 0.5 * kPi)) {
    throw InputError(
        fmt::format("landing site latitude must be finite and in (-90, 90) deg; received {} deg",
                    lat * constants::kRadToDeg));
  }
  if (!std::isfinite(lon)) {
    throw InputError(fmt::format("landing site longitude must be finite; received {} deg",
                                 lon * constants::kRadToDeg));
  }
  TopocentricFrame f;
  f.latitude_rad = lat;
  f.longitude_rad = lon;
  f.enu_to_fixed = enu_to_fixed_matrix(lon, lat);
  f.origin_fixed = planet.radius * f.enu_to_fixed.col(2);
  return f;
}

Vec6 fixed_to_topocentric(const Vec6& x, const TopocentricFrame& f) {
  Vec6 out;
  out.head<3>() = f.enu_to_fixed.transpose() * (x.head<3>() - f.origin_fixed);
  out.tail<3>() = f.enu_to_fixed.transpose() * x.tail<3>();
  return out;
}

Vec6 topocentric_to_fixed(const Vec6& x, const TopocentricFrame& f) {
  Vec6 out;
  out.head<3>() = f.origin_fixed + f.enu_to_fixed * x.head<3>();
  out.tail<3>() = f.enu_to_fixed * x.tail<3>();
  return out;
}

LocalMotion local_motion(const Vec6& x) {
  LocalMotion m;
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  const double rn = r.norm();
  m.speed_mps = v.norm();
  if (!(rn > 0.0)) return m;
  const Vec3 up = r / rn;
  m.altitude_rate_mps = v.dot(up);
  const Vec3 h = v - m.altitude_rate_mps * up;
  m.horizontal_speed_mps = h.norm();
  m.flight_path_rad = std::atan2(m.altitude_rate_mps, m.horizontal_speed_mps);
  const LocalAngles a = local_angles(r, v);
  m.azimuth_rad = a.azimuth_rad;
  return m;
}

LocalAngles local_angles(const Vec3& r, const Vec3& d) {
  const double rn = r.norm(), dn = d.norm();
  if (!(rn > 0.0) || !(dn > 0.0)) return {};
  const Vec3 up = r / rn;
  // local east / north at the vehicle; at a pole east is taken along +y
  Vec3 east = Vec3::UnitZ().cross(up);
  if (east.norm() < 1e-12) east = Vec3::UnitY();
  east.normalize();
  const Vec3 north = up.cross(east);
  return descent::enu_direction_angles(Vec3(d.dot(east), d.dot(north), d.dot(up)));
}

Vec6 fixed_frame_derivative(const Vec6& x, const Vec3& a_t, const Planet& planet) {
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  const double rn2 = r.squaredNorm();
  const double rn = std::sqrt(rn2);
  const double w = planet.rotation_rate;
  // omega x v = w (-vy, vx, 0);  omega x (omega x r) = -w^2 (x, y, 0)
  Vec3 a = -planet.gm / (rn2 * rn) * r + a_t;
  a.x() += 2.0 * w * v.y() + w * w * r.x();
  a.y() += -2.0 * w * v.x() + w * w * r.y();
  Vec6 d;
  d.head<3>() = v;
  d.tail<3>() = a;
  return d;
}

Vec3 guidance_gravity(const Vec6& x, const Planet& planet, double g_o, bool centripetal) {
  Vec3 g(0.0, 0.0, -g_o);
  if (!centripetal) return g;
  const Vec3 r = x.head<3>();
  const double rn = r.norm();
  if (!(rn > 0.0)) return g;
  const Vec3 v_in = x.tail<3>() + planet.spin().cross(r);
  const Vec3 up = r / rn;
  const Vec3 vh = v_in - v_in.dot(up) * up;
  g.z() += vh.squaredNorm() / rn;  // Rea & Bishop eq 109
  return g;
}

}  // namespace targetkit::sim
