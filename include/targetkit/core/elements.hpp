#pragma once
/// @file State forms: Keplerian elements, the spherical form of OPBURN (NASA TN D-7882 Table I),
/// and the Earth-fixed entry-interface form of Orion (Scarritt, Marchand & Weeks, "geodetic
/// altitude, longitude, geocentric azimuth, geocentric flight path angle") with its analytic
/// Jacobian. Definitions in docs/frames.md. SI units, angles in radians.
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit {

/// Angle wrapped to (-pi, pi] [rad] (an angle difference).
double wrap_pi(double a);
/// Angle wrapped to [0, 2 pi) [rad].
double wrap_2pi(double a);

/// Classical orbital elements of a conic (elliptic or hyperbolic; parabolic is not represented).
/// Limits: equatorial orbits (sin i < 1e-11) have raan = 0 and argp measured from the x axis
/// (longitude of periapsis); circular orbits (e < 1e-11) have argp = 0 and the true anomaly is
/// measured from the node (argument of latitude), or from the x axis when also equatorial (true
/// longitude). Angles are measured in the direction of motion.
struct KeplerianElements {
  double semi_major_axis_m = 0.0;  ///< a > 0 elliptic, a < 0 hyperbolic [m]
  double eccentricity = 0.0;       ///< e >= 0, e != 1
  double inclination_rad = 0.0;    ///< [0, pi]
  double raan_rad = 0.0;           ///< right ascension of the ascending node, [0, 2 pi)
  double arg_periapsis_rad = 0.0;  ///< argument of periapsis, [0, 2 pi)
  double true_anomaly_rad = 0.0;   ///< [0, 2 pi)
};

/// Inclination of the orbit through `state` (inertial, relative to the central body): the angle
/// between r x v and the z axis, in [0, pi] [rad]; 0 for a rectilinear state (r x v = 0).
double inclination_rad(const Vec6& state);

/// Cartesian state (inertial, relative to the central body) -> elements; `gm` [m^3/s^2].
/// Vallado (4th ed.) Algorithm 9 (RV2COE), with the limits above.
/// @throws InputError for gm <= 0, r = 0, a rectilinear (r x v = 0) or parabolic (|e-1| < 1e-10)
/// state, or a non-finite value.
KeplerianElements cartesian_to_keplerian(const Vec6& state, double gm);

/// Eccentric anomaly of the true anomaly `nu` on an ellipse (0 <= e < 1):
/// E = 2 atan(sqrt((1 - e) / (1 + e)) tan(nu / 2)) (Vallado, 4th ed., eq 2-9), in (-pi, pi)
/// for nu in (-pi, pi) (other nu give the E of nu wrapped to that interval).
double eccentric_from_true_anomaly(double nu, double e);
/// Kepler's equation: mean anomaly M = E - e sin E of the eccentric anomaly E.
double mean_from_eccentric_anomaly(double eccentric, double e);

/// Elements -> Cartesian state. Vallado (4th ed.) Algorithm 10 (COE2RV).
/// @throws InputError for gm <= 0, e < 0, |e-1| < 1e-10, a of the wrong sign for e, or a
/// hyperbolic true anomaly beyond the asymptote (1 + e cos nu <= 0).
Vec6 keplerian_to_cartesian(const KeplerianElements& elements, double gm);

/// The spherical form of OPBURN Table I: position by radius, right ascension and declination in
/// the state's own inertial axes; velocity by speed, flight-path angle above the local horizontal
/// plane (perpendicular to r) and azimuth from north toward east in that plane (north: toward
/// the +z axis).
struct SphericalState {
  double radius_m = 0.0;
  double right_ascension_rad = 0.0;  ///< [0, 2 pi)
  double declination_rad = 0.0;      ///< [-pi/2, pi/2]
  double speed_mps = 0.0;
  double flight_path_angle_rad = 0.0;  ///< [-pi/2, pi/2], positive climbing
  double azimuth_rad = 0.0;            ///< [0, 2 pi), 0 north, pi/2 east
};

/// Cartesian -> spherical. At the poles (declination +-90 deg) right ascension is 0 and north is
/// taken for that meridian; with zero horizontal velocity azimuth is 0; with zero speed the
/// flight-path angle and azimuth are 0. @throws InputError for r = 0 or non-finite input.
SphericalState cartesian_to_spherical(const Vec6& state);
/// Spherical -> Cartesian. @throws InputError for radius <= 0, speed < 0 or non-finite fields.
Vec6 spherical_to_cartesian(const SphericalState& s);

/// Which velocity the entry form describes.
enum class EntryVelocity {
  Inertial,       ///< the ICRF velocity, expressed in Earth-fixed axes (no omega x r term)
  EarthRelative,  ///< the ITRF velocity v_itrf = R v - omega x r (relative to the rotating Earth)
};

/// Earth-fixed entry-interface form (Scarritt et al. Tables targets): geodetic altitude on WGS-84,
/// Earth-fixed east longitude, geodetic latitude, speed, and the geocentric flight-path angle and
/// azimuth: angles of the chosen velocity relative to the plane perpendicular to the geocentric
/// radius vector, azimuth clockwise from (geocentric) north toward east in that plane.
/// Row order of icrf_to_entry_jacobian follows the field order.
struct EntryState {
  double altitude_m = 0.0;             ///< geodetic height above WGS-84 [m]
  double longitude_rad = 0.0;          ///< Earth-fixed east longitude, (-pi, pi]
  double latitude_rad = 0.0;           ///< geodetic latitude
  double speed_mps = 0.0;              ///< |velocity| of the chosen kind
  double flight_path_angle_rad = 0.0;  ///< geocentric, [-pi/2, pi/2]
  double azimuth_rad = 0.0;            ///< geocentric, [0, 2 pi)
};

/// The fields as a vector in row order (altitude, longitude, latitude, speed, fpa, azimuth).
Vec6 to_vector(const EntryState& e);

/// Earth-centered ICRF state at `epoch` -> entry form.
/// @throws InputError for non-finite input; NumericalError on the polar axis or at zero speed.
EntryState icrf_to_entry(const Vec6& state_icrf, const Epoch& epoch, EntryVelocity velocity,
                         const EarthOrientation& eop = {});
/// Same with a precomputed EarthRotation.
EntryState icrf_to_entry(const Vec6& state_icrf, const EarthRotation& rotation,
                         EntryVelocity velocity);

/// Entry form -> Earth-centered ICRF state at `epoch` (exact inverse of icrf_to_entry).
/// @throws InputError for a field out of range (|lat| > pi/2, speed < 0, |fpa| > pi/2).
Vec6 entry_to_icrf(const EntryState& entry, const Epoch& epoch, EntryVelocity velocity,
                   const EarthOrientation& eop = {});
Vec6 entry_to_icrf(const EntryState& entry, const EarthRotation& rotation, EntryVelocity velocity);

/// Analytic Jacobian of the entry form with respect to the ICRF Cartesian state (columns 0-5:
/// x, y, z [m], vx, vy, vz [m/s]) and to the epoch at a fixed ICRF state (column 6, per TDB
/// second). Rows: altitude [m], longitude, latitude [rad], speed [m/s], flight-path angle,
/// azimuth [rad]. d(altitude)/dr is the ellipsoid normal; d(lat)/dr = N^T/(M_r + h);
/// d(lon)/dr = E^T/((N_r + h) cos lat) (geodesy.hpp); the Earth-rotation term A enters
/// d(velocity)/dr for EarthRelative. The epoch column neglects precession-nutation rates.
/// @throws NumericalError on the polar axis, at zero speed or at a vertical velocity.
MatN<6, 7> icrf_to_entry_jacobian(const Vec6& state_icrf, const EarthRotation& rotation,
                                  EntryVelocity velocity);
MatN<6, 7> icrf_to_entry_jacobian(const Vec6& state_icrf, const Epoch& epoch,
                                  EntryVelocity velocity, const EarthOrientation& eop = {});

}  // namespace targetkit
