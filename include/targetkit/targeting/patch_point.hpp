#pragma once
/// @file Patch points and arcs of the two-level targeter (TLT).
///
/// A trajectory is a sequence of patch points P_0 ... P_{N-1}; arc k runs from P_k to P_{k+1}.
/// Arc types (York & Howell, "Arc types", eq. 6): a split arc is a thrust subarc from t_k to
/// t_k + burn.duration, then a coast subarc to t_{k+1}; a thrust arc thrusts from t_k to
/// t_{k+1} (`Burn::whole_arc`); a coast arc has no burn. An impulsive maneuver is a velocity
/// discontinuity v_k^+ - v_k^- allowed at a patch point marked `maneuver`; a finite burn (Scarritt,
/// Marchand & Weeks sec. III) starts at a patch point that carries a `Burn`, with v_k^+ = v_k^-
/// (the burn, not an impulse, changes the velocity).
///
/// Units and frame are those of the arc propagator that flies the arcs (SI and ICRF axes for
/// the ephemeris and two-body models; nondimensional rotating frame for the CR3BP).
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"

namespace targetkit::targeting {

/// How a burn's three controls are read (`Burn::control()`).
enum class BurnControls {
  /// u: thrust direction, a vector normalized by the solver, constant thrust T
  /// (Scarritt, Marchand & Weeks, augmented state of eq. 1; dynamics::FiniteThrustVector).
  Direction,
  /// (γ, α, β): thrust T = T_max sin²γ along [cos α cos β, sin α cos β, sin β]
  /// (York & Howell eqs. 2-3; dynamics::FiniteThrustAngles).
  ThrottleAngles
};

/// A finite burn on the first part of an arc (a split arc), or on the whole arc (a thrust arc,
/// York & Howell "Arc types"): thrust and direction constant in `axes` over the burn, mass flow
/// dm/dt = -T / c.
struct Burn {
  std::string engine;  ///< engine name for reports, e.g. "main", "auxiliary"
  /// Thrust (T_max for ThrottleAngles) and exhaust velocity (propagator units).
  dynamics::EngineParameters engine_parameters;
  /// Axes in which the direction is constant: Model (inertial for the ephemeris model, the
  /// paper's model; rotating for the CR3BP), Inertial (for rotating models), or Vnb
  /// (velocity-normal-binormal of the state relative to `axes.vnb_center`).
  dynamics::ThrustAxesOptions axes;
  BurnControls controls = BurnControls::Direction;
  Vec3 direction = Vec3::UnitX();  ///< Direction: thrust direction in `axes` (normalized)
  Vec3 angles = Vec3::Zero();      ///< ThrottleAngles: (γ, α, β) [rad]
  double duration = 0.0;           ///< burn duration [propagator time], > 0
  /// Thrust arc: the burn lasts the whole arc (duration = t_{k+1} - t_k, set by the targeter
  /// and not a design variable); otherwise a split arc (thrust, then coast).
  bool whole_arc = false;
  /// Level I also varies v^+ at the burn start (York & Howell eq. 8); otherwise v^+ is
  /// overwritten by v^- (Scarritt, Marchand & Weeks; York & Howell's fixed-velocity option;
  /// at the first patch point v^+ is then held as given).
  bool velocity_design = false;

  /// The three controls the targeter varies: `direction` or `angles`.
  [[nodiscard]] Vec3& control() { return controls == BurnControls::Direction ? direction : angles; }
  [[nodiscard]] const Vec3& control() const {
    return controls == BurnControls::Direction ? direction : angles;
  }
  /// Thrust magnitude: T, or T_max sin²γ.
  [[nodiscard]] double thrust() const {
    if (controls == BurnControls::Direction) return engine_parameters.thrust;
    const double s = std::sin(angles[0]);
    return engine_parameters.thrust * s * s;
  }
  /// Mass flow rate T / c (positive) [propagator mass / time].
  [[nodiscard]] double mass_flow() const { return thrust() / engine_parameters.exhaust_velocity; }
  /// Propellant ṁ Δt [propagator mass].
  [[nodiscard]] double propellant() const { return mass_flow() * duration; }
  /// Rocket-equation ΔV of the burn started with `mass` (Scarritt, Marchand & Weeks eq. 22):
  /// ΔV = -c ln(1 - ṁ Δt / m). Infinite if the burn would use all the mass.
  [[nodiscard]] double delta_v(double mass) const {
    const double left = 1.0 - propellant() / mass;
    return left > 0.0 ? -engine_parameters.exhaust_velocity * std::log(left)
                      : std::numeric_limits<double>::infinity();
  }
  /// dΔV/dΔt = c ṁ / (m - ṁ Δt) (eq. 23) and dΔV/dm = -c ṁ Δt / (m (m - ṁ Δt)).
  [[nodiscard]] double delta_v_per_duration(double mass) const {
    return engine_parameters.exhaust_velocity * mass_flow() / (mass - propellant());
  }
  [[nodiscard]] double delta_v_per_mass(double mass) const {
    return -engine_parameters.exhaust_velocity * propellant() / (mass * (mass - propellant()));
  }
  /// dΔV/d(control): zero for Direction; for ThrottleAngles only γ acts, through
  /// ṁ = T_max sin²γ / c: dΔV/dγ = c Δt (dṁ/dγ) / (m - ṁ Δt), dṁ/dγ = T_max sin 2γ / c.
  [[nodiscard]] Vec3 delta_v_per_control(double mass) const {
    if (controls == BurnControls::Direction) return Vec3::Zero();
    const double dmdot =
        engine_parameters.thrust * std::sin(2.0 * angles[0]) / engine_parameters.exhaust_velocity;
    return Vec3(engine_parameters.exhaust_velocity * duration * dmdot / (mass - propellant()), 0.0,
                0.0);
  }
};

/// One node of the multiple-shooting discretization.
struct PatchPoint {
  std::string name;       ///< label used in reports, e.g. "TEI-1"
  double t = 0.0;         ///< epoch in propagator time (TDB s since J2000 for ephemeris models)
  Vec3 r = Vec3::Zero();  ///< position (the Level I target of the incoming arc)
  Vec3 v_minus = Vec3::Zero();  ///< incoming velocity (end of the previous arc)
  Vec3 v_plus = Vec3::Zero();   ///< outgoing velocity (start of the next arc; the Level I design)
  double mass = 0.0;            ///< mass at the start of the outgoing arc [kg]; 0 if not tracked
  double mass_minus = 0.0;      ///< mass at the end of the incoming arc (Level I fills it)
  bool maneuver = false;        ///< an impulsive ΔV = v_plus - v_minus is allowed here
  /// A finite burn starts here: the outgoing arc is a split or a thrust arc; the Level I design
  /// of that arc is the burn's controls and duration (eqs. 4-6), with v_plus too if
  /// `Burn::velocity_design` (else v_plus is overwritten by v_minus). Exclusive with `maneuver`.
  std::optional<Burn> burn;
  /// Level II may change these position components (false: the component is held).
  std::array<bool, 3> free_position{true, true, true};
  bool free_epoch = true;  ///< Level II may change t
  /// Level I may change these components of v_plus to reach the next position.
  std::array<bool, 3> level1_free_velocity{true, true, true};
};

/// The state [r; v].
[[nodiscard]] inline Vec6 make_state(const Vec3& r, const Vec3& v) {
  Vec6 x;
  x << r, v;
  return x;
}

/// Impulsive ΔV at patch point `point`: v_plus - v_minus.
[[nodiscard]] inline Vec3 delta_v(const PatchPoint& point) { return point.v_plus - point.v_minus; }

/// Throttle angles (γ, α, β) for thrust along `direction` in the burn's axes: the inverse of
/// FiniteThrustAngles::direction_in_axes (α = atan2(d_y, d_x), β = asin d_z of the unit
/// direction; +x for a zero direction).
[[nodiscard]] inline Vec3 throttle_angles_along(double gamma, const Vec3& direction) {
  const Vec3 d = direction.norm() > 0.0 ? Vec3(direction.normalized()) : Vec3::UnitX();
  return Vec3(gamma, std::atan2(d.y(), d.x()), std::asin(std::clamp(d.z(), -1.0, 1.0)));
}

}  // namespace targetkit::targeting
