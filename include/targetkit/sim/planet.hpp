#pragma once
/// @file Rotating spherical planet of the closed-loop landing simulation (Rea & Bishop section
/// XII, Table 4) and the frames of that simulation:
///  - planet-fixed (rotating) frame: origin at the planet's centre, z along the spin axis,
///    x through latitude 0 / longitude 0; rotates at `rotation_rate` about z relative to
///  - the inertial frame, whose axes coincide with the planet-fixed axes at t = 0;
///  - the topocentric frame of a landing site: X east, Y north, Z up (along the site's radius),
///    origin on the sphere's surface below the site, fixed to the planet (the guidance frame
///    of Rea & Bishop section XII).
/// Latitudes are geocentric (selenographic on a sphere), longitudes east-positive. SI units,
/// angles in radians unless a name says `_deg`.
#include "targetkit/core/geodesy.hpp"
#include "targetkit/core/types.hpp"
#include "targetkit/descent/flight_angles.hpp"

namespace targetkit::sim {

/// A spherical planet with an inverse-square gravity field rotating uniformly about its z axis.
struct Planet {
  double gm = 4.9028e12;       ///< gravitational parameter GM [m^3/s^2]
  double radius = 1737400.0;   ///< equatorial (sphere) radius R [m]
  double rotation_rate = 0.0;  ///< sidereal rotation rate omega [rad/s]

  /// GM / R^2 [m/s^2].
  [[nodiscard]] double surface_gravity() const { return gm / (radius * radius); }
  /// Angular velocity vector (0, 0, omega) in planet-fixed (and inertial) axes [rad/s].
  [[nodiscard]] Vec3 spin() const { return Vec3(0.0, 0.0, rotation_rate); }
  /// @throws InputError naming the field when gm or radius is not finite and > 0, or the
  /// rotation rate is not finite.
  void validate() const;
};

/// The Moon of Rea & Bishop Table 4: R = 1737.4 km, GM = 4.9028e3 km^3/s^2, sidereal
/// rotation period 655.728 h (omega = 2 pi / (655.728 * 3600) rad/s).
Planet rea_bishop_moon();

/// Inertial -> planet-fixed rotation at time t [s]: r_fixed = M r_inertial (a rotation by
/// omega t about z).
Mat3 inertial_to_fixed_matrix(const Planet& planet, double t);

/// Inertial state -> planet-fixed state at time t: r' = M r, v' = M (v - omega x r).
/// The planet-fixed velocity is the planet-relative velocity.
Vec6 inertial_to_fixed(const Vec6& x_inertial, const Planet& planet, double t);
/// Planet-fixed state -> inertial state at time t (exact inverse of inertial_to_fixed).
Vec6 fixed_to_inertial(const Vec6& x_fixed, const Planet& planet, double t);

/// Geocentric latitude, longitude and altitude above the sphere of a planet-fixed position.
struct SphericalPoint {
  double latitude_rad = 0.0;   ///< asin(z / |r|), [-pi/2, pi/2]
  double longitude_rad = 0.0;  ///< atan2(y, x), (-pi, pi]
  double altitude_m = 0.0;     ///< |r| - R [m]
};
/// @throws InputError for a non-finite position or r = 0.
SphericalPoint fixed_to_spherical(const Vec3& r_fixed, const Planet& planet);
/// Planet-fixed position of a point at the given latitude, longitude [rad] and altitude [m].
Vec3 spherical_to_fixed(double latitude_rad, double longitude_rad, double altitude_m,
                        const Planet& planet);

// East, North, Up axes at a latitude / longitude: targetkit::enu_to_fixed_matrix(longitude,
// latitude) (core/geodesy.hpp), with the geocentric latitude of the sphere.

/// The topocentric frame of a landing site (X east, Y north, Z up; origin on the surface).
struct TopocentricFrame {
  double latitude_rad = 0.0;
  double longitude_rad = 0.0;
  Vec3 origin_fixed = Vec3::Zero();      ///< surface point below the site, planet-fixed [m]
  Mat3 enu_to_fixed = Mat3::Identity();  ///< columns E, N, U in planet-fixed axes
};
/// Frame at a site's latitude / longitude [rad] on the sphere of `planet`.
/// @throws InputError for a non-finite angle or |latitude| >= pi/2 (east/north undefined).
TopocentricFrame topocentric_frame(double latitude_rad, double longitude_rad, const Planet& planet);

/// Planet-fixed state -> topocentric state: position relative to the frame origin and the
/// planet-relative velocity, both in (east, north, up) components.
Vec6 fixed_to_topocentric(const Vec6& x_fixed, const TopocentricFrame& frame);
/// Topocentric state -> planet-fixed state (exact inverse).
Vec6 topocentric_to_fixed(const Vec6& x_topo, const TopocentricFrame& frame);

/// Planet-relative motion described in the local horizontal frame at the vehicle.
struct LocalMotion {
  double speed_mps = 0.0;             ///< |v_rel| [m/s]
  double flight_path_rad = 0.0;       ///< angle of v_rel above the local horizontal [rad]
  double azimuth_rad = 0.0;           ///< heading from local north toward east, [0, 2 pi) [rad]
  double altitude_rate_mps = 0.0;     ///< v_rel . r_hat [m/s]
  double horizontal_speed_mps = 0.0;  ///< |v_rel - (v_rel . r_hat) r_hat| [m/s]
};
/// @param x_fixed planet-fixed state (velocity = planet-relative velocity).
LocalMotion local_motion(const Vec6& x_fixed);

/// Pitch above the local horizontal [rad] and azimuth from local north toward east [rad] of a
/// planet-fixed direction `d` at position `r_fixed` (descent::enu_direction_angles of its
/// east, north, up components at the vehicle); (0, 0) for d = 0.
using LocalAngles = descent::DirectionAngles;
LocalAngles local_angles(const Vec3& r_fixed, const Vec3& d_fixed);

/// Rotating-frame equations of motion of a point mass in the inverse-square field:
/// a = -GM r/|r|^3 - 2 omega x v - omega x (omega x r) + a_T (planet-fixed components).
Vec6 fixed_frame_derivative(const Vec6& x_fixed, const Vec3& thrust_accel_fixed,
                            const Planet& planet);

/// Guidance gravity of Rea & Bishop eq 109 in the topocentric frame:
/// g_GD = (0, 0, -g_o + V_h^2 / |r|), V_h the inertial velocity in the local horizontal plane
/// at the vehicle (v_inertial = v_rel + omega x r) and |r| the radial distance.
/// @param g_o  surface gravity magnitude used by guidance [m/s^2] (Table 3: 1.635).
/// @param centripetal  false drops the V_h^2 / |r| term.
Vec3 guidance_gravity(const Vec6& x_fixed, const Planet& planet, double g_o, bool centripetal);

}  // namespace targetkit::sim
