/// @file Frame rotations: ICRF <-> ITRF through ERFA (IAU 2006/2000A, CIO based), maneuver axes,
/// CR3BP rotating <-> inertial.
#include "targetkit/core/frames.hpp"

#include <erfa.h>

#include <cctype>
#include <cmath>
#include <string>

#include "targetkit/core/error.hpp"

namespace targetkit {
namespace {

Mat3 from_erfa(const double r[3][3]) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[i][j];
  return m;
}

/// R3(angle): passive rotation about z (ERFA eraRz convention).
Mat3 r3(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Mat3 m;
  m << c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0;
  return m;
}

void check_state(const char* fn, const Vec6& x) {
  if (!x.allFinite())
    throw InputError(std::string(fn) + ": state must be finite, got (" + message_number(x(0)) +
                     ", " + message_number(x(1)) + ", " + message_number(x(2)) + ", " +
                     message_number(x(3)) + ", " + message_number(x(4)) + ", " +
                     message_number(x(5)) + ")");
}

struct Axes {
  Vec3 r_hat, v_hat, h_hat;
};

Axes orbit_axes(const char* fn, const Vec6& x) {
  check_state(fn, x);
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  const double rn = r.norm(), vn = v.norm();
  if (!(rn > 0.0)) throw InputError(std::string(fn) + ": position is zero; axes undefined");
  if (!(vn > 0.0)) throw InputError(std::string(fn) + ": velocity is zero; axes undefined");
  const Vec3 h = r.cross(v);
  const double hn = h.norm();
  if (!(hn > 1e-12 * rn * vn))
    throw InputError(std::string(fn) +
                     ": position and velocity are parallel (|r x v| = 0); axes undefined");
  return {r / rn, v / vn, h / hn};
}

}  // namespace

EarthRotation earth_rotation(const Epoch& epoch, const EarthOrientation& eop) {
  if (!std::isfinite(epoch.tdb_seconds())) throw InputError("earth_rotation: epoch is not finite");
  if (!std::isfinite(eop.ut1_minus_utc_s) || std::abs(eop.ut1_minus_utc_s) >= 1.0)
    throw InputError("earth_rotation: ut1_minus_utc_s must be in (-1, 1) s, got " +
                     message_number(eop.ut1_minus_utc_s));
  if (!std::isfinite(eop.xp_rad) || !std::isfinite(eop.yp_rad) || std::abs(eop.xp_rad) > 1e-4 ||
      std::abs(eop.yp_rad) > 1e-4)
    throw InputError(
        "earth_rotation: polar motion xp_rad, yp_rad must be finite and within "
        "1e-4 rad (20 arcsec), got " +
        message_number(eop.xp_rad) + ", " + message_number(eop.yp_rad));
  double tt1 = 0.0, tt2 = 0.0;
  epoch.julian_date(TimeScale::TT, tt1, tt2);
  double tai1 = 0.0, tai2 = 0.0, utc1 = 0.0, utc2 = 0.0, ut11 = 0.0, ut12 = 0.0;
  eraTttai(tt1, tt2, &tai1, &tai2);
  if (eraTaiutc(tai1, tai2, &utc1, &utc2) < 0 ||
      eraUtcut1(utc1, utc2, eop.ut1_minus_utc_s, &ut11, &ut12) < 0)
    throw InputError("earth_rotation: epoch TDB seconds " + message_number(epoch.tdb_seconds()) +
                     " has no UTC/UT1 (ERFA)");
  double rc2i[3][3], rpom[3][3];
  eraC2i06a(tt1, tt2, rc2i);
  const double era = eraEra00(ut11, ut12);
  eraPom00(eop.xp_rad, eop.yp_rad, eraSp00(tt1, tt2), rpom);

  EarthRotation out;
  out.celestial_to_intermediate = from_erfa(rc2i);
  out.polar_motion = from_erfa(rpom);
  out.earth_rotation_angle_rad = era;
  const Mat3 r3q = r3(era) * out.celestial_to_intermediate;
  out.icrf_to_itrf = out.polar_motion * r3q;
  Mat3 w = Mat3::Zero();
  w(0, 1) = -kEarthRotationAngleRate;
  w(1, 0) = kEarthRotationAngleRate;
  out.rate_term = out.polar_motion * w * r3q;
  return out;
}

Mat3 icrf_to_itrf_matrix(const Epoch& epoch, const EarthOrientation& eop) {
  return earth_rotation(epoch, eop).icrf_to_itrf;
}

Mat3 itrf_to_icrf_matrix(const Epoch& epoch, const EarthOrientation& eop) {
  return earth_rotation(epoch, eop).icrf_to_itrf.transpose();
}

Vec3 icrf_to_itrf_position(const Vec3& r_icrf, const Epoch& epoch, const EarthOrientation& eop) {
  return icrf_to_itrf_matrix(epoch, eop) * r_icrf;
}

Vec3 itrf_to_icrf_position(const Vec3& r_itrf, const Epoch& epoch, const EarthOrientation& eop) {
  return itrf_to_icrf_matrix(epoch, eop) * r_itrf;
}

Vec6 icrf_to_itrf(const Vec6& x, const EarthRotation& rot) {
  Vec6 out;
  out.head<3>() = rot.icrf_to_itrf * x.head<3>();
  out.tail<3>() = rot.icrf_to_itrf * x.tail<3>() - rot.rate_term * x.head<3>();
  return out;
}

Vec6 itrf_to_icrf(const Vec6& x, const EarthRotation& rot) {
  Vec6 out;
  out.head<3>() = rot.icrf_to_itrf.transpose() * x.head<3>();
  out.tail<3>() = rot.icrf_to_itrf.transpose() * (x.tail<3>() + rot.rate_term * out.head<3>());
  return out;
}

Vec6 icrf_to_itrf(const Vec6& state_icrf, const Epoch& epoch, const EarthOrientation& eop) {
  check_state("icrf_to_itrf", state_icrf);
  return icrf_to_itrf(state_icrf, earth_rotation(epoch, eop));
}

Vec6 itrf_to_icrf(const Vec6& state_itrf, const Epoch& epoch, const EarthOrientation& eop) {
  check_state("itrf_to_icrf", state_itrf);
  return itrf_to_icrf(state_itrf, earth_rotation(epoch, eop));
}

Mat3 vnb_to_icrf_matrix(const Vec6& x) {
  const Axes a = orbit_axes("vnb_to_icrf_matrix", x);
  Mat3 m;
  m.col(0) = a.v_hat;
  m.col(1) = a.h_hat;
  m.col(2) = a.v_hat.cross(a.h_hat);
  return m;
}

Mat3 icrf_to_vnb_matrix(const Vec6& x) { return vnb_to_icrf_matrix(x).transpose(); }

Mat3 lvlh_to_icrf_matrix(const Vec6& x) {
  const Axes a = orbit_axes("lvlh_to_icrf_matrix", x);
  Mat3 m;
  m.col(2) = -a.r_hat;
  m.col(1) = -a.h_hat;
  m.col(0) = m.col(1).cross(m.col(2));
  return m;
}

Mat3 icrf_to_lvlh_matrix(const Vec6& x) { return lvlh_to_icrf_matrix(x).transpose(); }

Mat3 rtn_to_icrf_matrix(const Vec6& x) {
  const Axes a = orbit_axes("rtn_to_icrf_matrix", x);
  Mat3 m;
  m.col(0) = a.r_hat;
  m.col(2) = a.h_hat;
  m.col(1) = a.h_hat.cross(a.r_hat);
  return m;
}

Mat3 icrf_to_rtn_matrix(const Vec6& x) { return rtn_to_icrf_matrix(x).transpose(); }

Cr3bpSystem Cr3bpSystem::from_primaries(double gm1, double gm2, double length_m) {
  if (!std::isfinite(gm1) || !(gm1 > 0.0))
    throw InputError("Cr3bpSystem: gm1 must be finite and > 0 m^3/s^2, got " + message_number(gm1));
  if (!std::isfinite(gm2) || !(gm2 > 0.0) || gm2 > gm1)
    throw InputError("Cr3bpSystem: gm2 must be finite, > 0 and <= gm1 = " + message_number(gm1) +
                     " m^3/s^2, got " + message_number(gm2));
  if (!std::isfinite(length_m) || !(length_m > 0.0))
    throw InputError("Cr3bpSystem: length_m must be finite and > 0 m, got " +
                     message_number(length_m));
  Cr3bpSystem s;
  s.mu = gm2 / (gm1 + gm2);
  s.length_m = length_m;
  s.time_s = std::sqrt(length_m * length_m * length_m / (gm1 + gm2));
  return s;
}

void Cr3bpSystem::validate() const {
  if (!std::isfinite(mu) || !(mu > 0.0) || mu > 0.5)
    throw InputError("Cr3bpSystem: mu must be in (0, 0.5], got " + message_number(mu));
  if (!std::isfinite(length_m) || !(length_m > 0.0))
    throw InputError("Cr3bpSystem: length_m must be finite and > 0 m, got " +
                     message_number(length_m));
  if (!std::isfinite(time_s) || !(time_s > 0.0))
    throw InputError("Cr3bpSystem: time_s must be finite and > 0 s, got " + message_number(time_s));
}

Vec6 cr3bp_rotating_to_inertial(const Vec6& x, double t) {
  check_state("cr3bp_rotating_to_inertial", x);
  if (!std::isfinite(t)) throw InputError("cr3bp_rotating_to_inertial: time t is not finite");
  const Mat3 rot = r3(-t);
  const Vec3 r = x.head<3>();
  const Vec3 v = x.tail<3>() + Vec3(-r.y(), r.x(), 0.0);
  Vec6 out;
  out.head<3>() = rot * r;
  out.tail<3>() = rot * v;
  return out;
}

Vec6 cr3bp_inertial_to_rotating(const Vec6& x, double t) {
  check_state("cr3bp_inertial_to_rotating", x);
  if (!std::isfinite(t)) throw InputError("cr3bp_inertial_to_rotating: time t is not finite");
  const Mat3 rot = r3(t);
  Vec6 out;
  out.head<3>() = rot * x.head<3>();
  const Vec3 r = out.head<3>();
  out.tail<3>() = rot * x.tail<3>() - Vec3(-r.y(), r.x(), 0.0);
  return out;
}

Vec6 cr3bp_to_dimensional(const Vec6& x, const Cr3bpSystem& s) {
  s.validate();
  Vec6 out;
  out.head<3>() = x.head<3>() * s.length_m;
  out.tail<3>() = x.tail<3>() * (s.length_m / s.time_s);
  return out;
}

Vec6 cr3bp_to_nondimensional(const Vec6& x, const Cr3bpSystem& s) {
  s.validate();
  Vec6 out;
  out.head<3>() = x.head<3>() / s.length_m;
  out.tail<3>() = x.tail<3>() * (s.time_s / s.length_m);
  return out;
}

namespace {

struct PrimaryFrame {
  Mat3 c;              // columns: x, y, z of the rotating frame in ICRF components
  Vec3 rb, vb;         // barycenter state
  double omega = 0.0;  // rad/s
};

PrimaryFrame primary_frame(const char* fn, const Vec6& p1, const Vec6& p2, const Cr3bpSystem& s) {
  s.validate();
  check_state(fn, p1);
  check_state(fn, p2);
  const Vec3 r12 = p2.head<3>() - p1.head<3>();
  const Vec3 v12 = p2.tail<3>() - p1.tail<3>();
  const double d = r12.norm();
  const Vec3 h = r12.cross(v12);
  const double hn = h.norm();
  if (!(d > 0.0) || !(hn > 0.0))
    throw InputError(std::string(fn) +
                     ": the primaries coincide or move along their joining line; rotating "
                     "frame undefined");
  PrimaryFrame f;
  const Vec3 x = r12 / d, z = h / hn;
  f.c.col(0) = x;
  f.c.col(1) = z.cross(x);
  f.c.col(2) = z;
  f.rb = p1.head<3>() + s.mu * r12;
  f.vb = p1.tail<3>() + s.mu * v12;
  f.omega = hn / (d * d);
  return f;
}

}  // namespace

Vec6 cr3bp_rotating_to_icrf(const Vec6& x, const Vec6& p1, const Vec6& p2, const Cr3bpSystem& s) {
  check_state("cr3bp_rotating_to_icrf", x);
  const PrimaryFrame f = primary_frame("cr3bp_rotating_to_icrf", p1, p2, s);
  const Vec3 rho = x.head<3>() * s.length_m;                   // m, rotating axes
  const Vec3 rho_dot = x.tail<3>() * (s.length_m / s.time_s);  // m/s, rotating axes
  const Vec3 wxr(-f.omega * rho.y(), f.omega * rho.x(), 0.0);
  Vec6 out;
  out.head<3>() = f.rb + f.c * rho;
  out.tail<3>() = f.vb + f.c * (rho_dot + wxr);
  return out;
}

Vec6 icrf_to_cr3bp_rotating(const Vec6& x, const Vec6& p1, const Vec6& p2, const Cr3bpSystem& s) {
  check_state("icrf_to_cr3bp_rotating", x);
  const PrimaryFrame f = primary_frame("icrf_to_cr3bp_rotating", p1, p2, s);
  const Vec3 rho = f.c.transpose() * (x.head<3>() - f.rb);
  const Vec3 wxr(-f.omega * rho.y(), f.omega * rho.x(), 0.0);
  const Vec3 rho_dot = f.c.transpose() * (x.tail<3>() - f.vb) - wxr;
  Vec6 out;
  out.head<3>() = rho / s.length_m;
  out.tail<3>() = rho_dot * (s.time_s / s.length_m);
  return out;
}

FrameId parse_frame(std::string_view name) {
  std::string upper(name);
  for (auto& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  if (upper == "ICRF" || upper == "J2000" || upper == "EME2000" || upper == "GCRF") {
    return FrameId::Icrf;
  }
  if (upper == "ITRF" || upper == "ECEF") return FrameId::Itrf;
  throw InputError("frame '" + std::string(name) +
                   "' is not known (expected ICRF or its aliases J2000, EME2000, GCRF; or ITRF, "
                   "alias ECEF; case-insensitive)");
}

std::string_view to_string(FrameId frame) { return frame == FrameId::Icrf ? "icrf" : "itrf"; }

Mat3 cr3bp_rotating_axes(const Vec6& p1, const Vec6& p2) {
  Cr3bpSystem any{0.5, 1.0, 1.0};
  return primary_frame("cr3bp_rotating_axes", p1, p2, any).c;
}

Vec6 cr3bp_rotating_to_primary_inertial(const Vec6& x, double t, const Cr3bpSystem& s, int primary,
                                        const Mat3& axes) {
  check_state("cr3bp_rotating_to_primary_inertial", x);
  s.validate();
  if (primary != 1 && primary != 2)
    throw InputError("cr3bp_rotating_to_primary_inertial: primary must be 1 or 2, got " +
                     std::to_string(primary));
  if (!axes.allFinite())
    throw InputError("cr3bp_rotating_to_primary_inertial: axes_at_t0 must be finite");
  Vec6 rel = x;
  rel[0] -= primary == 1 ? -s.mu : 1.0 - s.mu;  // the primary is at rest in the rotating frame
  const Vec6 inertial = cr3bp_to_dimensional(cr3bp_rotating_to_inertial(rel, t), s);
  Vec6 out;
  out.head<3>() = axes * inertial.head<3>();
  out.tail<3>() = axes * inertial.tail<3>();
  return out;
}

}  // namespace targetkit
