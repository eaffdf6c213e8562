// Problem kinds of the powered-descent guidance (Rea & Bishop): `powered_descent` (one
// guidance solution from a state), `landing_simulation` (one closed-loop flight, optional
// divert) and `landing_monte_carlo` (dispersed closed-loop flights, Table 5).
// Scenario keys: docs/methods-sim.md (merged into docs/scenarios.md).
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "oem_export.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/flight_angles.hpp"
#include "targetkit/descent/problem.hpp"
#include "targetkit/descent/report.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/landing_study.hpp"
#include "targetkit/sim/monte_carlo.hpp"

namespace targetkit::io {

KindHandler kind_powered_descent();
KindHandler kind_landing_simulation();
KindHandler kind_landing_monte_carlo();

namespace {

using constants::kDegToRad;
using constants::kRadToDeg;
using nlohmann::json;

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

// ---------------------------------------------------------------------------------------
// powered_descent

json solution_json(const descent::DescentSolution& s) {
  json phases = json::array();
  for (int i = 0; i < s.phase_count; ++i) {
    phases.push_back({{"accel_mps2", s.phases[i].accel},
                      {"time_to_go_begin_s", s.phases[i].tgo_begin},
                      {"time_to_go_end_s", s.phases[i].tgo_end}});
  }
  return {{"status", std::string(descent::to_string(s.status))},
          {"reason", std::string(descent::to_string(s.reason))},
          {"structure", std::string(descent::to_string(s.structure))},
          {"time_of_flight_s", s.time_of_flight},
          {"performance_index_mps", s.performance_index},
          {"c_v", vec(s.c_v)},
          {"c_r_per_s", vec(s.c_r)},
          {"theta_cv_deg", s.theta_cv * kRadToDeg},
          {"theta_cr_deg", s.theta_cr * kRadToDeg},
          {"rho_per_s", s.rho},
          {"phases", phases},
          {"position_miss_m", s.position_miss},
          {"velocity_miss_mps", s.velocity_miss},
          {"passes_below_surface", s.passes_below_surface},
          {"min_z_m", s.min_z},
          {"tau_lower_bound_s", s.tau_lower_bound},
          {"tau_upper_bound_s", s.tau_upper_bound},
          {"function_evaluations", s.function_evaluations},
          {"certified_minimum", s.certified_minimum},
          {"dual_iterations", s.dual_iterations}};
}

class PoweredDescentRun final : public ProblemRun {
 public:
  explicit PoweredDescentRun(PoweredDescentSpec s) : s_(std::move(s)) {}
  RunOutput solve(const RunContext&) override {
    RunOutput out;
    auto rep = descent::solve_powered_descent(s_.problem, s_.samples);
    const descent::DescentSolution& sol = rep.solution;
    out.block = solution_json(sol);
    out.block["frame"] = "topocentric (X east, Y north, Z up), flat, uniform gravity";
    out.block["gravity_mps2"] = vec(s_.problem.gravity);
    out.block["thrust_accel_mps2"] = s_.problem.accel.max;
    out.result = std::move(rep.result);
    if (!sol.ok()) return out;
    const auto& fin = rep.final_state;
    out.block["final_position_m"] = vec(fin.position);
    out.block["final_velocity_mps"] = vec(fin.velocity);
    out.summary.push_back(fmt::format("time of flight {:.4f} s  (bracket [{:.3f}, {:.3f}] s)",
                                      sol.time_of_flight, sol.tau_lower_bound,
                                      sol.tau_upper_bound));
    out.summary.push_back(fmt::format("performance index {:.4f} m/s", sol.performance_index));
    return out;
  }

 private:
  PoweredDescentSpec s_;
};

/// Table 1 quantities or an explicit state.
Vec6 read_flat_state(const ScenarioNode& st) {
  if (st.has("position_m")) {
    Vec6 x;
    x << st.vec3("position_m"), st.vec3("velocity_mps");
    return x;
  }
  const double north = st.number("range_north_m");
  const double east = st.number("range_east_m");
  const double alt = st.number("altitude_m");
  const double speed = st.number("speed_mps", Range::non_negative());
  const double fpa = st.number("flight_path_deg", Range::closed(-90.0, 90.0));
  const double az = st.number("azimuth_deg", Range::closed(-360.0, 360.0));
  return descent::topocentric_state(north, east, alt, speed, fpa * kDegToRad, az * kDegToRad);
}

}  // namespace

PoweredDescentSpec parse_powered_descent(const ScenarioNode& root) {
  PoweredDescentSpec s;
  const Vec6 x = read_flat_state(root.child("initial_state"));
  s.problem.position = x.head<3>();
  s.problem.velocity = x.tail<3>();
  const auto tgt = root.child("target");
  s.problem.target_position = tgt.vec3("position_m");
  s.problem.target_velocity = tgt.vec3("velocity_mps");
  if (!tgt.boolean_or("constrain_position", true)) {
    s.problem.sigma.position = {false, false, false};
  }
  // Defaults: the library's DescentProblem (Table 3 gravity and thrust) and the spec's samples.
  const descent::DescentProblem d;
  s.problem.gravity =
      Vec3(0.0, 0.0, -root.number_or("gravity_mps2", -d.gravity.z(), Range::positive()));
  const double a = root.number_or("thrust_accel_mps2", d.accel.max, Range::positive());
  s.problem.accel = {a, a};
  s.problem.surface_z = root.number_or("surface_z_m", d.surface_z);
  s.samples = root.integer_or("samples", PoweredDescentSpec{}.samples, 2, 100000);
  descent::validate(s.problem, true);
  return s;
}

namespace {

std::unique_ptr<ProblemRun> load_powered_descent(const ScenarioNode& root, const Epoch&) {
  return std::make_unique<PoweredDescentRun>(parse_powered_descent(root));
}

// ---------------------------------------------------------------------------------------
// landing_simulation / landing_monte_carlo: shared configuration

sim::LandingTarget read_target(const ScenarioNode& n, const sim::LandingTarget& d) {
  sim::LandingTarget t;
  t.latitude_deg = n.number_or("latitude_deg", d.latitude_deg, Range{-90.0, 90.0, true, true});
  t.longitude_deg = n.number_or("longitude_deg", d.longitude_deg, Range::closed(-360.0, 360.0));
  t.altitude_m = n.number_or("altitude_m", d.altitude_m, Range{-1e5, 1e6, false, false});
  t.altitude_rate_mps = n.number_or("altitude_rate_mps", d.altitude_rate_mps);
  return t;
}

/// The kinds' trajectory record interval [s] when simulation.sample_interval_s is not given (the
/// library's LandingConfig records none by default; these kinds plot the flight).
constexpr double kSampleIntervalS = 0.5;

LandingSpec read_landing(const ScenarioNode& root) {
  LandingSpec s;
  sim::LandingConfig& c = s.config;
  if (auto m = root.child_opt("moon")) {
    // Defaults: the library's Moon (LandingConfig::planet, sim::rea_bishop_moon()).
    const sim::Planet moon = c.planet;
    c.planet.radius = m->number_or("radius_km", moon.radius / 1e3, Range::positive()) * 1e3;
    c.planet.gm = m->number_or("gm_km3ps2", moon.gm / 1e9, Range::positive()) * 1e9;
    if (m->has("rotation_period_h")) {
      const double period_h = m->number("rotation_period_h", Range::any());
      c.planet.rotation_rate = period_h == 0.0 ? 0.0 : constants::kTwoPi / (period_h * 3600.0);
    }
  }
  // Every default below is the library's: `c` starts as sim::LandingConfig{} (Tables 1-4).
  const auto st = root.child("initial_state");
  sim::ApproachState& x0 = c.initial;
  x0.range_north_m = st.number_or("range_north_m", x0.range_north_m);
  x0.range_east_m = st.number_or("range_east_m", x0.range_east_m);
  x0.altitude_m = st.number_or("altitude_m", x0.altitude_m, Range{0.0, 1e6, true, false});
  x0.speed_mps = st.number_or("speed_mps", x0.speed_mps, Range::non_negative());
  x0.flight_path_deg =
      st.number_or("flight_path_deg", x0.flight_path_deg, Range::closed(-90.0, 90.0));
  x0.azimuth_deg = st.number_or("azimuth_deg", x0.azimuth_deg, Range::closed(-360.0, 360.0));
  const std::string conv = st.string_or("convention", std::string(sim::to_string(c.convention)),
                                        {"local_horizontal", "target_frame"});
  c.convention = conv == "target_frame" ? sim::StateConvention::TargetFrame
                                        : sim::StateConvention::LocalHorizontal;
  c.primary = sim::rea_bishop_primary_target();
  if (auto p = root.child_opt("primary_target")) c.primary = read_target(*p, c.primary);
  if (auto d = root.child_opt("divert")) {
    s.divert = d->boolean_or("enabled", s.divert);
    const sim::LandingTarget dt = read_target(*d, sim::rea_bishop_divert_target());
    c.redesignation_range_m =
        d->number_or("redesignation_range_m", c.redesignation_range_m, Range::positive());
    if (s.divert) c.divert = dt;
  }
  if (auto v = root.child_opt("vehicle")) {
    const double a = v->number_or("thrust_accel_mps2", c.accel.max, Range::positive());
    c.accel = {a, a};
    if (v->has("min_thrust_accel_mps2")) {
      // bounded guidance (section IX): a_min <= a_T <= thrust_accel_mps2
      c.accel.min = v->number_or("min_thrust_accel_mps2", a, Range::closed(0.0, a));
      s.bounded = true;
    }
    s.mass_kg = v->number_or("initial_mass_kg", s.mass_kg, Range::non_negative());
    s.isp_s = v->number_or("isp_s", s.isp_s, Range::non_negative());
  }
  if (auto g = root.child_opt("guidance")) {
    // g_o of eq 109: Table 3's 1.635 m/s^2 (or surface_gravity_mps2), or the simulation's own
    // GM/R^2 (gravity: model), which removes the Table 3 / Table 4 mismatch
    const std::string gsrc = g->string_or("gravity", "table3", {"table3", "model"});
    if (gsrc == "model") {
      if (g->has("surface_gravity_mps2")) {
        g->fail("surface_gravity_mps2",
                "guidance.gravity: model takes g_o = moon.gm_km3ps2 / moon.radius_km^2; remove "
                "guidance.surface_gravity_mps2 or set guidance.gravity: table3");
      }
      c.guidance_gravity_mps2 = c.planet.surface_gravity();
      s.gravity_model = true;
    } else {
      c.guidance_gravity_mps2 =
          g->number_or("surface_gravity_mps2", c.guidance_gravity_mps2, Range::non_negative());
    }
    c.centripetal_correction = g->boolean_or("centripetal_correction", c.centripetal_correction);
    s.warm_start = g->boolean_or("warm_start", s.warm_start);
    if (s.warm_start && s.bounded) {
      g->fail("warm_start",
              "the bounded-thrust guidance (vehicle.min_thrust_accel_mps2) has no warm start; "
              "set guidance.warm_start: false or remove vehicle.min_thrust_accel_mps2");
    }
    c.guidance_period_s = g->number_or("period_s", c.guidance_period_s, Range::closed(1e-3, 1e4));
    c.open_loop_tgo_s =
        g->number_or("open_loop_time_to_go_s", c.open_loop_tgo_s, Range::non_negative());
    const std::string frame = g->string_or("frame", std::string(sim::to_string(c.guidance_frame)),
                                           {"target_topocentric", "vehicle_curvilinear"});
    c.guidance_frame = frame == "vehicle_curvilinear" ? sim::GuidanceFrame::VehicleCurvilinear
                                                      : sim::GuidanceFrame::TargetTopocentric;
  }
  // Physical bounds: a step or sample interval below a millisecond, or a flight limit above a
  // day, is not a landing (a denormal step_s hung the simulation, a huge max_time_s sized an
  // allocation); the step and sample counts they imply stay below kMaxSteps and kMaxSamples.
  constexpr double kMinStep = 1e-3, kMaxFlight = 86400.0;
  constexpr double kMaxSteps = 1e7, kMaxSamples = 1e6;
  if (auto m = root.child_opt("simulation")) {
    c.step_s = m->number_or("step_s", c.step_s, Range::closed(kMinStep, 10.0));
    c.max_time_s = m->number_or("max_time_s", c.max_time_s, Range{0.0, kMaxFlight, true, false});
    c.sample_interval_s =
        m->number_or("sample_interval_s", kSampleIntervalS, Range::closed(kMinStep, 1e6));
    if (c.max_time_s / c.step_s > kMaxSteps) {
      m->fail(m->has("max_time_s") ? "max_time_s" : "step_s",
              fmt::format("max_time_s / step_s = {:.0f} steps, more than {:.0f}",
                          c.max_time_s / c.step_s, kMaxSteps));
    }
    if (c.max_time_s / c.sample_interval_s > kMaxSamples) {
      m->fail(m->has("max_time_s") ? "max_time_s" : "sample_interval_s",
              fmt::format("max_time_s / sample_interval_s = {:.0f} samples, more than {:.0f}",
                          c.max_time_s / c.sample_interval_s, kMaxSamples));
    }
  } else {
    c.sample_interval_s = kSampleIntervalS;
  }
  // The integration step cannot exceed the guidance period: name the key that was set.
  if (c.step_s > c.guidance_period_s) {
    const auto m = root.child_opt("simulation");
    const auto g = root.child_opt("guidance");
    const bool period_set = g && g->has("period_s") && g->overridden("period_s");
    if (m && m->has("step_s") && (m->overridden("step_s") || !period_set)) {
      m->fail("step_s", fmt::format("expected a step <= guidance.period_s = {:g} s, found {:g}",
                                    c.guidance_period_s, c.step_s));
    }
    root.child("guidance")
        .fail("period_s", fmt::format("expected a period >= simulation.step_s = {:g} s, found {:g}",
                                      c.step_s, c.guidance_period_s));
  }
  if (auto t = root.child_opt("tolerance")) {
    s.position_tol = t->number_or("position_m", s.position_tol, Range::positive());
    s.velocity_tol = t->number_or("velocity_mps", s.velocity_tol, Range::positive());
  }
  if (root.has("epoch")) s.epoch = root.epoch("epoch");
  try {
    c.validate();
    (void)sim::initial_fixed_state(c, c.initial);
  } catch (const InputError& e) {
    root.fail("initial_state", e.what());
  }
  return s;
}

/// The scenario's guidance law: bounded (vehicle.min_thrust_accel_mps2 given) or constant
/// acceleration, warm-started when guidance.warm_start is true.
sim::GuidanceLaw guidance_law(const LandingSpec& s) {
  if (s.bounded) return sim::bounded_acceleration_guidance();
  return sim::constant_acceleration_guidance(descent::guidance_default_options(), s.warm_start);
}

json outcome_json(const sim::LandingOutcome& o) {
  return {{"status", std::string(sim::to_string(o.status))},
          {"failure_reason", std::string(descent::to_string(o.failure_reason))},
          {"time_of_flight_s", o.time_of_flight_s},
          {"performance_index_mps", o.performance_index_mps},
          {"total_range_m", o.final.range_m},
          {"north_range_m", o.final.north_m},
          {"east_range_m", o.final.east_m},
          {"altitude_m", o.final.altitude_m},
          {"altitude_rate_mps", o.final.altitude_rate_mps},
          {"horizontal_speed_mps", o.final.horizontal_speed_mps},
          {"position_error_m", o.final.position_error_m},
          {"velocity_error_mps", o.final.velocity_error_mps},
          {"final_latitude_deg", o.final_latitude_deg},
          {"final_longitude_deg", o.final_longitude_deg},
          {"redesignated", o.redesignated},
          {"redesignation_time_s", o.redesignation_time_s},
          {"guidance_calls", o.guidance_calls},
          {"guidance_failures", o.guidance_failures},
          {"predicted_below_surface", o.predicted_below_surface},
          {"first_time_to_go_s", o.first_time_to_go_s},
          {"rk4_steps", o.steps}};
}

json target_json(const sim::LandingTarget& t) {
  return {{"latitude_deg", t.latitude_deg},
          {"longitude_deg", t.longitude_deg},
          {"altitude_m", t.altitude_m},
          {"altitude_rate_mps", t.altitude_rate_mps}};
}

json config_json(const sim::LandingConfig& c) {
  json j = {{"moon",
             {{"radius_m", c.planet.radius},
              {"gm_m3ps2", c.planet.gm},
              {"rotation_rate_radps", c.planet.rotation_rate}}},
            {"initial_state",
             {{"range_north_m", c.initial.range_north_m},
              {"range_east_m", c.initial.range_east_m},
              {"altitude_m", c.initial.altitude_m},
              {"speed_mps", c.initial.speed_mps},
              {"flight_path_deg", c.initial.flight_path_deg},
              {"azimuth_deg", c.initial.azimuth_deg},
              {"convention", std::string(sim::to_string(c.convention))}}},
            {"primary_target", target_json(c.primary)},
            {"thrust_accel_mps2", c.accel.max},
            {"guidance_surface_gravity_mps2", c.guidance_gravity_mps2},
            {"centripetal_correction", c.centripetal_correction},
            {"guidance_frame", std::string(sim::to_string(c.guidance_frame))},
            {"guidance_period_s", c.guidance_period_s},
            {"open_loop_time_to_go_s", c.open_loop_tgo_s},
            {"step_s", c.step_s}};
  if (c.divert) {
    j["divert_target"] = target_json(*c.divert);
    j["redesignation_range_m"] = c.redesignation_range_m;
  }
  return j;
}

/// The guidance's first-call optimum (sim::first_call_optimum) as the report shows it.
struct FirstCall {
  bool ok = false;
  double tof = 0.0, pi = 0.0;
  Vec3 rf = Vec3::Zero(), vf = Vec3::Zero();
};
FirstCall first_call(const std::optional<descent::DescentSolution>& s) {
  if (!s) return {};
  const auto fin = s->state_at(s->time_of_flight);
  return {true, s->time_of_flight, s->performance_index, fin.position, fin.velocity};
}

std::string num(double v, int prec = 4) {
  if (!std::isfinite(v)) return "—";
  const double a = std::abs(v);
  // Scientific notation for very small or large values; prec 0 (whole metres) keeps one
  // significant digit there (a 1 mm target altitude asked fmt for precision -1).
  if (a != 0.0 && (a < 1e-2 || a >= 1e5)) return fmt::format("{:.{}e}", v, std::max(prec - 1, 0));
  return fmt::format("{:.{}f}", v, prec);
}

/// Table 6 layout (Rea & Bishop): Parameter | Units | Target | Optimizer | Nominal | Min |
/// Mean | Max. `mc` may be null (single flight).
std::string table6_markdown(const sim::LandingConfig& c, const FirstCall& opt,
                            const sim::LandingOutcome& nom, const sim::MonteCarloSummary* mc,
                            const sim::LandingOutcome* nominal_primary) {
  const sim::LandingTarget& tgt = c.divert ? *c.divert : c.primary;
  std::string md;
  md += nominal_primary ? "| Parameter | Units | Target | Nominal (primary) | Nominal (divert)"
                        : "| Parameter | Units | Target | Guidance optimum (first call) | Nominal";
  md += mc ? " | Min | Mean | Max |\n" : " |\n";
  md += mc ? "|---|---|---|---|---|---|---|---|\n" : "|---|---|---|---|---|\n";
  struct Row {
    const char* name;
    const char* unit;
    std::string target;
    double o, n;
    const sim::Statistic* st;
    double p;
  };
  const double opt_range = opt.ok ? std::hypot(opt.rf.x(), opt.rf.y()) : NAN;
  const double opt_hs = opt.ok ? std::hypot(opt.vf.x(), opt.vf.y()) : NAN;
  const sim::LandingOutcome np = nominal_primary ? *nominal_primary : sim::LandingOutcome{};
  std::vector<Row> rows = {
      {"Total Range", "m", "0", opt_range, nom.final.range_m, mc ? &mc->range_m : nullptr,
       np.final.range_m},
      {"North Range", "m", "0", opt.ok ? opt.rf.y() : NAN, nom.final.north_m,
       mc ? &mc->north_m : nullptr, np.final.north_m},
      {"East Range", "m", "0", opt.ok ? opt.rf.x() : NAN, nom.final.east_m,
       mc ? &mc->east_m : nullptr, np.final.east_m},
      {"Geocentric Altitude", "m", num(tgt.altitude_m, 0), opt.ok ? opt.rf.z() : NAN,
       nom.final.altitude_m, mc ? &mc->altitude_m : nullptr, np.final.altitude_m},
      {"Geocentric Altitude Rate", "m/s", num(tgt.altitude_rate_mps, 0), opt.ok ? opt.vf.z() : NAN,
       nom.final.altitude_rate_mps, mc ? &mc->altitude_rate_mps : nullptr,
       np.final.altitude_rate_mps},
      {"Planet Relative Horizontal Velocity", "m/s", "0", opt_hs, nom.final.horizontal_speed_mps,
       mc ? &mc->horizontal_speed_mps : nullptr, np.final.horizontal_speed_mps},
      {"Time-of-Flight", "s", "-", opt.tof, nom.time_of_flight_s,
       mc ? &mc->time_of_flight_s : nullptr, np.time_of_flight_s},
      {"Performance Index", "m/s", "-", opt.pi, nom.performance_index_mps,
       mc ? &mc->performance_index_mps : nullptr, np.performance_index_mps},
  };
  for (const auto& r : rows) {
    md += fmt::format("| {} | {} | {} | {} | {}", r.name, r.unit, r.target,
                      nominal_primary ? num(r.p) : (opt.ok ? num(r.o) : "—"), num(r.n));
    if (mc) md += fmt::format(" | {} | {} | {}", num(r.st->min), num(r.st->mean), num(r.st->max));
    md += " |\n";
  }
  return md;
}

/// The touchdown acceptance and the vehicle figures of the landing reports.
sim::LandingReportOptions report_options(const LandingSpec& s) {
  return {s.position_tol, s.velocity_tol, s.mass_kg, s.isp_s};
}

json calls_json(const sim::LandingResult& r) {
  json a = json::array();
  for (const auto& k : r.calls) {
    a.push_back({{"t_s", k.t_s},
                 {"target", k.target == 0 ? "primary" : "divert"},
                 {"ok", k.ok},
                 {"time_to_go_s", k.time_to_go_s},
                 {"performance_index_to_go_mps", k.performance_index_mps},
                 {"position_m", vec(k.position)},
                 {"velocity_mps", vec(k.velocity)},
                 {"gravity_mps2", vec(k.gravity)},
                 {"below_surface", k.below_surface},
                 {"warm_started", k.warm_started},
                 {"dual_iterations", k.dual_iterations}});
  }
  return a;
}

/// trajectory.oem of a flight (the nominal one of a campaign): Moon-centred ICRF states when the
/// scenario has an epoch (moon_landing_history), else the reason there is none.
void attach_landing_oem(RunOutput& out, const LandingSpec& s, const sim::LandingResult& flight,
                        const char* kind, const char* which) {
  if (!s.epoch) {
    out.no_ephemeris_reason = fmt::format(
        "{} has no epoch: the simulation's frame (the Moon's planet-fixed frame at t = 0) is "
        "placed in the ICRF by the IAU Moon orientation at the scenario's epoch (add epoch: "
        "YYYY-MM-DDThh:mm:ss TDB or UTC, or --set epoch=...)",
        kind);
    return;
  }
  for (auto& m : out.result.maneuvers) m.start_epoch = *s.epoch + m.start_s;
  const sim::LandingConfig& c = s.config;
  const sim::LandingTarget& site = c.divert && flight.outcome.redesignated ? *c.divert : c.primary;
  const Vec3 site_fixed = sim::spherical_to_fixed(site.latitude_deg * kDegToRad,
                                                  site.longitude_deg * kDegToRad, 0.0, c.planet);
  attach_ephemeris(out, [&] {
    return moon_landing_history(
        flight.trajectory, out.result.maneuvers, c.planet, site_fixed, *s.epoch,
        {fmt::format("targetkit {}: Rea & Bishop closed-loop lunar landing (3-DOF point mass, "
                     "inverse-square gravity, spherical Moon); {}.",
                     kind, which)});
  });
}

class LandingSimulationRun final : public ProblemRun {
 public:
  explicit LandingSimulationRun(LandingSpec s) : s_(std::move(s)) {}
  RunOutput solve(const RunContext&) override {
    RunOutput out;
    const sim::LandingStudy study = sim::study_landing(s_.config, guidance_law(s_));
    const sim::LandingResult& r = study.flight;
    const auto& o = r.outcome;
    out.result = sim::landing_report(study, report_options(s_));
    out.result.message =
        fmt::format("{} after {:.4f} s, {} guidance calls ({} failed){}", sim::to_string(o.status),
                    o.time_of_flight_s, o.guidance_calls, o.guidance_failures,
                    o.status == sim::LandingStatus::GuidanceFailed
                        ? fmt::format(": {}", descent::to_string(o.failure_reason))
                        : std::string());
    const FirstCall fc = first_call(study.first_call);
    out.block["config"] = config_json(s_.config);
    out.block["config"]["guidance_gravity"] = s_.gravity_model ? "model" : "table3";
    out.block["config"]["guidance_law"] = s_.bounded ? "bounded" : "constant";
    out.block["config"]["guidance_warm_start"] = s_.warm_start;
    out.block["config"]["min_thrust_accel_mps2"] = s_.config.accel.min;
    out.block["nominal"] = outcome_json(o);
    out.block["guidance_calls"] = calls_json(r);
    if (fc.ok) {
      out.block["first_call_optimum"] = {{"time_of_flight_s", fc.tof},
                                         {"performance_index_mps", fc.pi},
                                         {"final_position_m", vec(fc.rf)},
                                         {"final_velocity_mps", vec(fc.vf)}};
    }
    if (s_.mass_kg > 0.0 && s_.isp_s > 0.0)
      out.block["nominal"]["propellant_kg"] = out.result.maneuvers.front().propellant_kg;
    attach_landing_oem(out, s_, r, "landing_simulation", "the flight");
    const std::optional<sim::LandingOutcome>& primary_nominal = study.primary_nominal;
    if (primary_nominal) out.block["nominal_primary"] = outcome_json(*primary_nominal);
    out.block["table6_markdown"] =
        table6_markdown(s_.config, fc, o, nullptr, primary_nominal ? &*primary_nominal : nullptr);
    out.summary.push_back(fmt::format(
        "final: range {:.3g} m, altitude {:.3f} m, altitude rate {:.3f} m/s, horizontal speed "
        "{:.3g} m/s",
        o.final.range_m, o.final.altitude_m, o.final.altitude_rate_mps,
        o.final.horizontal_speed_mps));
    out.summary.push_back(fmt::format("time of flight {:.4f} s, performance index {:.4f} m/s",
                                      o.time_of_flight_s, o.performance_index_mps));
    if (o.redesignated) {
      out.summary.push_back(
          fmt::format("redesignated to the divert site at t = {:.3f} s", o.redesignation_time_s));
    }
    return out;
  }

 private:
  LandingSpec s_;
};

}  // namespace

LandingSpec parse_landing_simulation(const ScenarioNode& root) { return read_landing(root); }

namespace {

std::unique_ptr<ProblemRun> load_landing_simulation(const ScenarioNode& root, const Epoch&) {
  return std::make_unique<LandingSimulationRun>(parse_landing_simulation(root));
}

// ---------------------------------------------------------------------------------------
// landing_monte_carlo

json statistic_json(const sim::Statistic& s) {
  return {{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
}

json summary_json(const sim::MonteCarloSummary& s) {
  return {{"runs", s.runs},
          {"completed", s.completed},
          {"within_tolerance", s.within_tolerance},
          {"position_tolerance_m", s.position_tolerance_m},
          {"velocity_tolerance_mps", s.velocity_tolerance_mps},
          {"redesignated", s.redesignated},
          {"guidance_failures", s.guidance_failures},
          {"predicted_below_surface", s.predicted_below_surface},
          {"total_range_m", statistic_json(s.range_m)},
          {"north_range_m", statistic_json(s.north_m)},
          {"east_range_m", statistic_json(s.east_m)},
          {"altitude_m", statistic_json(s.altitude_m)},
          {"altitude_rate_mps", statistic_json(s.altitude_rate_mps)},
          {"horizontal_speed_mps", statistic_json(s.horizontal_speed_mps)},
          {"position_error_m", statistic_json(s.position_error_m)},
          {"velocity_error_mps", statistic_json(s.velocity_error_mps)},
          {"time_of_flight_s", statistic_json(s.time_of_flight_s)},
          {"performance_index_mps", statistic_json(s.performance_index_mps)},
          {"propellant_kg", statistic_json(s.propellant_kg)}};
}

constexpr const char* kRunColumns =
    "run,range_north_m,range_east_m,altitude0_m,speed0_mps,flight_path0_deg,azimuth0_deg,"
    "status,time_of_flight_s,performance_index_mps,total_range_m,north_range_m,east_range_m,"
    "altitude_m,altitude_rate_mps,horizontal_speed_mps,position_error_m,velocity_error_mps,"
    "redesignated,guidance_calls,guidance_failures,within_tolerance";

class LandingMonteCarloRun final : public ProblemRun {
 public:
  explicit LandingMonteCarloRun(LandingSpec s) : s_(std::move(s)) {}
  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    sim::MonteCarloOptions o = s_.mc;
    o.processes = ctx.processes;
    const int ranks = ctx.processes ? ctx.processes->size() : 1;
    const auto t0 = std::chrono::steady_clock::now();
    if (ctx.progress) {
      o.progress = [&](std::size_t done, std::size_t total) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double left = done > 0 ? el * static_cast<double>(total - done) / done : 0.0;
        ctx.progress(fmt::format(
            "landing_monte_carlo: {}/{} runs{} ({:.1f}%), {:.1f} s elapsed, "
            "~{:.0f} s left",
            done, total, ranks > 1 ? fmt::format(" of this rank ({} ranks)", ranks) : "",
            100.0 * done / total, el, left));
      };
    }
    const sim::MonteCarloStudy study =
        sim::study_monte_carlo(s_.config, guidance_law(s_), o, s_.plot_runs);
    const sim::LandingResult& nominal = study.nominal;
    const sim::MonteCarloResult& mc = study.campaign;
    const auto& sm = mc.summary;

    // trajectories for the plots: nominal (run -1), without the divert (-2) and the first
    // plot_runs dispersed runs; status, constraints and the maneuver (sim::monte_carlo_report)
    out.result = sim::monte_carlo_report(study, report_options(s_));
    std::optional<sim::LandingOutcome> primary_nominal;
    if (study.primary_nominal) primary_nominal = study.primary_nominal->outcome;
    attach_landing_oem(out, s_, nominal, "landing_monte_carlo", "the nominal (undispersed) run");
    const std::string on = ranks > 1 ? fmt::format("{} ranks x {} threads", ranks, mc.threads_used)
                                     : fmt::format("{} threads", mc.threads_used);
    out.result.message = fmt::format(
        "{} dispersed runs on {} in {:.2f} s ({:.0f} runs/s): {} completed, {} within "
        "{} m / {} m/s",
        sm.runs, on, mc.wall_time_s, sm.runs / std::max(mc.wall_time_s, 1e-9), sm.completed,
        sm.within_tolerance, sm.position_tolerance_m, sm.velocity_tolerance_mps);

    const FirstCall fc = first_call(study.first_call);
    out.block["config"] = config_json(s_.config);
    out.block["config"]["guidance_gravity"] = s_.gravity_model ? "model" : "table3";
    out.block["config"]["guidance_law"] = s_.bounded ? "bounded" : "constant";
    out.block["config"]["guidance_warm_start"] = s_.warm_start;
    out.block["config"]["min_thrust_accel_mps2"] = s_.config.accel.min;
    out.block["nominal"] = outcome_json(nominal.outcome);
    if (primary_nominal) out.block["nominal_primary"] = outcome_json(*primary_nominal);
    out.block["monte_carlo"] = {{"runs", sm.runs},
                                {"seed", o.seed},
                                {"threads", mc.threads_used},
                                {"ranks", mc.ranks},
                                {"wall_time_s", mc.wall_time_s},
                                {"runs_per_s", sm.runs / std::max(mc.wall_time_s, 1e-9)},
                                {"dispersions",
                                 {{"range_north_m", o.dispersions.range_north_m},
                                  {"range_east_m", o.dispersions.range_east_m},
                                  {"altitude_m", o.dispersions.altitude_m},
                                  {"speed_mps", o.dispersions.speed_mps},
                                  {"flight_path_deg", o.dispersions.flight_path_deg},
                                  {"azimuth_deg", o.dispersions.azimuth_deg}}}};
    out.block["summary"] = summary_json(sm);
    out.block["table6_markdown"] = table6_markdown(s_.config, fc, nominal.outcome, &sm,
                                                   primary_nominal ? &*primary_nominal : nullptr);
    out.block["runs_file"] = "runs.csv";
    if (mc.runs.size() <= 1000) {
      json rows = json::array();
      for (const auto& r : mc.runs) {
        json j = outcome_json(r.outcome);
        j["run"] = r.index;
        j["initial_state"] = {{"range_north_m", r.initial.range_north_m},
                              {"range_east_m", r.initial.range_east_m},
                              {"altitude_m", r.initial.altitude_m},
                              {"speed_mps", r.initial.speed_mps},
                              {"flight_path_deg", r.initial.flight_path_deg},
                              {"azimuth_deg", r.initial.azimuth_deg}};
        rows.push_back(j);
      }
      out.block["runs"] = rows;
    }
    if (!ctx.output_dir.empty()) write_runs(ctx.output_dir + "/runs.csv", mc, sm);

    out.summary.push_back(fmt::format(
        "position error min/mean/max {:.3g}/{:.3g}/{:.3g} m, velocity error {:.3g}/{:.3g}/{:.3g} "
        "m/s",
        sm.position_error_m.min, sm.position_error_m.mean, sm.position_error_m.max,
        sm.velocity_error_mps.min, sm.velocity_error_mps.mean, sm.velocity_error_mps.max));
    out.summary.push_back(fmt::format(
        "time of flight {:.3f}/{:.3f}/{:.3f} s, performance index "
        "{:.3f}/{:.3f}/{:.3f} m/s",
        sm.time_of_flight_s.min, sm.time_of_flight_s.mean, sm.time_of_flight_s.max,
        sm.performance_index_mps.min, sm.performance_index_mps.mean, sm.performance_index_mps.max));
    out.summary.emplace_back("per-run rows: runs.csv");
    return out;
  }

 private:
  void write_runs(const std::string& path, const sim::MonteCarloResult& mc,
                  const sim::MonteCarloSummary& sm) const {
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
    std::ofstream f(path);
    if (!f) throw Error(fmt::format("cannot write '{}'", path));
    f << kRunColumns << "\n";
    for (const auto& r : mc.runs) {
      const auto& o = r.outcome;
      const auto& e = o.final;
      const bool within = o.completed() && e.position_error_m <= sm.position_tolerance_m &&
                          e.velocity_error_mps <= sm.velocity_tolerance_mps;
      f << fmt::format(
          "{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{},{:.10g},{:.10g},{:.6g},{:.6g},"
          "{:.6g},{:.10g},{:.8g},{:.6g},{:.6g},{:.6g},{},{},{},{}\n",
          r.index, r.initial.range_north_m, r.initial.range_east_m, r.initial.altitude_m,
          r.initial.speed_mps, r.initial.flight_path_deg, r.initial.azimuth_deg,
          sim::to_string(o.status), o.time_of_flight_s, o.performance_index_mps, e.range_m,
          e.north_m, e.east_m, e.altitude_m, e.altitude_rate_mps, e.horizontal_speed_mps,
          e.position_error_m, e.velocity_error_mps, o.redesignated ? 1 : 0, o.guidance_calls,
          o.guidance_failures, within ? 1 : 0);
    }
  }
  LandingSpec s_;
};

}  // namespace

LandingSpec parse_landing_monte_carlo(const ScenarioNode& root) {
  LandingSpec s = read_landing(root);
  const auto m = root.child("monte_carlo");
  // Defaults: the library's MonteCarloOptions{} (s.mc as constructed; Table 5 dispersions).
  sim::MonteCarloOptions& o = s.mc;
  const auto count = [](auto v) { return static_cast<int>(v); };
  o.runs = static_cast<std::size_t>(m.integer_or("runs", count(o.runs), 1, 100000000));
  o.seed = static_cast<std::uint64_t>(m.integer_or("seed", count(o.seed), 0, 2147483647));
  o.threads = static_cast<unsigned>(m.integer_or("threads", count(o.threads), 0, 1024));
  s.plot_runs = static_cast<std::size_t>(m.integer_or("plot_runs", count(s.plot_runs), 0, 10000));
  if (auto d = m.child_opt("dispersions")) {
    sim::Dispersions& w = o.dispersions;
    const Range nn = Range::non_negative();
    w.range_north_m = d->number_or("range_north_m", w.range_north_m, nn);
    w.range_east_m = d->number_or("range_east_m", w.range_east_m, nn);
    w.altitude_m = d->number_or("altitude_m", w.altitude_m, nn);
    w.speed_mps = d->number_or("speed_mps", w.speed_mps, nn);
    w.flight_path_deg = d->number_or("flight_path_deg", w.flight_path_deg, nn);
    w.azimuth_deg = d->number_or("azimuth_deg", w.azimuth_deg, nn);
  }
  s.mc.position_tolerance_m = s.position_tol;
  s.mc.velocity_tolerance_mps = s.velocity_tol;
  s.mc.initial_mass_kg = s.mass_kg;
  s.mc.isp_s = s.isp_s;
  return s;
}

namespace {

std::unique_ptr<ProblemRun> load_landing_monte_carlo(const ScenarioNode& root, const Epoch&) {
  return std::make_unique<LandingMonteCarloRun>(parse_landing_monte_carlo(root));
}

}  // namespace

KindHandler kind_powered_descent() {
  return {"powered_descent",
          "one fuel-optimal powered-descent guidance solution from a state (Rea & Bishop)",
          &load_powered_descent};
}

KindHandler kind_landing_simulation() {
  return {"landing_simulation",
          "closed-loop lunar landing over a rotating Moon, optional divert (Rea & Bishop XII)",
          &load_landing_simulation};
}

KindHandler kind_landing_monte_carlo() {
  return {"landing_monte_carlo",
          "dispersed closed-loop lunar landings on all cores (Rea & Bishop XII, Table 5)",
          &load_landing_monte_carlo};
}

}  // namespace targetkit::io
