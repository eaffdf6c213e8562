// Constructors, validation and non-inline parts of the dynamics models.
#include <algorithm>
#include <cmath>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"
#include "targetkit/dynamics/linear_gravity.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/dynamics/uniform_gravity.hpp"

namespace targetkit::dynamics {
namespace {

void require_positive(const char* where, const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw InputError(std::string(where) + ": " + name + " must be finite and > 0, got " +
                     message_number(v));
  }
}

const char* body_name(Body b) {
  switch (b) {
    case Body::Sun:
      return "sun";
    case Body::Earth:
      return "earth";
    case Body::Moon:
      return "moon";
  }
  return "?";
}

double body_gm(Body b) {
  switch (b) {
    case Body::Sun:
      return constants::kGmSun;
    case Body::Earth:
      return constants::kGmEarth;
    case Body::Moon:
      return constants::kGmMoon;
  }
  return 0.0;
}

}  // namespace

// ---- TwoBody -------------------------------------------------------------------------------

TwoBody::TwoBody(double gm) : gm_(gm) { require_positive("TwoBody", "gm", gm); }

TwoBody::TwoBody(double gm, double j2, double radius, const Vec3& pole)
    : gm_(gm), j2_(j2), radius_(radius), has_j2_(true) {
  require_positive("TwoBody", "gm", gm);
  require_positive("TwoBody", "radius", radius);
  if (!std::isfinite(j2)) throw InputError("TwoBody: j2 must be finite, got " + message_number(j2));
  const double n = pole.norm();
  if (!(n > 0.0) || !std::isfinite(n)) {
    throw InputError("TwoBody: pole must be a finite non-zero vector, got norm " +
                     message_number(n));
  }
  pole_ = pole / n;
}

// ---- UniformGravity / LinearGravity ---------------------------------------------------------

UniformGravity::UniformGravity(double g) : g_(g) {
  if (!(g >= 0.0) || !std::isfinite(g)) {
    throw InputError("UniformGravity: g must be finite and >= 0 m/s^2, got " + message_number(g));
  }
}

LinearGravity::LinearGravity(double omega) : omega_(omega), w2_(omega * omega) {
  require_positive("LinearGravity", "omega", omega);
}

LinearGravity LinearGravity::from_radius(double gm, const Vec3& r0) {
  require_positive("LinearGravity::from_radius", "gm", gm);
  const double r = r0.norm();
  require_positive("LinearGravity::from_radius", "|r0|", r);
  return LinearGravity(std::sqrt(gm / (r * r * r)));
}

// ---- CR3BP ----------------------------------------------------------------------------------

Cr3bpSystem earth_moon() {
  return Cr3bpSystem{"earth-moon", 1.215058560962404e-2, 389703.2648292776e3, 382981.2891290545};
}

Cr3bpSystem cr3bp_system(std::string_view name) {
  if (name == "earth-moon") return earth_moon();
  throw InputError("cr3bp_system: unknown system '" + std::string(name) +
                   "'; known systems: earth-moon");
}

Cr3bp::Cr3bp(double mu) : mu_(mu), one_minus_mu_(1.0 - mu) {
  if (!(mu > 0.0 && mu <= 0.5)) {
    throw InputError("Cr3bp: mu must be in (0, 0.5], got " + message_number(mu));
  }
}

double Cr3bp::pseudo_potential(const Vec3& p) const {
  const double d = (p - Vec3(-mu_, 0.0, 0.0)).norm();
  const double r = (p - Vec3(1.0 - mu_, 0.0, 0.0)).norm();
  return 0.5 * (p.x() * p.x() + p.y() * p.y()) + one_minus_mu_ / d + mu_ / r;
}

double Cr3bp::jacobi_constant(const State& s) const {
  return 2.0 * pseudo_potential(s.head<3>()) - s.tail<3>().squaredNorm();
}

Vec3 Cr3bp::primary_position(int which) const {
  if (which == 1) return {-mu_, 0.0, 0.0};
  if (which == 2) return {1.0 - mu_, 0.0, 0.0};
  throw InputError("Cr3bp::primary_position: which must be 1 or 2, got " + std::to_string(which));
}

Vec3 Cr3bp::libration_point(int index) const {
  if (index == 4 || index == 5) {
    return {0.5 - mu_, (index == 4 ? 1.0 : -1.0) * std::sqrt(3.0) / 2.0, 0.0};
  }
  if (index < 1 || index > 5) {
    throw InputError("Cr3bp::libration_point: index must be 1..5, got " + std::to_string(index));
  }
  // On the x axis the x-component of grad U is f(x) = x - (1-mu) s1/|s1|^3 - mu s2/|s2|^3,
  // s1 = x + mu, s2 = x - 1 + mu; f' = 1 + 2(1-mu)/|s1|^3 + 2 mu/|s2|^3 > 0, so f is increasing
  // on each interval between the singularities and has exactly one root there
  // (L3 < -mu < L1 < 1 - mu < L2). Safeguarded Newton (Newton inside a shrinking bracket).
  const double tiny = 1e-12;
  double lo, hi;
  if (index == 1) {
    lo = -mu_ + tiny;
    hi = 1.0 - mu_ - tiny;
  } else if (index == 2) {
    lo = 1.0 - mu_ + tiny;
    hi = 2.0;
  } else {
    lo = -2.0;
    hi = -mu_ - tiny;
  }
  auto f = [&](double x, double& df) {
    const double s1 = x + mu_, s2 = x - 1.0 + mu_;
    const double a1 = std::abs(s1), a2 = std::abs(s2);
    df = 1.0 + 2.0 * one_minus_mu_ / (a1 * a1 * a1) + 2.0 * mu_ / (a2 * a2 * a2);
    return x - one_minus_mu_ * s1 / (a1 * a1 * a1) - mu_ * s2 / (a2 * a2 * a2);
  };
  const double gamma = std::cbrt(mu_ / 3.0);  // Hill-sphere estimate of |L1,2 - P2|
  double x = index == 1   ? 1.0 - mu_ - gamma
             : index == 2 ? 1.0 - mu_ + gamma
                          : -1.0 - 5.0 * mu_ / 12.0;
  x = std::clamp(x, lo, hi);
  for (int it = 0; it < 200; ++it) {
    double df;
    const double fx = f(x, df);
    if (fx == 0.0) break;
    if (fx < 0.0)
      lo = x;
    else
      hi = x;
    double xn = x - fx / df;
    if (!(xn > lo && xn < hi)) xn = 0.5 * (lo + hi);
    if (std::abs(xn - x) <= 1e-16 * std::max(1.0, std::abs(x))) {
      x = xn;
      break;
    }
    x = xn;
  }
  return {x, 0.0, 0.0};
}

// ---- EphemerisModel -------------------------------------------------------------------------

EphemerisModel::EphemerisModel(const Ephemeris* ephemeris, const EphemerisModelOptions& options)
    : ephemeris_(ephemeris), central_(options.central), gm_(0.0), j2_(options.central_j2) {
  if (central_ != Body::Earth && central_ != Body::Moon) {
    throw InputError(std::string("EphemerisModel: central body must be earth or moon, got ") +
                     body_name(central_));
  }
  gm_ = body_gm(central_);
  if (options.third_bodies.size() > static_cast<std::size_t>(kMaxThirdBodies)) {
    throw InputError("EphemerisModel: at most 2 third bodies (from sun, earth, moon), got " +
                     std::to_string(options.third_bodies.size()));
  }
  for (Body b : options.third_bodies) {
    if (b == central_) {
      throw InputError(std::string("EphemerisModel: third body '") + body_name(b) +
                       "' is the central body");
    }
    for (int i = 0; i < n_third_; ++i) {
      if (third_[static_cast<std::size_t>(i)] == b) {
        throw InputError(std::string("EphemerisModel: third body '") + body_name(b) +
                         "' listed twice");
      }
    }
    third_[static_cast<std::size_t>(n_third_)] = b;
    third_gm_[static_cast<std::size_t>(n_third_)] = body_gm(b);
    ++n_third_;
  }
  if (n_third_ > 0 && ephemeris_ == nullptr) {
    throw InputError("EphemerisModel: ephemeris must not be null when third bodies are requested");
  }
  if (j2_) {
    const double n = options.j2_pole.norm();
    if (!(n > 0.0) || !std::isfinite(n)) {
      throw InputError("EphemerisModel: j2_pole must be a finite non-zero vector, got norm " +
                       message_number(n));
    }
    pole_ = options.j2_pole / n;
    if (central_ == Body::Earth) {
      j2_value_ = constants::kEarthJ2;
      j2_radius_ = constants::kEarthEquatorialRadius;
    } else {
      j2_value_ = constants::kMoonJ2;
      j2_radius_ = constants::kMoonMeanRadius;
    }
  }
}

// ---- Finite thrust --------------------------------------------------------------------------

EngineParameters EngineParameters::from_si(double thrust_n, double isp_s, double g0) {
  if (!(thrust_n >= 0.0) || !std::isfinite(thrust_n)) {
    throw InputError("EngineParameters::from_si: thrust_n must be finite and >= 0 N, got " +
                     message_number(thrust_n));
  }
  require_positive("EngineParameters::from_si", "isp_s", isp_s);
  require_positive("EngineParameters::from_si", "g0", g0);
  return EngineParameters{thrust_n, isp_s * g0};
}

EngineParameters cr3bp_engine(const Cr3bpSystem& system, double thrust_n, double isp_s,
                              double m0_kg, double g0) {
  require_positive("cr3bp_engine", "m0_kg", m0_kg);
  require_positive("cr3bp_engine", "system.length_m", system.length_m);
  require_positive("cr3bp_engine", "system.time_s", system.time_s);
  const EngineParameters si = EngineParameters::from_si(thrust_n, isp_s, g0);
  return EngineParameters{si.thrust / (m0_kg * system.acceleration_mps2()),
                          si.exhaust_velocity / system.velocity_mps()};
}

namespace detail {
void check_engine(const EngineParameters& e) {
  if (!(e.thrust >= 0.0) || !std::isfinite(e.thrust)) {
    throw InputError("finite thrust: engine.thrust must be finite and >= 0, got " +
                     message_number(e.thrust));
  }
  if (!(e.exhaust_velocity > 0.0) || !std::isfinite(e.exhaust_velocity)) {
    throw InputError("finite thrust: engine.exhaust_velocity must be finite and > 0, got " +
                     message_number(e.exhaust_velocity));
  }
}
void throw_nonpositive_mass(double m) {
  throw NumericalError("finite thrust: mass must stay > 0, got " + message_number(m) +
                       " (burn longer than the propellant allows?)");
}
void throw_zero_direction() {
  throw NumericalError("finite thrust: thrust direction vector u is zero");
}
}  // namespace detail

}  // namespace targetkit::dynamics
