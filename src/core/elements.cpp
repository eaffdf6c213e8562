/// @file State forms: Keplerian, spherical (OPBURN), entry interface (Orion) with Jacobian.
#include "targetkit/core/elements.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/geodesy.hpp"

namespace targetkit {
namespace {

using constants::kPi;
using constants::kTwoPi;

constexpr double kSmall = 1e-11;      // circular / equatorial thresholds
constexpr double kParabolic = 1e-10;  // |e - 1| below this is treated as parabolic

void check_finite(const char* fn, const Vec6& x) {
  if (!x.allFinite())
    throw InputError(std::string(fn) + ": state must be finite, got (" + message_number(x(0)) +
                     ", " + message_number(x(1)) + ", " + message_number(x(2)) + ", " +
                     message_number(x(3)) + ", " + message_number(x(4)) + ", " +
                     message_number(x(5)) + ")");
}

void check_gm(const char* fn, double gm) {
  if (!std::isfinite(gm) || !(gm > 0.0))
    throw InputError(std::string(fn) + ": gm must be finite and > 0 m^3/s^2, got " +
                     message_number(gm));
}

/// Signed angle from a to b about the unit axis n.
double angle_about(const Vec3& a, const Vec3& b, const Vec3& n) {
  return std::atan2(a.cross(b).dot(n), a.dot(b));
}

/// Active rotation Rz(raan) Rx(i) Rz(argp): perifocal -> inertial.
Mat3 perifocal_to_inertial(double raan, double inc, double argp) {
  const double co = std::cos(raan), so = std::sin(raan), ci = std::cos(inc), si = std::sin(inc),
               cw = std::cos(argp), sw = std::sin(argp);
  Mat3 m;
  m << co * cw - so * sw * ci, -co * sw - so * cw * ci, so * si,  //
      so * cw + co * sw * ci, -so * sw + co * cw * ci, -co * si,  //
      sw * si, cw * si, ci;
  return m;
}

/// Local geocentric axes of a position: up (r/|r|), east (z x r normalized), north (up x east).
/// On the z axis east is taken as +y (right ascension 0).
void local_axes(const Vec3& r, Vec3& up, Vec3& east, Vec3& north) {
  up = r.normalized();
  Vec3 e = Vec3::UnitZ().cross(up);
  const double en = e.norm();
  east = en > 1e-15 ? Vec3(e / en) : Vec3(Vec3::UnitY());
  north = up.cross(east);
}

/// Speed, flight-path angle and azimuth of u relative to the plane perpendicular to r.
struct VelocityAngles {
  double speed = 0.0, fpa = 0.0, az = 0.0;
};

VelocityAngles velocity_angles(const Vec3& r, const Vec3& u) {
  VelocityAngles a;
  a.speed = u.norm();
  Vec3 up, east, north;
  local_axes(r, up, east, north);
  if (!(a.speed > 0.0)) return a;
  const double radial = u.dot(up);
  const double ue = u.dot(east), un = u.dot(north);
  a.fpa = std::atan2(radial, std::hypot(ue, un));
  a.az = (ue == 0.0 && un == 0.0) ? 0.0 : wrap_2pi(std::atan2(ue, un));
  return a;
}

Vec3 velocity_from_angles(const Vec3& r, double speed, double fpa, double az) {
  Vec3 up, east, north;
  local_axes(r, up, east, north);
  const Vec3 enu = enu_velocity(speed, fpa, az);
  return enu.x() * east + enu.y() * north + enu.z() * up;
}

}  // namespace

double inclination_rad(const Vec6& x) {
  const Vec3 h = x.head<3>().cross(x.tail<3>());
  const double hn = h.norm();
  return hn > 0.0 ? std::acos(std::clamp(h.z() / hn, -1.0, 1.0)) : 0.0;
}

KeplerianElements cartesian_to_keplerian(const Vec6& x, double gm) {
  check_finite("cartesian_to_keplerian", x);
  check_gm("cartesian_to_keplerian", gm);
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  const double rn = r.norm(), vn = v.norm();
  if (!(rn > 0.0)) throw InputError("cartesian_to_keplerian: position is zero");
  const Vec3 h = r.cross(v);
  const double hn = h.norm();
  if (!(hn > 1e-12 * rn * std::max(vn, 1e-300)) || !(hn > 0.0))
    throw InputError("cartesian_to_keplerian: rectilinear state (r x v = 0); elements undefined");
  const Vec3 hhat = h / hn;
  const Vec3 evec = ((vn * vn - gm / rn) * r - r.dot(v) * v) / gm;
  const double e = evec.norm();
  if (std::abs(e - 1.0) < kParabolic)
    throw InputError("cartesian_to_keplerian: parabolic orbit (|e - 1| = " +
                     message_number(std::abs(e - 1.0)) + " < 1e-10); semi-major axis undefined");
  KeplerianElements el;
  el.eccentricity = e;
  el.semi_major_axis_m = hn * hn / gm / (1.0 - e * e);
  el.inclination_rad = inclination_rad(x);
  const Vec3 n = Vec3::UnitZ().cross(hhat);
  const double nn = n.norm();  // = sin i
  const Vec3 node = nn > kSmall ? Vec3(n / nn) : Vec3(Vec3::UnitX());
  const Vec3 peri = e > kSmall ? Vec3(evec / e) : node;
  el.raan_rad = nn > kSmall ? wrap_2pi(std::atan2(node.y(), node.x())) : 0.0;
  el.arg_periapsis_rad = e > kSmall ? wrap_2pi(angle_about(node, peri, hhat)) : 0.0;
  el.true_anomaly_rad = wrap_2pi(angle_about(peri, r, hhat));
  return el;
}

Vec6 keplerian_to_cartesian(const KeplerianElements& el, double gm) {
  check_gm("keplerian_to_cartesian", gm);
  const double a = el.semi_major_axis_m, e = el.eccentricity;
  if (!std::isfinite(a) || !std::isfinite(e) || !std::isfinite(el.inclination_rad) ||
      !std::isfinite(el.raan_rad) || !std::isfinite(el.arg_periapsis_rad) ||
      !std::isfinite(el.true_anomaly_rad))
    throw InputError("keplerian_to_cartesian: all elements must be finite");
  if (e < 0.0)
    throw InputError("keplerian_to_cartesian: eccentricity must be >= 0, got " + message_number(e));
  if (std::abs(e - 1.0) < kParabolic)
    throw InputError("keplerian_to_cartesian: eccentricity " + message_number(e) +
                     " is parabolic (|e - 1| < 1e-10); not representable with a semi-major axis");
  if (e < 1.0 && !(a > 0.0))
    throw InputError("keplerian_to_cartesian: semi_major_axis_m must be > 0 for e < 1, got " +
                     message_number(a));
  if (e > 1.0 && !(a < 0.0))
    throw InputError("keplerian_to_cartesian: semi_major_axis_m must be < 0 for e > 1, got " +
                     message_number(a));
  const double p = a * (1.0 - e * e);
  const double cn = std::cos(el.true_anomaly_rad), sn = std::sin(el.true_anomaly_rad);
  const double denom = 1.0 + e * cn;
  if (!(denom > 1e-12))
    throw InputError("keplerian_to_cartesian: true anomaly " + message_number(el.true_anomaly_rad) +
                     " rad is beyond the hyperbola's asymptote (1 + e cos nu <= 0)");
  const double rmag = p / denom;
  const double k = std::sqrt(gm / p);
  const Mat3 q = perifocal_to_inertial(el.raan_rad, el.inclination_rad, el.arg_periapsis_rad);
  Vec6 out;
  out.head<3>() = q * Vec3(rmag * cn, rmag * sn, 0.0);
  out.tail<3>() = q * Vec3(-k * sn, k * (e + cn), 0.0);
  return out;
}

SphericalState cartesian_to_spherical(const Vec6& x) {
  check_finite("cartesian_to_spherical", x);
  const Vec3 r = x.head<3>();
  SphericalState s;
  s.radius_m = r.norm();
  if (!(s.radius_m > 0.0)) throw InputError("cartesian_to_spherical: position is zero");
  s.right_ascension_rad = (r.x() == 0.0 && r.y() == 0.0) ? 0.0 : wrap_2pi(std::atan2(r.y(), r.x()));
  s.declination_rad = std::atan2(r.z(), std::hypot(r.x(), r.y()));
  const VelocityAngles a = velocity_angles(r, x.tail<3>());
  s.speed_mps = a.speed;
  s.flight_path_angle_rad = a.fpa;
  s.azimuth_rad = a.az;
  return s;
}

Vec6 spherical_to_cartesian(const SphericalState& s) {
  if (!std::isfinite(s.radius_m) || !(s.radius_m > 0.0))
    throw InputError("spherical_to_cartesian: radius_m must be finite and > 0, got " +
                     message_number(s.radius_m));
  if (!std::isfinite(s.speed_mps) || s.speed_mps < 0.0)
    throw InputError("spherical_to_cartesian: speed_mps must be finite and >= 0, got " +
                     message_number(s.speed_mps));
  if (!std::isfinite(s.right_ascension_rad) || !std::isfinite(s.declination_rad) ||
      !std::isfinite(s.flight_path_angle_rad) || !std::isfinite(s.azimuth_rad))
    throw InputError("spherical_to_cartesian: angles must be finite");
  const double cd = std::cos(s.declination_rad);
  const Vec3 r =
      s.radius_m * Vec3(cd * std::cos(s.right_ascension_rad), cd * std::sin(s.right_ascension_rad),
                        std::sin(s.declination_rad));
  Vec6 out;
  out.head<3>() = r;
  // At the poles use the meridian of the given right ascension for north/east.
  if (std::hypot(r.x(), r.y()) < 1e-15 * s.radius_m) {
    const double ra = s.right_ascension_rad;
    const Vec3 up = r.normalized();
    const Vec3 east(-std::sin(ra), std::cos(ra), 0.0);
    const Vec3 north = up.cross(east);
    const Vec3 enu = enu_velocity(s.speed_mps, s.flight_path_angle_rad, s.azimuth_rad);
    out.tail<3>() = enu.x() * east + enu.y() * north + enu.z() * up;
  } else {
    out.tail<3>() = velocity_from_angles(r, s.speed_mps, s.flight_path_angle_rad, s.azimuth_rad);
  }
  return out;
}

Vec6 to_vector(const EntryState& e) {
  Vec6 v;
  v << e.altitude_m, e.longitude_rad, e.latitude_rad, e.speed_mps, e.flight_path_angle_rad,
      e.azimuth_rad;
  return v;
}

namespace {

/// Earth-fixed position and chosen velocity (both in ITRF axes).
void entry_vectors(const Vec6& x, const EarthRotation& rot, EntryVelocity kind, Vec3& rho,
                   Vec3& u) {
  rho = rot.icrf_to_itrf * x.head<3>();
  u = rot.icrf_to_itrf * x.tail<3>();
  if (kind == EntryVelocity::EarthRelative) u -= rot.rate_term * x.head<3>();
}

}  // namespace

EntryState icrf_to_entry(const Vec6& x, const EarthRotation& rot, EntryVelocity kind) {
  check_finite("icrf_to_entry", x);
  Vec3 rho, u;
  entry_vectors(x, rot, kind, rho, u);
  const Geodetic g = itrf_to_geodetic(rho);
  EntryState e;
  e.altitude_m = g.height_m;
  e.longitude_rad = g.longitude_rad;
  e.latitude_rad = g.latitude_rad;
  const VelocityAngles a = velocity_angles(rho, u);
  e.speed_mps = a.speed;
  e.flight_path_angle_rad = a.fpa;
  e.azimuth_rad = a.az;
  return e;
}

EntryState icrf_to_entry(const Vec6& x, const Epoch& epoch, EntryVelocity kind,
                         const EarthOrientation& eop) {
  return icrf_to_entry(x, earth_rotation(epoch, eop), kind);
}

Vec6 entry_to_icrf(const EntryState& e, const EarthRotation& rot, EntryVelocity kind) {
  if (!to_vector(e).allFinite()) throw InputError("entry_to_icrf: all fields must be finite");
  if (std::abs(e.latitude_rad) > kPi / 2.0)
    throw InputError("entry_to_icrf: latitude_rad must be in [-pi/2, pi/2], got " +
                     message_number(e.latitude_rad));
  if (e.speed_mps < 0.0)
    throw InputError("entry_to_icrf: speed_mps must be >= 0, got " + message_number(e.speed_mps));
  if (std::abs(e.flight_path_angle_rad) > kPi / 2.0)
    throw InputError("entry_to_icrf: flight_path_angle_rad must be in [-pi/2, pi/2], got " +
                     message_number(e.flight_path_angle_rad));
  const Vec3 rho = geodetic_to_itrf({e.longitude_rad, e.latitude_rad, e.altitude_m});
  const Vec3 u = velocity_from_angles(rho, e.speed_mps, e.flight_path_angle_rad, e.azimuth_rad);
  const Mat3 rt = rot.icrf_to_itrf.transpose();
  Vec6 out;
  out.head<3>() = rt * rho;
  out.tail<3>() = kind == EntryVelocity::EarthRelative
                      ? Vec3(rt * (u + rot.rate_term * out.head<3>()))
                      : Vec3(rt * u);
  return out;
}

Vec6 entry_to_icrf(const EntryState& e, const Epoch& epoch, EntryVelocity kind,
                   const EarthOrientation& eop) {
  return entry_to_icrf(e, earth_rotation(epoch, eop), kind);
}

MatN<6, 7> icrf_to_entry_jacobian(const Vec6& x, const EarthRotation& rot, EntryVelocity kind) {
  check_finite("icrf_to_entry_jacobian", x);
  Vec3 rho, u;
  entry_vectors(x, rot, kind, rho, u);
  const Mat3& R = rot.icrf_to_itrf;
  const Mat3& A = rot.rate_term;
  const Vec3 r = x.head<3>(), v = x.tail<3>();

  // d(rho)/d(r) = R; d(u)/d(r) = -A (Earth-relative) or 0; d(u)/d(v) = R.
  // Epoch at fixed ICRF state: dR/dt = -A, dA/dt = -W [w x]^2 R3 Q = -W [w x] W^T A.
  const Mat3 du_dr = kind == EntryVelocity::EarthRelative ? Mat3(-A) : Mat3(Mat3::Zero());
  const Vec3 drho_dt = -A * r;
  Vec3 du_dt = -A * v;
  if (kind == EntryVelocity::EarthRelative) {
    Mat3 w = Mat3::Zero();
    w(0, 1) = -kEarthRotationAngleRate;
    w(1, 0) = kEarthRotationAngleRate;
    const Mat3 adot = -(rot.polar_motion * w * rot.polar_motion.transpose() * A);
    du_dt -= adot * r;
  }

  // Gradients of each quantity with respect to rho and u (ITRF components).
  MatN<6, 3> g_rho = MatN<6, 3>::Zero(), g_u = MatN<6, 3>::Zero();
  const Mat3 jg = itrf_to_geodetic_jacobian(rho);  // rows lon, lat, h
  g_rho.row(0) = jg.row(2);
  g_rho.row(1) = jg.row(0);
  g_rho.row(2) = jg.row(1);

  const double rn = rho.norm(), un = u.norm();
  if (!(un > 0.0)) throw NumericalError("icrf_to_entry_jacobian: zero speed, angles undefined");
  const Vec3 rhat = rho / rn, uhat = u / un;
  g_u.row(3) = uhat.transpose();

  const double f = rhat.dot(uhat);  // sin(fpa)
  const double cosg = (u - rhat * rhat.dot(u)).norm() / un;
  if (!(cosg > 1e-9))
    throw NumericalError("icrf_to_entry_jacobian: vertical velocity, azimuth has no derivative");
  g_rho.row(4) = ((uhat - f * rhat) / (rn * cosg)).transpose();
  g_u.row(4) = ((rhat - f * uhat) / (un * cosg)).transpose();

  // Azimuth = atan2(e', n'), e' = (rho x u)_z, n' = (u_z |rho|^2 - (rho.u) rho_z)/|rho|.
  const double ru = rho.dot(u);
  const double ep = rho.x() * u.y() - rho.y() * u.x();
  const double np = (u.z() * rn * rn - ru * rho.z()) / rn;
  const double den = ep * ep + np * np;
  if (!(den > 0.0))
    throw NumericalError("icrf_to_entry_jacobian: no horizontal velocity, azimuth undefined");
  const Vec3 dep_drho(u.y(), -u.x(), 0.0);
  const Vec3 dep_du(-rho.y(), rho.x(), 0.0);
  const Vec3 dnp_du = rn * Vec3::UnitZ() - rho.z() * rhat;
  const Vec3 dnp_drho =
      u.z() * rhat - (u * rho.z() + ru * Vec3::UnitZ()) / rn + ru * rho.z() * rho / (rn * rn * rn);
  g_rho.row(5) = ((np * dep_drho - ep * dnp_drho) / den).transpose();
  g_u.row(5) = ((np * dep_du - ep * dnp_du) / den).transpose();

  MatN<6, 7> j;
  j.leftCols<3>() = g_rho * R + g_u * du_dr;
  j.middleCols<3>(3) = g_u * R;
  j.col(6) = g_rho * drho_dt + g_u * du_dt;
  return j;
}

MatN<6, 7> icrf_to_entry_jacobian(const Vec6& x, const Epoch& epoch, EntryVelocity kind,
                                  const EarthOrientation& eop) {
  return icrf_to_entry_jacobian(x, earth_rotation(epoch, eop), kind);
}

double wrap_pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a <= -kPi) a += kTwoPi;
  if (a > kPi) a -= kTwoPi;
  return a;
}

double wrap_2pi(double a) {
  double w = std::fmod(a, kTwoPi);
  if (w < 0.0) w += kTwoPi;
  if (w >= kTwoPi) w = 0.0;
  return w;
}

double eccentric_from_true_anomaly(double nu, double e) {
  return 2.0 * std::atan(std::sqrt((1.0 - e) / (1.0 + e)) * std::tan(0.5 * nu));
}

double mean_from_eccentric_anomaly(double eccentric, double e) {
  return eccentric - e * std::sin(eccentric);
}

}  // namespace targetkit
