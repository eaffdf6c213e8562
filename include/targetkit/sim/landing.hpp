#pragma once
/// @file Closed-loop lunar landing simulation of Rea & Bishop section XII: a 3-DOF point mass
/// over a rotating spherical planet with inverse-square gravity (Table 4), perfect navigation
/// and control, the descent guidance called every `guidance_period_s` in the topocentric frame
/// of the active target with the gravity correction of eq 109, the last thrust-acceleration
/// profile flown open loop between calls and once time-to-go is below `open_loop_tgo_s`, and
/// an optional redesignation to a divert site at a total range-to-go (section XII.C).
///
/// Integration: classical fixed-step RK4 in the planet-fixed rotating frame (Coriolis and
/// centrifugal terms included), the thrust acceleration evaluated from the last guidance
/// solution at every stage; steps are shortened to land exactly on guidance calls, on the
/// final time and on the redesignation and touchdown events. No allocation per step (the
/// optional trajectory record is reserved in advance).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "targetkit/descent/problem.hpp"
#include "targetkit/descent/solution.hpp"
#include "targetkit/sim/planet.hpp"

namespace targetkit::sim {

/// One guidance call: the problem of Rea & Bishop section III posed in the target's
/// topocentric frame (position, velocity, target, switches, eq 109 gravity, bounds), answered
/// with a fixed-size solution whose thrust_accel(t) profile is flown open loop.
/// What a guidance law may use besides the problem: the last accepted solution of the same
/// target (its command profile is expressed in the frame the current problem is posed in) and
/// the time since that call, e.g. for a warm start.
struct GuidanceContext {
  const descent::DescentSolution* previous = nullptr;  ///< null on the first call / new target
  double since_previous_s = 0.0;                       ///< [s]
};
using GuidanceLaw =
    std::function<descent::DescentSolution(const descent::DescentProblem&, const GuidanceContext&)>;

/// Lander state in the quantities of Rea & Bishop Table 1 (also the dispersed quantities of
/// Table 5).
struct ApproachState {
  double range_north_m = 3100.0;    ///< range north of the (primary) target [m]
  double range_east_m = -21120.0;   ///< range east of the target [m] (ERRATA: also -11120)
  double altitude_m = 6000.0;       ///< geocentric altitude [m]
  double speed_mps = 350.0;         ///< planet-relative speed [m/s]
  double flight_path_deg = -18.65;  ///< planet-relative topocentric flight-path angle [deg]
  double azimuth_deg = 104.0;       ///< planet-relative azimuth from north toward east [deg]
};

/// How the Table 1 quantities become a position and velocity.
enum class StateConvention {
  /// Position: the point (east, north) of the target's topocentric tangent plane, moved along
  /// its radius to the given geocentric altitude; velocity: speed, flight-path angle and
  /// azimuth in the local horizontal frame at the vehicle (default).
  LocalHorizontal,
  /// All six quantities read as coordinates of the target's flat topocentric frame: position
  /// (east, north, altitude), velocity angles against the target's axes (the same mapping as
  /// descent::topocentric_state, i.e. the guidance problem of the first call).
  TargetFrame,
};
std::string_view to_string(StateConvention c);

/// Where the guidance problem of each call is posed.
enum class GuidanceFrame {
  /// Cartesian topocentric frame of the active target (X east, Y north, Z up at the site,
  /// origin on the surface below it); the command profile is held in that frame (default).
  TargetTopocentric,
  /// Topocentric frame at the vehicle's sub-point, with curvilinear coordinates: the vehicle
  /// at (-s sin b, -s cos b, altitude) and the target at (0, 0, h_f), s the great-circle
  /// distance and b the bearing from the vehicle to the site, velocity in the vehicle's local
  /// east/north/up axes. The frame moves with the vehicle, which is what the centripetal term
  /// of eq 109 stands for ("the centripetal acceleration of the topocentric frame"); the
  /// command profile is held in the vehicle's current local axes.
  VehicleCurvilinear,
};
std::string_view to_string(GuidanceFrame f);

/// A landing target (Rea & Bishop Table 2): site and the final altitude / altitude rate, zero
/// planet-relative horizontal velocity.
struct LandingTarget {
  double latitude_deg = 58.9;       ///< geocentric latitude [deg]
  double longitude_deg = 146.73;    ///< east longitude [deg]
  double altitude_m = 100.0;        ///< final geocentric altitude [m]
  double altitude_rate_mps = -5.0;  ///< final altitude rate [m/s]
};

/// Table 2 primary and divert sites (the divert at the printed coordinates, ERRATA).
LandingTarget rea_bishop_primary_target();
LandingTarget rea_bishop_divert_target();

/// Everything one closed-loop flight needs. Defaults: Rea & Bishop Tables 1-4.
struct LandingConfig {
  Planet planet = rea_bishop_moon();  ///< Table 4
  LandingTarget primary = rea_bishop_primary_target();
  std::optional<LandingTarget> divert;    ///< loaded at redesignation_range_m
  double redesignation_range_m = 2000.0;  ///< total range-to-go of the divert [m]
  ApproachState initial;                  ///< Table 1 (relative to the primary)
  StateConvention convention = StateConvention::LocalHorizontal;
  GuidanceFrame guidance_frame = GuidanceFrame::TargetTopocentric;
  descent::ThrustAccelBounds accel{5.5, 5.5};  ///< [m/s^2] (Table 3: constant 5.5)
  double guidance_gravity_mps2 = 1.635;        ///< g_o of eq 109 (Table 3)
  bool centripetal_correction = true;          ///< the V_h^2/R term of eq 109
  double guidance_period_s = 10.0;             ///< guidance call interval [s]
  double open_loop_tgo_s = 10.0;               ///< no calls once time-to-go < this [s]
  double step_s = 0.05;                        ///< RK4 step [s]
  double max_time_s = 2000.0;                  ///< give up after this flight time [s]
  double sample_interval_s = 0.0;              ///< trajectory record interval; 0 = none [s]

  /// @throws InputError naming the field, its range and the value.
  void validate() const;
};

/// Initial planet-fixed state (position [m], planet-relative velocity [m/s]) of a config.
/// @throws InputError for a non-finite quantity, a negative speed or altitude <= -R.
Vec6 initial_fixed_state(const LandingConfig& config, const ApproachState& state);

/// How a flight ended.
enum class LandingStatus {
  Completed,       ///< the last guidance solution's time-to-go reached zero
  Touchdown,       ///< altitude reached zero before that
  GuidanceFailed,  ///< the first call (or the call at redesignation) returned no solution
  TimeLimit,       ///< max_time_s elapsed
};
std::string_view to_string(LandingStatus s);

/// Final state against the active target, in the quantities of Rea & Bishop Table 6.
struct FinalErrors {
  double range_m = 0.0;            ///< horizontal distance from the target [m]
  double north_m = 0.0;            ///< topocentric north offset (Y) [m]
  double east_m = 0.0;             ///< topocentric east offset (X) [m]
  double altitude_m = 0.0;         ///< geocentric altitude [m] (Table 6 reports it, not its error)
  double altitude_rate_mps = 0.0;  ///< [m/s]
  double horizontal_speed_mps = 0.0;  ///< planet-relative horizontal speed [m/s]
  double position_error_m = 0.0;      ///< |r_topo - r_target| in the target frame [m]
  double velocity_error_mps = 0.0;    ///< |v_topo - v_target| [m/s]
};

/// Compact outcome of one flight (no heap memory: the Monte Carlo keeps one per run).
struct LandingOutcome {
  LandingStatus status = LandingStatus::GuidanceFailed;
  descent::InfeasibleReason failure_reason = descent::InfeasibleReason::None;
  double time_of_flight_s = 0.0;          ///< flight time to the end [s]
  double performance_index_mps = 0.0;     ///< int |a_T| dt = delta-V [m/s] (eq 2)
  FinalErrors final;                      ///< against the active target
  Vec6 final_topocentric = Vec6::Zero();  ///< in the active target's frame
  double final_latitude_deg = 0.0;
  double final_longitude_deg = 0.0;
  bool redesignated = false;
  double redesignation_time_s = 0.0;
  int guidance_calls = 0;
  int guidance_failures = 0;             ///< calls that returned no usable solution
  bool predicted_below_surface = false;  ///< a guidance solution's arc dipped below Z = 0
  double first_time_to_go_s = 0.0;       ///< tau of the first call [s]
  int steps = 0;                         ///< RK4 steps taken
  [[nodiscard]] bool completed() const { return status == LandingStatus::Completed; }
};

/// One recorded sample (columns of trajectory.csv; angles in degrees).
struct LandingSample {
  double t_s, east_m, north_m, altitude_m, range_m, speed_mps, flight_path_angle_deg,
      thrust_pitch_deg, thrust_azimuth_deg, angle_of_attack_deg, time_to_go_s, thrust_accel_mps2,
      latitude_deg, longitude_deg, altitude_rate_mps;
  int target;  ///< 0 primary, 1 divert
  /// Planet-fixed state (position [m], planet-relative velocity [m/s]); not a trajectory.csv
  /// column (the OEM export's input: fixed_to_inertial gives the simulation's inertial state).
  Vec6 fixed_state;
};
/// Column names of LandingSample (fixed_state excluded), in order.
const std::vector<std::string>& landing_sample_columns();
/// The sample as a row of doubles (same order as landing_sample_columns()).
std::vector<double> to_row(const LandingSample& s);

/// One guidance call as recorded (when recording).
struct GuidanceCallRecord {
  double t_s = 0.0;
  int target = 0;
  bool ok = false;
  double time_to_go_s = 0.0;
  double performance_index_mps = 0.0;  ///< the call's predicted int a_T dt to go [m/s]
  Vec3 position = Vec3::Zero();        ///< guidance-frame state at the call
  Vec3 velocity = Vec3::Zero();
  Vec3 gravity = Vec3::Zero();  ///< eq 109
  bool below_surface = false;
  bool warm_started = false;  ///< answered by the warm start (descent::DescentSolution)
  int dual_iterations = 0;    ///< the call's margin iterations (descent::DescentSolution)
};

struct LandingResult {
  LandingOutcome outcome;
  std::vector<LandingSample> trajectory;  ///< empty unless sample_interval_s > 0
  std::vector<GuidanceCallRecord> calls;  ///< filled when sample_interval_s > 0
};

/// Flies one closed-loop landing (Rea & Bishop section XII).
/// @throws InputError from config.validate() or for a non-finite initial state; a guidance
/// law that fails is not an exception (status GuidanceFailed, or the last command is kept).
LandingResult simulate_landing(const LandingConfig& config, const ApproachState& initial,
                               const GuidanceLaw& guidance);
/// Same, from the config's own initial state.
inline LandingResult simulate_landing(const LandingConfig& config, const GuidanceLaw& guidance) {
  return simulate_landing(config, config.initial, guidance);
}

}  // namespace targetkit::sim
