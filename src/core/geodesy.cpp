/// @file WGS-84 geodesy through ERFA.
#include "targetkit/core/geodesy.hpp"

#include <erfa.h>
#include <erfam.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit {
namespace {

constexpr double kA = constants::kEarthEquatorialRadius;
constexpr double kF = constants::kEarthFlattening;
constexpr double kE2 = kF * (2.0 - kF);

}  // namespace

Vec3 geodetic_to_itrf(const Geodetic& p) {
  if (!std::isfinite(p.longitude_rad) || !std::isfinite(p.latitude_rad) ||
      !std::isfinite(p.height_m))
    throw InputError("geodetic_to_itrf: longitude, latitude and height must be finite, got " +
                     message_number(p.longitude_rad) + ", " + message_number(p.latitude_rad) +
                     ", " + message_number(p.height_m));
  if (std::abs(p.latitude_rad) > constants::kPi / 2.0 + 1e-15)
    throw InputError("geodetic_to_itrf: latitude must be in [-pi/2, pi/2] rad, got " +
                     message_number(p.latitude_rad));
  double xyz[3];
  const double lat = std::clamp(p.latitude_rad, -constants::kPi / 2.0, constants::kPi / 2.0);
  if (eraGd2gc(ERFA_WGS84, p.longitude_rad, lat, p.height_m, xyz) != 0)
    throw InputError("geodetic_to_itrf: ERFA eraGd2gc rejected height " +
                     message_number(p.height_m) + " m");
  return {xyz[0], xyz[1], xyz[2]};
}

Geodetic itrf_to_geodetic(const Vec3& r) {
  if (!r.allFinite())
    throw InputError("itrf_to_geodetic: position must be finite, got (" + message_number(r.x()) +
                     ", " + message_number(r.y()) + ", " + message_number(r.z()) + ") m");
  double xyz[3] = {r.x(), r.y(), r.z()};
  Geodetic g;
  if (eraGc2gd(ERFA_WGS84, xyz, &g.longitude_rad, &g.latitude_rad, &g.height_m) != 0)
    throw InputError("itrf_to_geodetic: position (" + message_number(r.x()) + ", " +
                     message_number(r.y()) + ", " + message_number(r.z()) +
                     ") m is too close to the Earth's center for geodetic coordinates");
  return g;
}

double geocentric_latitude(const Vec3& r) {
  const double n = r.norm();
  if (!(n > 0.0) || !std::isfinite(n))
    throw InputError("geocentric_latitude: |r| must be finite and > 0, got " + message_number(n) +
                     " m");
  return std::asin(std::clamp(r.z() / n, -1.0, 1.0));
}

double wgs84_meridian_radius(double lat) {
  const double s = std::sin(lat);
  const double w = 1.0 - kE2 * s * s;
  return kA * (1.0 - kE2) / (w * std::sqrt(w));
}

double wgs84_prime_vertical_radius(double lat) {
  const double s = std::sin(lat);
  return kA / std::sqrt(1.0 - kE2 * s * s);
}

Mat3 enu_to_fixed_matrix(double lon, double lat) {
  const double sl = std::sin(lon), cl = std::cos(lon), sp = std::sin(lat), cp = std::cos(lat);
  Mat3 m;
  m.col(0) << -sl, cl, 0.0;
  m.col(1) << -sp * cl, -sp * sl, cp;
  m.col(2) << cp * cl, cp * sl, sp;
  return m;
}

Vec3 enu_velocity(double speed, double fpa, double az) {
  return {speed * std::cos(fpa) * std::sin(az), speed * std::cos(fpa) * std::cos(az),
          speed * std::sin(fpa)};
}

Vec3 itrf_to_enu(const Vec3& r_itrf, const Geodetic& site) {
  const Vec3 origin = geodetic_to_itrf(site);
  return enu_to_fixed_matrix(site.longitude_rad, site.latitude_rad).transpose() * (r_itrf - origin);
}

Vec3 enu_to_itrf(const Vec3& r_enu, const Geodetic& site) {
  const Vec3 origin = geodetic_to_itrf(site);
  return origin + enu_to_fixed_matrix(site.longitude_rad, site.latitude_rad) * r_enu;
}

Mat3 itrf_to_geodetic_jacobian(const Vec3& r) {
  const Geodetic g = itrf_to_geodetic(r);
  const Mat3 enu = enu_to_fixed_matrix(g.longitude_rad, g.latitude_rad);
  const double rho = (wgs84_prime_vertical_radius(g.latitude_rad) + g.height_m) *
                     std::cos(g.latitude_rad);  // distance from the polar axis
  if (!(std::abs(rho) > 1e-6))
    throw NumericalError(
        "itrf_to_geodetic_jacobian: position on the polar axis, longitude has "
        "no derivative");
  Mat3 j;
  j.row(0) = enu.col(0).transpose() / rho;
  j.row(1) = enu.col(1).transpose() / (wgs84_meridian_radius(g.latitude_rad) + g.height_m);
  j.row(2) = enu.col(2).transpose();
  return j;
}

}  // namespace targetkit
