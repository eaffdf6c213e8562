#include "targetkit/sim/landing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/geodesy.hpp"
#include "targetkit/core/roots.hpp"
#include "targetkit/descent/flight_angles.hpp"

namespace targetkit::sim {

using constants::kDegToRad;
using constants::kRadToDeg;

std::string_view to_string(StateConvention c) {
  return c == StateConvention::LocalHorizontal ? "local_horizontal" : "target_frame";
}

std::string_view to_string(GuidanceFrame f) {
  return f == GuidanceFrame::TargetTopocentric ? "target_topocentric" : "vehicle_curvilinear";
}

std::string_view to_string(LandingStatus s) {
  switch (s) {
    case LandingStatus::Completed:
      return "completed";
    case LandingStatus::Touchdown:
      return "touchdown";
    case LandingStatus::GuidanceFailed:
      return "guidance_failed";
    case LandingStatus::TimeLimit:
      return "time_limit";
  }
  return "unknown";
}

LandingTarget rea_bishop_primary_target() { return {58.9, 146.73, 100.0, -5.0}; }
LandingTarget rea_bishop_divert_target() { return {58.91649, 146.76298, 100.0, -5.0}; }

namespace {

/// Throws InputError with the formatted message when !ok (the message is built only then).
template <typename... A>
void require(bool ok, fmt::format_string<A...> f, A&&... a) {
  if (!ok) throw InputError(fmt::format(f, std::forward<A>(a)...));
}

void check_target(const LandingTarget& t, const char* name, const Planet& planet) {
  require(std::isfinite(t.latitude_deg) && std::abs(t.latitude_deg) < 90.0,
          "{}.latitude_deg must be finite and in (-90, 90); received {}", name, t.latitude_deg);
  require(std::isfinite(t.longitude_deg) && std::abs(t.longitude_deg) <= 360.0,
          "{}.longitude_deg must be finite and in [-360, 360]; received {}", name, t.longitude_deg);
  require(std::isfinite(t.altitude_m) && t.altitude_m > -planet.radius,
          "{}.altitude_m must be finite and > -R = {} m; received {}", name, -planet.radius,
          t.altitude_m);
  require(std::isfinite(t.altitude_rate_mps), "{}.altitude_rate_mps must be finite; received {}",
          name, t.altitude_rate_mps);
}

}  // namespace

void LandingConfig::validate() const {
  planet.validate();
  check_target(primary, "primary", planet);
  if (divert) check_target(*divert, "divert", planet);
  require(std::isfinite(redesignation_range_m) && redesignation_range_m > 0.0,
          "redesignation_range_m must be finite and > 0 m; received {}", redesignation_range_m);
  require(std::isfinite(accel.max) && accel.max > 0.0,
          "thrust acceleration maximum must be finite and > 0 m/s^2; received {}", accel.max);
  require(std::isfinite(accel.min) && accel.min >= 0.0,
          "thrust acceleration minimum must be finite and >= 0 m/s^2; received {}", accel.min);
  require(accel.min <= accel.max,
          "thrust acceleration minimum must be <= maximum = {} m/s^2; received {}", accel.max,
          accel.min);
  require(std::isfinite(guidance_gravity_mps2) && guidance_gravity_mps2 >= 0.0,
          "guidance_gravity_mps2 must be finite and >= 0; received {}", guidance_gravity_mps2);
  require(std::isfinite(guidance_period_s) && guidance_period_s > 0.0,
          "guidance_period_s must be finite and > 0 s; received {}", guidance_period_s);
  require(std::isfinite(open_loop_tgo_s) && open_loop_tgo_s >= 0.0,
          "open_loop_tgo_s must be finite and >= 0 s; received {}", open_loop_tgo_s);
  require(std::isfinite(step_s) && step_s > 0.0 && step_s <= guidance_period_s,
          "step_s must be finite and in (0, guidance_period_s = {}] s; received {}",
          guidance_period_s, step_s);
  require(std::isfinite(max_time_s) && max_time_s > 0.0,
          "max_time_s must be finite and > 0 s; received {}", max_time_s);
  require(std::isfinite(sample_interval_s) && sample_interval_s >= 0.0,
          "sample_interval_s must be finite and >= 0 s; received {}", sample_interval_s);
}

Vec6 initial_fixed_state(const LandingConfig& config, const ApproachState& s) {
  const double v[] = {s.range_north_m, s.range_east_m,    s.altitude_m,
                      s.speed_mps,     s.flight_path_deg, s.azimuth_deg};
  const char* names[] = {"range_north_m", "range_east_m",    "altitude_m",
                         "speed_mps",     "flight_path_deg", "azimuth_deg"};
  for (int i = 0; i < 6; ++i) {
    require(std::isfinite(v[i]), "initial state {} must be finite; received {}", names[i], v[i]);
  }
  require(s.speed_mps >= 0.0, "initial state speed_mps must be >= 0; received {}", s.speed_mps);
  require(s.altitude_m > -config.planet.radius,
          "initial state altitude_m must be > -R = {} m; received {}", -config.planet.radius,
          s.altitude_m);
  const TopocentricFrame f =
      topocentric_frame(config.primary.latitude_deg * kDegToRad,
                        config.primary.longitude_deg * kDegToRad, config.planet);
  const double g = s.flight_path_deg * kDegToRad, psi = s.azimuth_deg * kDegToRad;
  const Vec3 v_axes = enu_velocity(s.speed_mps, g, psi);
  if (config.convention == StateConvention::TargetFrame) {
    Vec6 topo;
    topo << s.range_east_m, s.range_north_m, s.altitude_m, v_axes;
    return topocentric_to_fixed(topo, f);
  }
  const Vec3 plane = f.origin_fixed + f.enu_to_fixed * Vec3(s.range_east_m, s.range_north_m, 0.0);
  const Vec3 up = plane.normalized();
  Vec6 x;
  x.head<3>() = (config.planet.radius + s.altitude_m) * up;
  const double lat = std::asin(std::clamp(up.z(), -1.0, 1.0));
  const double lon = std::atan2(up.y(), up.x());
  x.tail<3>() = enu_to_fixed_matrix(lon, lat) * v_axes;
  return x;
}

const std::vector<std::string>& landing_sample_columns() {
  static const std::vector<std::string> kColumns = [] {
    std::vector<std::string> v = descent::flight_sample_columns();
    v.insert(v.end(), {"latitude_deg", "longitude_deg", "altitude_rate_mps", "target"});
    return v;
  }();
  return kColumns;
}

std::vector<double> to_row(const LandingSample& s) {
  return {s.t_s,
          s.east_m,
          s.north_m,
          s.altitude_m,
          s.range_m,
          s.speed_mps,
          s.flight_path_angle_deg,
          s.thrust_pitch_deg,
          s.thrust_azimuth_deg,
          s.angle_of_attack_deg,
          s.time_to_go_s,
          s.thrust_accel_mps2,
          s.latitude_deg,
          s.longitude_deg,
          s.altitude_rate_mps,
          static_cast<double>(s.target)};
}

namespace {

using State = Vec7;  // planet-fixed position, velocity, int |a_T| dt

/// The flight's moving parts: the active guidance solution and the frame it was computed in.
// f at the two ends of one step, for Flight::event_step.
struct EventBracket {
  double f0 = 0.0, f1 = 0.0;
};

struct Flight {
  const LandingConfig& cfg;
  std::array<TopocentricFrame, 2> frames;
  std::array<Vec6, 2> targets;  // topocentric target state per frame
  int active = 0;
  descent::DescentSolution sol;
  bool have_solution = false;
  double t_call = 0.0;
  double t_final = 0.0;
  Mat3 cmd_frame = Mat3::Identity();  // enu -> fixed of the frame the command is expressed in
  int sol_target = -1;                // target index of sol

  /// Local east/north/up axes at planet-fixed position r.
  static Mat3 local_axes(const Vec3& r) {
    const Vec3 up = r.normalized();
    Vec3 east = Vec3::UnitZ().cross(up);
    if (east.norm() < 1e-12) east = Vec3::UnitY();
    east.normalize();
    Mat3 m;
    m.col(0) = east;
    m.col(1) = up.cross(east);
    m.col(2) = up;
    return m;
  }
  [[nodiscard]] Vec3 command_fixed(double t, const Vec3& r) const {
    if (!have_solution) return Vec3::Zero();
    const Vec3 a = sol.thrust_accel(t - t_call);
    if (cfg.guidance_frame == GuidanceFrame::VehicleCurvilinear) return local_axes(r) * a;
    return cmd_frame * a;
  }
  [[nodiscard]] State derivative(const State& x, double t) const {
    const Vec3 a = command_fixed(t, x.head<3>());
    const Vec6 d6 = fixed_frame_derivative(x.head<6>(), a, cfg.planet);
    State d;
    d.head<6>() = d6;
    d[6] = a.norm();
    return d;
  }
  [[nodiscard]] State rk4(const State& x, double t, double h) const {
    const State k1 = derivative(x, t);
    const State k2 = derivative(x + 0.5 * h * k1, t + 0.5 * h);
    const State k3 = derivative(x + 0.5 * h * k2, t + 0.5 * h);
    const State k4 = derivative(x + h * k3, t + h);
    return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  [[nodiscard]] double altitude(const State& x) const {
    return x.head<3>().norm() - cfg.planet.radius;
  }
  [[nodiscard]] double range(const State& x) const {
    const Vec3 p =
        frames[active].enu_to_fixed.transpose() * (x.head<3>() - frames[active].origin_fixed);
    return std::hypot(p.x(), p.y());
  }
  /// Step length in (0, h] at which f(rk4(x, t, s)) = 0, given f0 = f(x) > 0 >= f1 =
  /// f(rk4(x, t, h)): the upper end (the event's side) of the root's bracket, to 1e-9 s
  /// (core/roots.hpp on one RK4 step of variable length).
  template <class F>
  [[nodiscard]] double event_step(const State& x, double t, double h, const EventBracket& fs,
                                  F f) const {
    return bracketed_root([&](double s) { return f(rk4(x, t, s)); },
                          {.a = 0.0, .fa = fs.f0, .b = h, .fb = fs.f1}, 1e-9, 60)
        .hi;
  }
};

bool usable(const descent::DescentSolution& s) {
  if (!s.ok() || !std::isfinite(s.time_of_flight) || !(s.time_of_flight > 0.0)) return false;
  if (!s.c_v.allFinite() || !s.c_r.allFinite()) return false;
  return s.thrust_accel(0.0).allFinite() && s.thrust_accel(s.time_of_flight).allFinite();
}

}  // namespace

LandingResult simulate_landing(const LandingConfig& cfg, const ApproachState& initial,
                               const GuidanceLaw& guidance) {
  cfg.validate();
  require(static_cast<bool>(guidance), "guidance law must be set (received an empty function)");
  LandingResult result;
  LandingOutcome& out = result.outcome;
  const bool record = cfg.sample_interval_s > 0.0;

  Flight fl{cfg, {}, {}, 0, {}, false, 0.0, 0.0, Mat3::Identity()};
  auto make_target = [&](const LandingTarget& t, int i) {
    fl.frames[i] =
        topocentric_frame(t.latitude_deg * kDegToRad, t.longitude_deg * kDegToRad, cfg.planet);
    fl.targets[i] << 0.0, 0.0, t.altitude_m, 0.0, 0.0, t.altitude_rate_mps;
  };
  make_target(cfg.primary, 0);
  if (cfg.divert) make_target(*cfg.divert, 1);

  State x;
  x.head<6>() = initial_fixed_state(cfg, initial);
  x[6] = 0.0;
  double t = 0.0;

  if (record) {
    const auto n = static_cast<std::size_t>(cfg.max_time_s / cfg.sample_interval_s) + 16;
    result.trajectory.reserve(std::min<std::size_t>(n, 200000));
    // A reservation, not a limit: capped so that a long max_time_s sizes no huge allocation.
    const double calls = cfg.max_time_s / cfg.guidance_period_s + 4.0;
    result.calls.reserve(static_cast<std::size_t>(std::min(calls, 100000.0)));
  }
  double next_sample = 0.0;
  auto push_sample = [&](const State& xs, double ts) {
    const Vec6 xf = xs.head<6>();
    const Vec6 topo = fixed_to_topocentric(xf, fl.frames[fl.active]);
    const SphericalPoint sp = fixed_to_spherical(xf.head<3>(), cfg.planet);
    const LocalMotion lm = local_motion(xf);
    const Vec3 a = fl.command_fixed(ts, xf.head<3>());
    const LocalAngles la = local_angles(xf.head<3>(), a);
    const double an = a.norm();
    LandingSample s{};
    s.t_s = ts;
    s.east_m = topo[0];
    s.north_m = topo[1];
    s.altitude_m = sp.altitude_m;
    s.range_m = std::hypot(topo[0], topo[1]);
    s.speed_mps = lm.speed_mps;
    s.flight_path_angle_deg = lm.flight_path_rad * kRadToDeg;
    s.thrust_pitch_deg = la.pitch_rad * kRadToDeg;
    s.thrust_azimuth_deg = la.azimuth_rad * kRadToDeg;
    s.angle_of_attack_deg = descent::angle_of_attack_rad(a, xf.tail<3>()) * kRadToDeg;
    s.time_to_go_s = fl.have_solution ? std::max(0.0, fl.t_final - ts) : 0.0;
    s.thrust_accel_mps2 = an;
    s.latitude_deg = sp.latitude_rad * kRadToDeg;
    s.longitude_deg = sp.longitude_rad * kRadToDeg;
    s.altitude_rate_mps = lm.altitude_rate_mps;
    s.target = fl.active;
    s.fixed_state = xf;
    result.trajectory.push_back(s);
  };

  // One guidance call at time t; returns false when it gave no usable solution.
  auto call_guidance = [&]() {
    const Vec6 xf = x.head<6>();
    descent::DescentProblem p;
    if (cfg.guidance_frame == GuidanceFrame::TargetTopocentric) {
      const Vec6 topo = fixed_to_topocentric(xf, fl.frames[fl.active]);
      p.position = topo.head<3>();
      p.velocity = topo.tail<3>();
    } else {
      // curvilinear: great-circle distance and bearing to the site, geocentric altitude
      const Mat3 ax = Flight::local_axes(xf.head<3>());
      const Vec3 up = ax.col(2);
      const Vec3 site_up = fl.frames[fl.active].enu_to_fixed.col(2);
      const Vec3 along = site_up - site_up.dot(up) * up;  // toward the site, horizontal
      const double angle = std::atan2(up.cross(site_up).norm(), up.dot(site_up));
      const double s_arc = cfg.planet.radius * angle;
      Vec3 dir_local = Vec3::Zero();
      if (along.norm() > 0.0) dir_local = ax.transpose() * along.normalized();
      p.position = Vec3(-s_arc * dir_local.x(), -s_arc * dir_local.y(),
                        xf.head<3>().norm() - cfg.planet.radius);
      p.velocity = ax.transpose() * xf.tail<3>();
    }
    p.target_position = fl.targets[fl.active].head<3>();
    p.target_velocity = fl.targets[fl.active].tail<3>();
    p.gravity =
        guidance_gravity(xf, cfg.planet, cfg.guidance_gravity_mps2, cfg.centripetal_correction);
    p.accel = cfg.accel;
    p.surface_z = 0.0;
    GuidanceContext gctx;
    if (fl.have_solution && fl.sol_target == fl.active) {
      gctx.previous = &fl.sol;
      gctx.since_previous_s = t - fl.t_call;
    }
    const descent::DescentSolution s = guidance(p, gctx);
    ++out.guidance_calls;
    const bool ok = usable(s);
    if (record) {
      GuidanceCallRecord rec;
      rec.t_s = t;
      rec.target = fl.active;
      rec.ok = ok;
      rec.time_to_go_s = ok ? s.time_of_flight : 0.0;
      rec.performance_index_mps = ok ? s.performance_index : 0.0;
      rec.position = p.position;
      rec.velocity = p.velocity;
      rec.gravity = p.gravity;
      rec.below_surface = ok && s.passes_below_surface;
      rec.warm_started = s.warm_started;
      rec.dual_iterations = s.dual_iterations;
      result.calls.push_back(rec);
    }
    if (!ok) {
      ++out.guidance_failures;
      if (out.failure_reason == descent::InfeasibleReason::None) out.failure_reason = s.reason;
      return false;
    }
    if (s.passes_below_surface) out.predicted_below_surface = true;
    if (out.guidance_calls == 1 || !fl.have_solution) out.first_time_to_go_s = s.time_of_flight;
    fl.sol = s;
    fl.sol_target = fl.active;
    fl.have_solution = true;
    fl.t_call = t;
    fl.t_final = t + s.time_of_flight;
    fl.cmd_frame = fl.frames[fl.active].enu_to_fixed;
    return true;
  };

  auto finish = [&](LandingStatus status) {
    out.status = status;
    out.time_of_flight_s = t;
    out.performance_index_mps = x[6];
    const Vec6 xf = x.head<6>();
    const Vec6 topo = fixed_to_topocentric(xf, fl.frames[fl.active]);
    const SphericalPoint sp = fixed_to_spherical(xf.head<3>(), cfg.planet);
    const LocalMotion lm = local_motion(xf);
    out.final_topocentric = topo;
    out.final_latitude_deg = sp.latitude_rad * kRadToDeg;
    out.final_longitude_deg = sp.longitude_rad * kRadToDeg;
    FinalErrors& e = out.final;
    e.east_m = topo[0];
    e.north_m = topo[1];
    e.range_m = std::hypot(topo[0], topo[1]);
    e.altitude_m = sp.altitude_m;
    e.altitude_rate_mps = lm.altitude_rate_mps;
    e.horizontal_speed_mps = lm.horizontal_speed_mps;
    e.position_error_m = (topo.head<3>() - fl.targets[fl.active].head<3>()).norm();
    e.velocity_error_mps = (topo.tail<3>() - fl.targets[fl.active].tail<3>()).norm();
    if (record) push_sample(x, t);
    return result;
  };

  if (!call_guidance()) return finish(LandingStatus::GuidanceFailed);
  double next_call = t + cfg.guidance_period_s;
  if (record) {
    push_sample(x, t);
    next_sample = cfg.sample_interval_s;
  }
  const double eps = 1e-9;
  while (true) {
    const bool calls_remain = fl.t_final - next_call >= cfg.open_loop_tgo_s;
    double t_end = std::min({fl.t_final, t + cfg.step_s, cfg.max_time_s});
    if (calls_remain) t_end = std::min(t_end, next_call);
    const double h = t_end - t;
    State x1 = h > 0.0 ? fl.rk4(x, t, h) : x;
    double t1 = t_end;
    ++out.steps;
    // touchdown: altitude through zero
    const double alt0 = fl.altitude(x), alt1 = fl.altitude(x1);
    bool touchdown = false;
    if (alt0 > 0.0 && alt1 <= 0.0) {
      const double hs = fl.event_step(x, t, h, {.f0 = alt0, .f1 = alt1},
                                      [&](const State& s) { return fl.altitude(s); });
      x1 = fl.rk4(x, t, hs);
      t1 = t + hs;
      touchdown = true;
    }
    // redesignation: total range-to-go through the threshold
    bool redesignate = false;
    if (!touchdown && cfg.divert && !out.redesignated) {
      const double f0 = fl.range(x) - cfg.redesignation_range_m;
      const double f1 = fl.range(x1) - cfg.redesignation_range_m;
      if (f0 > 0.0 && f1 <= 0.0) {
        const double hs = fl.event_step(x, t, h, {.f0 = f0, .f1 = f1}, [&](const State& s) {
          return fl.range(s) - cfg.redesignation_range_m;
        });
        x1 = fl.rk4(x, t, hs);
        t1 = t + hs;
        redesignate = true;
      } else if (f0 <= 0.0 && t == 0.0) {
        redesignate = true;  // starts inside the redesignation range
        x1 = x;
        t1 = t;
      }
    }
    x = x1;
    t = t1;
    if (record && t >= next_sample - eps) {
      push_sample(x, t);
      while (next_sample <= t + eps) next_sample += cfg.sample_interval_s;
    }
    if (touchdown) return finish(LandingStatus::Touchdown);
    if (redesignate) {
      out.redesignated = true;
      out.redesignation_time_s = t;
      fl.active = 1;
      if (!call_guidance() && !fl.have_solution) return finish(LandingStatus::GuidanceFailed);
      if (!fl.have_solution || fl.t_call != t) {
        // the divert call failed: nothing sensible to fly toward the new site
        return finish(LandingStatus::GuidanceFailed);
      }
      next_call = t + cfg.guidance_period_s;
      continue;
    }
    if (t >= fl.t_final - eps) return finish(LandingStatus::Completed);
    if (t >= cfg.max_time_s - eps) return finish(LandingStatus::TimeLimit);
    if (calls_remain && t >= next_call - eps) {
      call_guidance();  // a failed call keeps the last command
      next_call = t + cfg.guidance_period_s;
    }
  }
}

}  // namespace targetkit::sim
