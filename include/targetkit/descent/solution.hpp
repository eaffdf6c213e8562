#pragma once
/// @file The solution of one powered-descent problem: time of flight, primer (thrust-plane)
/// coefficients, thrust-acceleration phases, performance index, status and flags, with the
/// trajectory evaluated in closed form (Rea & Bishop sections IV, V, VII).
///
/// The whole type is fixed-size: producing and evaluating one allocates nothing, so the
/// guidance law can return it from inside a control loop.
#include <array>
#include <string_view>
#include <vector>

#include "targetkit/core/types.hpp"

namespace targetkit::descent {

enum class DescentStatus { Ok, Infeasible };

/// Why a problem was reported infeasible (or None when Ok).
enum class InfeasibleReason {
  None,
  /// a_Tmax is below the physical limit |g| sin(theta_dVg) of Rea & Bishop eq 94, or the
  /// velocity-only problem (eqs 84-94) has no positive time of flight.
  VelocityUnreachable,
  /// No time of flight in the analytic bracket [lower eq 84-94, upper eq 95-108] (nor in the
  /// extended scan) satisfies the one-dimensional condition of section X: the target position
  /// cannot be reached with this thrust acceleration.
  PositionUnreachable,
  /// The bounded two-dimensional search found no structure that meets the final state.
  NoBoundedSolution,
};

/// Short fixed text for a reason (static storage, no allocation).
std::string_view to_string(InfeasibleReason reason);
std::string_view to_string(DescentStatus status);

/// Thrust-magnitude structure of the solution (Rea & Bishop section IV.B).
enum class ThrustStructure {
  Constant,           ///< one phase at the given constant a_T (section X)
  ConstantDirection,  ///< C_R = 0: constant direction, no final position constraint (XI.A)
  Vertical,           ///< everything along gravity: one-dimensional, direction flips once
  Max,                ///< bounded: a_Tmax throughout
  Min,                ///< bounded: a_Tmin throughout
  MaxMin,             ///< bounded: a_Tmax then a_Tmin
  MinMax,             ///< bounded: a_Tmin then a_Tmax
  MaxMinMax,          ///< bounded: a_Tmax, a_Tmin, a_Tmax
  OffBoundary,        ///< no position constraint, a_Tmin < a_T < a_Tmax (eqs 91-93)
};
std::string_view to_string(ThrustStructure structure);

/// One constant-magnitude thrust phase, in time-to-go tau = t_f - t (eq 11).
struct ThrustPhase {
  double accel = 0.0;      ///< a_T on the phase [m/s^2]
  double tgo_begin = 0.0;  ///< time-to-go at the start of the phase [s] (the larger value)
  double tgo_end = 0.0;    ///< time-to-go at the end of the phase [s]
};

/// Position and velocity at one instant (topocentric, X east, Y north, Z up).
struct DescentSample {
  double t = 0.0;                    ///< time since the start of the arc [s]
  Vec3 position = Vec3::Zero();      ///< [m]
  Vec3 velocity = Vec3::Zero();      ///< [m/s]
  Vec3 thrust_accel = Vec3::Zero();  ///< commanded thrust acceleration a_T u [m/s^2]
};

/// Solution of one descent problem. The thrust direction is the bilinear-tangent law
/// u(tau) = -(C_V + C_R tau) / |C_V + C_R tau| (Rea & Bishop eq 15, tau = time-to-go), the
/// magnitude is constant on each phase.
struct DescentSolution {
  DescentStatus status = DescentStatus::Infeasible;
  InfeasibleReason reason = InfeasibleReason::None;
  ThrustStructure structure = ThrustStructure::Constant;

  double time_of_flight = 0.0;          ///< tau_o [s] (eq 12)
  double performance_index = 0.0;       ///< J = int a_T dt [m/s] (eq 2)
  Vec3 c_v = Vec3::Zero();              ///< C_V, topocentric (eq 9 / eq 30)
  Vec3 c_r = Vec3::Zero();              ///< C_R [1/s], topocentric (eq 8 / eq 30)
  std::array<ThrustPhase, 3> phases{};  ///< first phase first
  int phase_count = 0;

  /// Thrust-plane quantities at the solution (eq 28-30, 60): angles [rad] from the
  /// Thrust-Plane X axis (along V~), rho = C_R / C_V [1/s].
  double theta_cv = 0.0;
  double theta_cr = 0.0;
  double rho = 0.0;

  /// Final-state miss of the closed-form trajectory against the target [m], [m/s]
  /// (components that are switched off by sigma are excluded).
  double position_miss = 0.0;
  double velocity_miss = 0.0;

  bool passes_below_surface = false;  ///< Z < surface_z somewhere on the arc
  double min_z = 0.0;                 ///< lowest Z found on the arc [m]

  /// Bracket used by the one-dimensional search: eqs 84-94 and eqs 95-108 [s].
  double tau_lower_bound = 0.0;
  double tau_upper_bound = 0.0;
  int function_evaluations = 0;  ///< evaluations of the section X condition
  /// Constant acceleration: proven minimum time. Every tau in [tau_lb, tau_o) has a direction
  /// (lambda_V, lambda_R) whose support-function test shows the target unreachable
  /// (minimum_time.hpp), to 1e-9 relative in tau and rounding in phi.
  bool certified_minimum = false;
  int dual_iterations = 0;  ///< Newton iterations of the reachability margins (Certified method)
  /// Answered by the warm start (ConstantAccelOptions::warm_start): Newton on the primer from
  /// the caller's guess, certified; no margin iterations, no section X evaluations.
  bool warm_started = false;

  // Initial state and gravity, kept for the closed-form evaluation below.
  Vec3 initial_position = Vec3::Zero();
  Vec3 initial_velocity = Vec3::Zero();
  Vec3 gravity = Vec3::Zero();

  [[nodiscard]] bool ok() const { return status == DescentStatus::Ok; }

  /// Unit thrust direction at time-to-go tau [s] (eq 15). Where the primer vanishes (a
  /// vertical direction flip) the direction of the later-time side is returned.
  [[nodiscard]] Vec3 thrust_direction_tgo(double tgo) const;
  /// Thrust-acceleration magnitude at time-to-go tau [m/s^2] (phase lookup).
  [[nodiscard]] double thrust_magnitude_tgo(double tgo) const;
  /// Commanded thrust acceleration a_T u at time t since the start of the arc [m/s^2];
  /// t is clamped to [0, tau_o]. Zero vector if the solution is not Ok.
  [[nodiscard]] Vec3 thrust_accel(double t) const;
  /// Position and velocity at time t in [0, tau_o], closed form (eq 26 with the integrals of
  /// eq 27 evaluated from tau_o - t to tau_o on each phase). Allocation-free.
  [[nodiscard]] DescentSample state_at(double t) const;
  /// n >= 2 equally spaced samples from t = 0 to t = tau_o (allocates the vector).
  /// @throws InputError if n < 2.
  [[nodiscard]] std::vector<DescentSample> sample(int n) const;
};

}  // namespace targetkit::descent
