#pragma once
/// @file WGS-84 geodesy: geodetic longitude/latitude/height <-> Earth-fixed (ITRF) Cartesian
/// through ERFA (eraGd2gc / eraGc2gd with ERFA_WGS84), topocentric East-North-Up axes, and the
/// partial derivatives of geodetic coordinates with respect to the Earth-fixed position.
/// In Targetkit "ECEF" means ITRF; all lengths in metres, angles in radians.
#include "targetkit/core/types.hpp"

namespace targetkit {

/// Geodetic coordinates on the WGS-84 ellipsoid (a = 6378137 m, 1/f = 298.257223563).
struct Geodetic {
  double longitude_rad = 0.0;  ///< east longitude, (-pi, pi]
  double latitude_rad = 0.0;   ///< geodetic latitude (angle of the ellipsoid normal), [-pi/2, pi/2]
  double height_m = 0.0;       ///< height above the ellipsoid along the normal [m]
};

/// Earth-fixed (ITRF) position [m] of a geodetic point (eraGd2gc, WGS-84).
/// @throws InputError for a non-finite field or |latitude| > pi/2.
Vec3 geodetic_to_itrf(const Geodetic& point);

/// Geodetic coordinates of an Earth-fixed (ITRF) position [m] (eraGc2gd, WGS-84; Fukushima 2006).
/// @throws InputError for a non-finite position or one ERFA rejects (too close to the center).
Geodetic itrf_to_geodetic(const Vec3& r_itrf);

/// Geocentric latitude asin(z/|r|) [rad] of an Earth-fixed position. @throws InputError at r = 0.
double geocentric_latitude(const Vec3& r_itrf);

/// Radii of curvature of WGS-84 at geodetic latitude `latitude_rad` [m]:
/// meridian M = a(1-e^2)/(1-e^2 sin^2 phi)^1.5 and prime vertical N = a/sqrt(1-e^2 sin^2 phi).
double wgs84_meridian_radius(double latitude_rad);
double wgs84_prime_vertical_radius(double latitude_rad);

/// Rotation whose columns are the East, North, Up unit vectors, in the axes of a body-fixed
/// frame (the ITRF for the Earth), at a longitude/latitude: r_fixed = enu_to_fixed_matrix * r_enu.
/// Up is the direction of that latitude: the ellipsoid normal for a geodetic latitude, the
/// radius for a geocentric one (a sphere's).
Mat3 enu_to_fixed_matrix(double longitude_rad, double latitude_rad);

/// (East, North, Up) components of a velocity given by its speed [m/s], flight-path angle above
/// the local horizontal and azimuth from north toward east [rad]: the one conversion of these
/// angles to a vector (the angles of a vector: descent/flight_angles.hpp).
Vec3 enu_velocity(double speed_mps, double flight_path_rad, double azimuth_rad);

/// Topocentric East-North-Up coordinates [m] of the Earth-fixed point `r_itrf` seen from `site`.
Vec3 itrf_to_enu(const Vec3& r_itrf, const Geodetic& site);
/// Earth-fixed (ITRF) position of the topocentric ENU point `r_enu` [m] seen from `site`.
Vec3 enu_to_itrf(const Vec3& r_enu, const Geodetic& site);

/// Partial derivatives of (longitude, latitude, height) with respect to the ITRF position,
/// rows in that order [rad/m, rad/m, m/m]. With E, N, U the local axes at the geodetic point,
/// d(lon)/dr = E^T / ((N_r + h) cos(lat)), d(lat)/dr = N^T / (M_r + h), d(h)/dr = U^T
/// (the ellipsoid normal), from r = P(lat, lon) + h U(lat, lon).
/// @throws NumericalError on the polar axis, where longitude has no derivative.
Mat3 itrf_to_geodetic_jacobian(const Vec3& r_itrf);

}  // namespace targetkit
