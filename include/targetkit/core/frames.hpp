#pragma once
/// @file Reference frames and the rotations between them (docs/frames.md).
///
/// - ICRF (GCRS axes for Earth-centered states) <-> ITRF through ERFA, IAU 2006/2000A, CIO based:
///   R(t) = W(xp, yp, s') * R3(ERA(UT1)) * Q(TT)  (IERS Conventions 2010, eq. 5.1), with Q from
///   eraC2i06a, ERA from eraEra00, W from eraPom00 and s' from eraSp00. UT1 = UTC and zero polar
///   motion unless an EarthOrientation is given. No celestial-pole offsets (dX, dY).
/// - Maneuver axes VNB and LVLH, and the radial/transverse/normal (RTN) axes, from a state.
/// - CR3BP rotating <-> inertial, nondimensional and dimensional.
///
/// Every function names both frames. States are [position; velocity] in m and m/s unless the
/// name says nondimensional.
#include <string_view>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit {

/// Earth orientation parameters (IERS Bulletin A/B). Defaults: UT1 = UTC, no polar motion.
struct EarthOrientation {
  double ut1_minus_utc_s = 0.0;  ///< UT1 - UTC [s], |.| < 1 s
  double xp_rad = 0.0;           ///< polar motion x of the CIP in ITRS [rad]
  double yp_rad = 0.0;           ///< polar motion y of the CIP in ITRS [rad]
};

/// Earth rotation rate: the time derivative of the Earth rotation angle,
/// 2 pi * 1.00273781191135448 rad per UT1 day (IERS Conventions 2010 eq. 5.15) [rad/s].
inline constexpr double kEarthRotationAngleRate = constants::kTwoPi * 1.00273781191135448 / 86400.0;

/// The ICRF -> ITRF rotation at one epoch and its pieces. Computing it costs one IAU 2006/2000A
/// nutation evaluation; reuse it for many vectors at the same epoch.
struct EarthRotation {
  Mat3 icrf_to_itrf = Mat3::Identity();  ///< R = W R3(ERA) Q
  /// Rate term A = W [w x] R3(ERA) Q with w = (0, 0, kEarthRotationAngleRate): the ITRF velocity
  /// of an ICRF state is v_itrf = R v - A r, and dR/dt = -A (precession-nutation and polar-motion
  /// rates, below 1e-11 rad/s, are neglected).
  Mat3 rate_term = Mat3::Zero();
  Mat3 celestial_to_intermediate = Mat3::Identity();  ///< Q: GCRS -> CIRS (eraC2i06a)
  Mat3 polar_motion = Mat3::Identity();               ///< W: TIRS -> ITRS (eraPom00)
  double earth_rotation_angle_rad = 0.0;              ///< ERA(UT1) (eraEra00)
};

/// Earth orientation at `epoch`. @throws InputError for a non-finite parameter or |UT1-UTC| >= 1 s.
EarthRotation earth_rotation(const Epoch& epoch, const EarthOrientation& eop = {});

/// Rotation matrix ICRF -> ITRF at `epoch` (positions: r_itrf = M r_icrf).
Mat3 icrf_to_itrf_matrix(const Epoch& epoch, const EarthOrientation& eop = {});
/// Rotation matrix ITRF -> ICRF at `epoch` (transpose of icrf_to_itrf_matrix).
Mat3 itrf_to_icrf_matrix(const Epoch& epoch, const EarthOrientation& eop = {});

/// Earth-centered position ICRF -> ITRF [m].
Vec3 icrf_to_itrf_position(const Vec3& r_icrf, const Epoch& epoch,
                           const EarthOrientation& eop = {});
/// Earth-centered position ITRF -> ICRF [m].
Vec3 itrf_to_icrf_position(const Vec3& r_itrf, const Epoch& epoch,
                           const EarthOrientation& eop = {});

/// Earth-centered state ICRF -> ITRF: r' = R r, v' = R v - A r (the omega x r term; the ITRF
/// velocity is the Earth-relative velocity).
Vec6 icrf_to_itrf(const Vec6& state_icrf, const Epoch& epoch, const EarthOrientation& eop = {});
/// Earth-centered state ITRF -> ICRF: exact inverse of icrf_to_itrf.
Vec6 itrf_to_icrf(const Vec6& state_itrf, const Epoch& epoch, const EarthOrientation& eop = {});
/// Same with a precomputed EarthRotation (no allocation, no ERFA call).
Vec6 icrf_to_itrf(const Vec6& state_icrf, const EarthRotation& rotation);
Vec6 itrf_to_icrf(const Vec6& state_itrf, const EarthRotation& rotation);

/// VNB axes of a state (any inertial frame, here named ICRF): columns V = v/|v|,
/// N = (r x v)/|r x v|, B = V x N. dv_icrf = vnb_to_icrf_matrix(x) * dv_vnb.
/// @throws InputError when r or v is zero or they are parallel.
Mat3 vnb_to_icrf_matrix(const Vec6& state_icrf);
/// Transpose of vnb_to_icrf_matrix.
Mat3 icrf_to_vnb_matrix(const Vec6& state_icrf);

/// LVLH axes (CCSDS/NASA convention): columns x = y cross z (along-track, along v for a circular
/// orbit), y = -(r x v)/|r x v| (minus orbit normal), z = -r/|r| (nadir).
/// @throws InputError as vnb_to_icrf_matrix.
Mat3 lvlh_to_icrf_matrix(const Vec6& state_icrf);
Mat3 icrf_to_lvlh_matrix(const Vec6& state_icrf);

/// RTN (RSW / RIC) axes: columns R = r/|r|, T = N x R, N = (r x v)/|r x v|.
Mat3 rtn_to_icrf_matrix(const Vec6& state_icrf);
Mat3 icrf_to_rtn_matrix(const Vec6& state_icrf);

/// Characteristic quantities of a circular restricted three-body system.
struct Cr3bpSystem {
  double mu = 0.0;        ///< m2 / (m1 + m2), in (0, 0.5]
  double length_m = 0.0;  ///< characteristic length (distance between the primaries) [m]
  double time_s = 0.0;    ///< characteristic time (1 / mean motion) [s]
  /// From the two GM values and the primaries' distance: mu = gm2/(gm1+gm2),
  /// time = sqrt(L^3 / (gm1 + gm2)). @throws InputError for non-positive values.
  static Cr3bpSystem from_primaries(double gm1, double gm2, double length_m);
  /// @throws InputError when a field is out of range.
  void validate() const;
};

/// Nondimensional CR3BP rotating (barycentric, x from P1 to P2, z along the orbit normal) ->
/// nondimensional inertial (barycentric, axes coincide with the rotating ones at t = 0):
/// r_in = R3(-t) r_rot, v_in = R3(-t) (v_rot + z x r_rot). `t` is nondimensional time.
Vec6 cr3bp_rotating_to_inertial(const Vec6& x_rotating, double t);
/// Inverse of cr3bp_rotating_to_inertial.
Vec6 cr3bp_inertial_to_rotating(const Vec6& x_inertial, double t);

/// Nondimensional CR3BP rotating state at nondimensional time `t` -> dimensional state [m, m/s]
/// centred on primary `primary` (1: the larger, at x = -mu; 2: the smaller, at x = 1 - mu), in
/// inertial axes that coincide with the rotating ones at t = 0, expressed through `axes_at_t0`
/// (columns: the rotating frame's x, y, z at t = 0 in the target frame's components; identity
/// keeps the CR3BP inertial axes): r = A R3(-t) (rho - r_p) L, v = A R3(-t) (rho' + z x
/// (rho - r_p)) L / T. @throws InputError for a primary other than 1 or 2 or a non-finite input.
Vec6 cr3bp_rotating_to_primary_inertial(const Vec6& x_rotating, double t, const Cr3bpSystem& system,
                                        int primary, const Mat3& axes_at_t0 = Mat3::Identity());

/// Axes of the CR3BP rotating frame attached to the primaries' states (same center and axes,
/// m and m/s): columns x = r12/|r12|, y = z x x, z = (r12 x v12)/|r12 x v12| with r12 = r2 - r1.
/// These are the axes cr3bp_rotating_to_icrf uses. @throws InputError when the primaries
/// coincide or move along their joining line.
Mat3 cr3bp_rotating_axes(const Vec6& primary1, const Vec6& primary2);

/// Nondimensional -> dimensional state (same frame): r * L, v * L / T.
Vec6 cr3bp_to_dimensional(const Vec6& x_nondimensional, const Cr3bpSystem& system);
/// Dimensional -> nondimensional state (same frame): r / L, v * T / L.
Vec6 cr3bp_to_nondimensional(const Vec6& x_dimensional, const Cr3bpSystem& system);

/// Nondimensional rotating state -> dimensional ICRF state, with the rotating frame attached to
/// the primaries' actual states (`primary1_icrf`, `primary2_icrf`, same center and axes as the
/// result, m and m/s): origin at the barycenter b = r1 + mu (r2 - r1), x along r12 = r2 - r1,
/// z along h = r12 x v12, angular velocity |h|/|r12|^2 about z (the term of the frame's rotation
/// that needs the primaries' accelerations is neglected). Positions scale by system.length_m,
/// velocities by length_m / time_s. @throws InputError when the primaries coincide.
Vec6 cr3bp_rotating_to_icrf(const Vec6& x_rotating, const Vec6& primary1_icrf,
                            const Vec6& primary2_icrf, const Cr3bpSystem& system);
/// Inverse of cr3bp_rotating_to_icrf.
Vec6 icrf_to_cr3bp_rotating(const Vec6& x_icrf, const Vec6& primary1_icrf,
                            const Vec6& primary2_icrf, const Cr3bpSystem& system);

/// Frames a state in a file may be given in (docs/frames.md, "Frames").
enum class FrameId { Icrf, Itrf };

/// Parses a frame name, case-insensitive: "ICRF" and its aliases "J2000", "EME2000" and "GCRF"
/// (all ICRS axes, docs/frames.md "J2000 vs ICRF"); "ITRF" and its alias "ECEF".
/// @throws InputError naming the accepted names.
FrameId parse_frame(std::string_view name);
std::string_view to_string(FrameId frame);  ///< "icrf", "itrf"

}  // namespace targetkit
