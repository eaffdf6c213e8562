// Problem kind `multiburn_optimization`: OPBURN optimal multiple-burn transfer (NASA TN D-7882)
// from a scenario file. Scenario keys: docs/methods-opburn.md, section "Scenario keys".
#include <fmt/format.h>

#include <cmath>
#include <map>
#include <memory>

#include "kinds.hpp"
#include "oem_export.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/io/kind_outputs.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace targetkit::io {

namespace {

using optimal::MultiburnOptions;
using optimal::MultiburnProblem;

// A state as the paper gives it (radius, right ascension, declination, speed, flight-path
// angle, azimuth), or Cartesian position_m / velocity_mps; at or above the central body's
// surface (radius body_radius_m).
Vec6 read_state(const ScenarioNode& n, double body_radius_m) {
  const std::string below = fmt::format(
      "must be at least the central body's radius {:.0f} m (the state lies below the surface)",
      body_radius_m);
  if (n.has("position_m")) {
    Vec6 x;
    x << n.vec3("position_m"), n.vec3("velocity_mps");
    if (!(x.head<3>().norm() >= body_radius_m)) {
      n.fail("position_m",
             fmt::format("{}, got |position_m| = {:.0f} m", below, x.head<3>().norm()));
    }
    return x;
  }
  using constants::kDegToRad;
  SphericalState s;
  s.radius_m = n.number("radius_m", Range::positive());
  if (s.radius_m < body_radius_m) {
    n.fail("radius_m", fmt::format("{}, got {:.0f}", below, s.radius_m));
  }
  s.right_ascension_rad =
      n.number_or("right_ascension_deg", 0.0, Range::closed(-360.0, 360.0)) * kDegToRad;
  s.declination_rad = n.number_or("declination_deg", 0.0, Range::closed(-90.0, 90.0)) * kDegToRad;
  s.speed_mps = n.number("speed_mps", Range::positive());
  s.flight_path_angle_rad =
      n.number_or("flight_path_angle_deg", 0.0, Range::closed(-90.0, 90.0)) * kDegToRad;
  s.azimuth_rad = n.number_or("azimuth_deg", 90.0, Range::closed(-360.0, 360.0)) * kDegToRad;
  return spherical_to_cartesian(s);
}

}  // namespace

RunOutput multiburn_output(const optimal::MultiburnProblem& p, const optimal::MultiburnResult& r,
                           const Epoch& epoch) {
  RunOutput out;
  out.result = r.solve;
  for (auto& m : out.result.maneuvers) m.start_epoch = epoch + m.start_s;
  auto& b = out.block;
  b["switch_times_s"] = r.switch_times_s;
  b["costate"] = std::vector<double>(r.costate.data(), r.costate.data() + 6);
  b["costate_units"] = "P dimensionless, Pdot per sqrt(R_body^3/mu); |lambda(t0)| = 1";
  b["total_dv_mps"] = r.total_dv_mps;
  nlohmann::json burns = nlohmann::json::array();
  for (const auto& x : r.burns) {
    burns.push_back({{"ignition_s", x.ignition_s},
                     {"cutoff_s", x.cutoff_s},
                     {"duration_s", x.duration_s},
                     {"dv_mps", x.dv_mps},
                     {"propellant_kg", x.propellant_kg},
                     {"inclination_change_deg", x.inclination_change_deg}});
  }
  b["burns"] = burns;
  nlohmann::json orbits = nlohmann::json::array();
  for (const auto& o : r.intermediate_orbits) {
    orbits.push_back({{"perigee_altitude_km", o.perigee_altitude_km},
                      {"apogee_altitude_km", o.apogee_altitude_km},
                      {"inclination_deg", o.inclination_deg}});
  }
  b["intermediate_orbits"] = orbits;
  nlohmann::json stages = nlohmann::json::array();
  for (const auto& s : r.stages) {
    stages.push_back({{"stage", optimal::to_string(s.stage)},
                      {"status", std::string(to_string(s.solve.status))},
                      {"iterations", s.solve.iterations},
                      {"message", s.solve.message},
                      {"switch_times_s", s.switch_times_s},
                      {"costate", std::vector<double>(s.costate.data(), s.costate.data() + 6)},
                      {"total_dv_mps", s.total_dv_mps},
                      {"max_boundary_error", s.max_boundary_error}});
  }
  b["stages"] = stages;
  nlohmann::json prim = nlohmann::json::array();
  for (const auto& s : r.samples) {
    prim.push_back({{"t_s", s.t_s},
                    {"primer_magnitude", s.primer_magnitude},
                    {"switching_function", s.switching_function},
                    {"hamiltonian", s.hamiltonian},
                    {"thrusting", s.thrusting}});
  }
  b["primer_samples"] = prim;
  if (std::isfinite(r.min_radius_m)) {  // not computed when the trajectory was not
    b["minimum_radius_m"] = r.min_radius_m;
    b["minimum_altitude_km"] = (r.min_radius_m - p.body_radius_m) / 1000.0;
    b["minimum_radius_arc"] = r.min_radius_arc;
  }
  nlohmann::json negative = nlohmann::json::array();
  for (const auto& c : r.negative_coasts) {
    negative.push_back({{"arc", c.name}, {"duration_s", c.duration_s}});  // and in message
  }
  b["negative_coasts"] = negative;
  if (!r.continuation.empty()) {
    nlohmann::json cont = nlohmann::json::array();
    for (const auto& c : r.continuation) {
      cont.push_back({{"thrust_N", c.thrust_N},
                      {"thrust_to_weight", c.thrust_to_weight},
                      {"status", std::string(to_string(c.status))},
                      {"iterations", c.iterations},
                      {"total_dv_mps", c.total_dv_mps}});
    }
    b["thrust_continuation"] = cont;
    int ok = 0;
    for (const auto& c : r.continuation) ok += c.status == SolveStatus::Converged;
    out.summary.push_back(
        fmt::format("thrust continuation: {} solves ({} converged), T/W {:.4f} to {:.4f}",
                    r.continuation.size(), ok, r.continuation.front().thrust_to_weight,
                    r.continuation.back().thrust_to_weight));
  }
  for (const auto& s : r.stages) {
    out.summary.push_back(fmt::format(
        "{:<16} {:<13} {:>3} iterations, sum dV {:.2f} m/s", optimal::to_string(s.stage),
        std::string(to_string(s.solve.status)), s.solve.iterations, s.total_dv_mps));
  }
  for (const auto& o : r.intermediate_orbits) {
    out.summary.push_back(fmt::format("intermediate orbit: perigee {:.1f} km, apogee {:.1f} km",
                                      o.perigee_altitude_km, o.apogee_altitude_km));
  }
  if (std::isfinite(r.min_radius_m)) {
    out.summary.push_back(fmt::format("lowest point {:.1f} km altitude ({})",
                                      (r.min_radius_m - p.body_radius_m) / 1000.0,
                                      r.min_radius_arc));
  }
  // The transfer is posed about one body by its GM: the Earth's (to 1e-4) makes it Earth-centred.
  if (std::abs(p.mu / constants::kGmEarth - 1.0) < 1e-4) {
    attach_ephemeris(out, [&] {
      return inertial_history(
          table_samples(out.result.trajectory, epoch), out.result.maneuvers, Body::Earth, "ICRF",
          {"targetkit multiburn_optimization (OPBURN): inverse-square gravity about the Earth; "
           "the "
           "axes are the inertial axes the scenario's states are given in, taken as ICRF"});
    });
  } else {
    out.no_ephemeris_reason = fmt::format(
        "the central body (GM {} m^3/s^2) is not the Earth, so the OEM has no CENTER_NAME", p.mu);
  }
  return out;
}

namespace {

class MultiburnRun final : public ProblemRun {
 public:
  explicit MultiburnRun(MultiburnSpec spec) : s_(std::move(spec)) {}

  RunOutput solve(const RunContext& ctx) override {
    optimal::MultiburnOptions opts = s_.options;
    if (ctx.progress) opts.progress = ctx.progress;
    return multiburn_output(s_.problem, optimal::solve_multiburn(s_.problem, opts), s_.epoch);
  }

 private:
  MultiburnSpec s_;
};

std::unique_ptr<ProblemRun> load_multiburn(const ScenarioNode& root, const Epoch& epoch) {
  return std::make_unique<MultiburnRun>(parse_multiburn(root, epoch));
}

}  // namespace

MultiburnSpec parse_multiburn(const ScenarioNode& root, const Epoch& epoch) {
  MultiburnProblem p;
  MultiburnOptions o;
  p.name = root.string_or("name", "multiburn");
  if (auto body = root.child_opt("central_body")) {
    // Physical bounds: nothing more massive or larger than the Sun (GM 1.327e20 m^3/s^2,
    // radius 6.957e8 m, IAU 2015 nominal values) is a central body here.
    p.mu = body->number_or("gm_m3ps2", p.mu, Range{0.0, 2e20, true, false});
    p.body_radius_m = body->number_or("radius_m", p.body_radius_m, Range{0.0, 1e9, true, false});
  }
  p.initial_state = read_state(root.child("initial_state"), p.body_radius_m);
  p.final_state = read_state(root.child("final_state"), p.body_radius_m);
  const auto veh = root.child("vehicle");
  p.thrust_N = veh.number("thrust_N", Range::positive());
  p.isp_s = veh.number("isp_s", Range::positive());
  p.mass_kg = veh.number("mass_kg", Range::positive());
  // The burns: one list, or named lists under burn_plans with burn_plan choosing one (so
  // `--set burn_plan=three_burn` switches the structure). Every plan is checked.
  auto read_burns = [](const ScenarioNode& owner, const std::string& key) {
    const auto list = owner.children(key);
    if (list.empty() || list.size() > 12) {
      owner.fail(key, fmt::format("expected 1 to 12 burns, got {}", list.size()));
    }
    std::vector<optimal::BurnEstimate> out;
    double prev = -1e300;
    for (const auto& bn : list) {
      optimal::BurnEstimate b;
      b.ignition_s = bn.number("ignition_estimate_s", Range{prev, 1e9, false, false});
      b.cutoff_s = bn.number("cutoff_estimate_s", Range{b.ignition_s, 1e9, true, false});
      prev = b.cutoff_s;
      const std::string dir =
          bn.string_or("direction", "posigrade",
                       {"posigrade", "retrograde", "orbit_normal", "anti_normal", "vector"});
      b.direction = optimal::burn_direction_from_string(dir);
      if (b.direction == optimal::BurnDirection::Vector) {
        b.vector = bn.vec3("vector");
        if (!(b.vector.norm() > 0.0)) bn.fail("vector", "must be nonzero");
      } else {
        bn.accept({"vector"});
      }
      out.push_back(b);
    }
    return out;
  };
  if (root.has("burn_plans")) {
    if (root.has("burns")) root.fail("burns", "give either burns or burn_plans, not both");
    const auto plans = root.child("burn_plans");
    const auto names = plans.keys();
    if (names.empty()) root.fail("burn_plans", "must name at least one plan");
    std::map<std::string, std::vector<optimal::BurnEstimate>> all;
    for (const auto& name : names) all[name] = read_burns(plans, name);
    p.burns = all.at(root.string("burn_plan", names));
  } else {
    p.burns = read_burns(root, "burns");
    root.accept({"burn_plan"});
    if (root.has("burn_plan")) root.fail("burn_plan", "is used only together with burn_plans");
  }
  const int n = static_cast<int>(p.burns.size());
  if (root.has("final_time_estimate_s")) {
    p.final_time_estimate_s = root.number("final_time_estimate_s", Range::any());
  }
  if (auto c = root.child_opt("constraints")) {
    if (c->boolean_or("initial_coast_nonnegative", false)) p.nonnegative_arcs.push_back(0);
    if (c->boolean_or("final_coast_nonnegative", false)) p.nonnegative_arcs.push_back(2 * n);
    o.constrain_burns_and_interior_coasts =
        c->boolean_or("burns_and_interior_coasts_nonnegative", true);
  }
  if (root.has("stages")) {
    p.stages.clear();
    for (const auto& s : root.strings("stages", {"costate_estimate", "omega", "inverse_square"})) {
      p.stages.push_back(optimal::stage_from_string(s));
    }
    if (p.stages.empty()) root.fail("stages", "must list at least one stage");
  }
  if (root.has("initial_costate")) {
    const auto v = root.numbers("initial_costate", Range::any(), 6, 6);
    Vec6 l;
    for (int i = 0; i < 6; ++i) l[i] = v[i];
    if (!(l.norm() > 0.0)) root.fail("initial_costate", "must be nonzero");
    p.initial_costate = l;
    if (root.has("initial_switch_times_s")) {
      p.initial_switch_times_s =
          root.numbers("initial_switch_times_s", Range::any(), 2 * n + 1, 2 * n + 1);
    }
  } else if (root.has("initial_switch_times_s")) {
    root.fail("initial_switch_times_s", "is used only together with initial_costate");
  }
  if (auto tc = root.child_opt("thrust_continuation")) {
    optimal::ThrustContinuation c;
    c.start_thrust_N = tc->number("start_thrust_N", Range::positive());
    c.step_ratio = tc->number_or("step_ratio", c.step_ratio, Range{0.0, 1.0, true, true});
    c.min_step_ratio =
        tc->number_or("min_step_ratio", c.min_step_ratio, Range{c.step_ratio, 1.0, true, true});
    c.max_steps = tc->integer_or("max_steps", c.max_steps, 1, 10000);
    c.stage = optimal::stage_from_string(
        tc->string_or("stage", "inverse_square", {"omega", "inverse_square"}));
    p.thrust_continuation = c;
  }
  if (auto opt = root.child_opt("options")) {
    o.max_iterations = opt->integer_or("max_iterations", o.max_iterations, 1, 100000);
    o.tolerance = opt->number_or("tolerance", o.tolerance, Range{1e-15, 1e-2, false, false});
    o.omega_segments = opt->integer_or("omega_segments", o.omega_segments, 1, 100);
    o.omega_fallback_segments =
        opt->integer_or("omega_fallback_segments", o.omega_fallback_segments, 0, 100);
    o.samples_per_arc = opt->integer_or("samples_per_arc", o.samples_per_arc, 2, 10000);
    if (o.samples_per_arc % 2) opt->fail("samples_per_arc", "must be even");
    o.integration_tolerance = opt->number_or("integration_tolerance", o.integration_tolerance,
                                             Range{1e-15, 1e-6, false, false});
    o.penalty_k = opt->integer_or("penalty_k", o.penalty_k, 1, 100001);
    if (o.penalty_k % 2 == 0) opt->fail("penalty_k", "must be odd (eq A1)");
    o.direction_tolerance_rad = opt->number_or("direction_tolerance_rad", o.direction_tolerance_rad,
                                               Range{0.0, constants::kPi, true, false});
    o.geodesic_acceleration = opt->boolean_or("geodesic_acceleration", o.geodesic_acceleration);
  }
  // The solver's own check that needs more than one key, made here so that check rejects what
  // run would, naming the key.
  if (const double used = optimal::estimated_propellant_kg(p); used >= p.mass_kg) {
    veh.fail("mass_kg",
             fmt::format("must exceed the {:.1f} kg of propellant the burn estimates use (their "
                         "durations at thrust_N {:.6g}{} and isp_s {:.6g}), got {:.6g}",
                         used,
                         p.thrust_continuation ? p.thrust_continuation->start_thrust_N : p.thrust_N,
                         p.thrust_continuation ? " (thrust_continuation.start_thrust_N)" : "",
                         p.isp_s, p.mass_kg));
  }
  return {std::move(p), o, epoch};
}

KindHandler kind_multiburn_optimization() {
  return {
      "multiburn_optimization",
      "OPBURN optimal multiple-burn transfer (primer vector; omega and inverse-square programs)",
      &load_multiburn};
}

}  // namespace targetkit::io
