// Problem kind `two_level_targeter`: the impulsive two-level targeter on the three-burn
// trans-Earth injection from lunar orbit (Scarritt, Marchand & Weeks sec. IV.A). Scenario keys:
// docs/methods-targeting.md, "Scenario keys".
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>

#include "ephemeris_choice.hpp"
#include "kinds.hpp"
#include "oem_export.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/result.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/io/oem.hpp"
#include "targetkit/io/patch_point_file.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/targeting/cases.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/custom_problem.hpp"
#include "targetkit/targeting/dro_mission.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"
#include "targetkit/targeting/optimization/dro_optimization.hpp"
#include "targetkit/targeting/optimization/tei_case.hpp"
#include "targetkit/targeting/tei.hpp"

namespace targetkit::io {

namespace {

using namespace targetkit::targeting;
constexpr double kDeg = constants::kDegToRad;

// Patch points as rows of the patch-point file (io/patch_point_file.hpp): time from `t0`,
// positions and velocities divided by the file's units (km and km/s; 1 for nondimensional).
// Burns with their engine's name, controls and axes (the CR3BP names its rotating axes
// `model`); the engines themselves are the scenario's.
std::vector<PatchPointRow> patch_point_rows(const std::vector<PatchPoint>& pts, double t0,
                                            double length_unit, double velocity_unit,
                                            bool cr3bp = false) {
  std::vector<PatchPointRow> rows;
  for (const auto& p : pts) {
    PatchPointRow r;
    r.name = p.name;
    r.t = p.t - t0;
    r.position = p.r / length_unit;
    r.velocity = p.v_minus / velocity_unit;
    r.maneuver = p.maneuver;
    if (p.maneuver) r.velocity_out = Vec3(p.v_plus / velocity_unit);
    if (p.burn) {
      const Burn& b = *p.burn;
      BurnRow br;
      br.engine = b.engine;
      br.whole_arc = b.whole_arc;
      if (!b.whole_arc) br.duration = b.duration;
      if (b.controls == BurnControls::ThrottleAngles) {
        br.angles = b.angles;
      } else {
        br.direction = b.direction;
      }
      br.axes = b.axes.axes == dynamics::ThrustAxes::Vnb        ? "vnb"
                : b.axes.axes == dynamics::ThrustAxes::Inertial ? "inertial"
                : cr3bp                                         ? "model"
                                                                : "inertial";
      br.velocity_design = b.velocity_design;
      r.burn = std::move(br);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

class TargeterRun final : public ProblemRun {
 public:
  TargeterRun(TeiMission mission, int samples, std::shared_ptr<const Ephemeris> ephemeris)
      : mission_(std::move(mission)), samples_(samples), ephemeris_(std::move(ephemeris)) {}

  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    const TeiCase c = solve_tei_case(mission_, ephemeris_, samples_, ctx.progress);
    const TeiProblem& pb = c.problem;
    const std::vector<TeiStage>& stages = c.stages;
    const TeiStage& last = stages.back();
    if (!ctx.output_dir.empty()) {
      // The generator's guess and the answer's states, in the file form `case: custom` reads.
      const double t0 = mission_.epoch.tdb_seconds();
      const std::string frame = fmt::format("{}-centred ICRF", to_string(mission_.central));
      const std::string epoch = format_epoch(mission_.epoch, TimeScale::TDB);
      write_patch_point_csv(
          ctx.output_dir + "/guess_points.csv", patch_point_rows(pb.guess.points, t0, 1e3, 1e3),
          false,
          {fmt::format("Initial guess of the TEI generator (patched conics), {} axes, t_s from "
                       "{} (the scenario's epoch)",
                       frame, epoch),
           "Patch-point file of docs/methods-targeting.md: `patch_points: {file: ...}` reads it"});
      write_patch_point_csv(
          ctx.output_dir + "/patch_points.csv", patch_point_rows(last.flown_points(), t0, 1e3, 1e3),
          false,
          {fmt::format("Patch points of the {} stage's answer ({}), {} axes, t_s from {}",
                       last.name, to_string(last.solved.result.status), frame, epoch),
           "Burns are on the scenario's engines (by name); the engines themselves are not in this "
           "file"});
    }
    out.result = c.report;
    auto& b = out.block;
    b["model"] = pb.propagator->description();
    b["propagation_center"] = std::string(to_string(mission_.central));
    b["patch_points"] = last.guess.size();
    b["iterations"] = out.result.iterations;
    b["stage"] = last.name;
    b["delta_v_sum_mps"] = out.result.total_dv_mps();
    b["delta_v_sum_limit_mps"] = last.delta_v_sum_limit_mps;  // of the last stage; 0: none
    double propellant = 0.0;
    for (const auto& m : out.result.maneuvers) propellant += m.propellant_kg;
    b["propellant_kg"] = propellant;
    if (mission_.propellant_budget_kg > 0.0) {
      b["propellant_budget_kg"] = mission_.propellant_budget_kg;
      b["propellant_margin_kg"] = mission_.propellant_budget_kg - propellant;
    }
    nlohmann::json stage_list = nlohmann::json::array();
    for (const auto& st : stages) {
      const auto& r = st.solved.result;
      nlohmann::json j = {
          {"name", st.name},
          {"status", std::string(to_string(r.status))},
          {"message", r.message},
          {"iterations", r.iterations},
          {"patch_points", st.guess.size()},
          {"removed_patch_points", st.removed_points},
          {"delta_v_sum_mps", DeltaVSumLimit::delta_v_sum(st.solved.points)},
          {"propellant_kg",
           st.solved.points.empty() ? 0.0 : PropellantBudget::used(st.solved.points)}};
      if (st.propellant_budget_kg > 0.0) j["propellant_budget_kg"] = st.propellant_budget_kg;
      if (st.name.rfind("continuation-", 0) == 0)
        j["continuation_fraction"] = st.continuation_fraction;
      if (!st.retried.empty()) j["retried_steps"] = st.retried;
      if (st.reflight) {
        const auto& f = *st.reflight;
        j["reflight"] = {{"altitude_error_m", f.altitude_error_m},
                         {"longitude_error_deg", f.longitude_error_deg},
                         {"azimuth_error_deg", f.azimuth_error_deg},
                         {"flight_path_angle_error_deg", f.flight_path_angle_error_deg},
                         {"final_mass_kg", f.final_mass_kg}};
      }
      stage_list.push_back(j);
    }
    b["stages"] = stage_list;
    if (c.optimization) render_optimization(c, out);
    nlohmann::json burns = nlohmann::json::array();
    auto vec = [](const Vec3& v) { return nlohmann::json{v[0], v[1], v[2]}; };
    for (const auto& m : out.result.maneuvers) {
      nlohmann::json j = {{"name", m.name},
                          {"ignition_tdb", format_epoch(m.start_epoch, TimeScale::TDB, 3)},
                          {"ignition_utc", format_epoch(m.start_epoch, TimeScale::UTC, 3)},
                          {"ignition_tdb_s", m.start_epoch.tdb_seconds()},
                          {"duration_s", m.duration_s},
                          {"delta_v_mps", m.dv_mps},
                          {"delta_v_icrf_mps", vec(m.dv_vector)},
                          {"delta_v_vnb_moon_mps", vec(*m.dv_vector_vnb)},
                          {"propellant_kg", m.propellant_kg}};
      if (!m.engine.empty()) {
        j["engine"] = m.engine;
        j["thrust_direction_icrf"] = vec(*m.direction);
        j["thrust_direction_vnb_moon"] = vec(*m.direction_vnb);
      }
      burns.push_back(j);
    }
    b["maneuvers"] = burns;
    const EntryState& e = c.entry;
    b["entry_interface"] = {
        {"epoch_tdb",
         format_epoch(Epoch::from_tdb_seconds(c.entry_epoch_tdb_s), TimeScale::TDB, 3)},
        {"epoch_utc",
         format_epoch(Epoch::from_tdb_seconds(c.entry_epoch_tdb_s), TimeScale::UTC, 3)},
        {"altitude_km", e.altitude_m / 1000.0},
        {"longitude_deg", e.longitude_rad / kDeg},
        {"latitude_deg", e.latitude_rad / kDeg},
        {"azimuth_deg", e.azimuth_rad / kDeg},
        {"flight_path_angle_deg", e.flight_path_angle_rad / kDeg},
        {"speed_mps", e.speed_mps},
        {"velocity",
         mission_.entry.velocity == EntryVelocity::Inertial ? "inertial" : "earth_relative"}};
    b["initial_guess"] = {{"tei1_delay_s", pb.guess.tei1_delay_s},
                          {"return_tof_days", pb.guess.return_tof_s / 86400.0},
                          {"v_infinity_mps", pb.guess.v_infinity.norm()},
                          {"conic_delta_v_mps",
                           {pb.guess.conic_delta_v_mps[0], pb.guess.conic_delta_v_mps[1],
                            pb.guess.conic_delta_v_mps[2]}},
                          {"entry_latitude_deg", pb.guess.entry_latitude_rad / kDeg}};
    // Status, message and maneuvers are printed by the CLI from the result; the summary adds
    // what only this kind knows.
    if (mission_.propellant_budget_kg > 0.0) {
      out.summary.push_back(fmt::format("propellant {:.3f} kg of {:.3f} kg (margin {:.3f} kg)",
                                        propellant, mission_.propellant_budget_kg,
                                        mission_.propellant_budget_kg - propellant));
    }
    if (last.reflight) {
      const auto& f = *last.reflight;
      out.summary.push_back(fmt::format(
          "re-flight on the uncached ephemeris: altitude {:+.3f} m, longitude {:+.2e} deg, "
          "azimuth {:+.2e} deg, fpa {:+.2e} deg",
          f.altitude_error_m, f.longitude_error_deg, f.azimuth_error_deg,
          f.flight_path_angle_error_deg));
    }
    if (last.delta_v_sum_limit_mps > 0.0) {
      out.summary.push_back(fmt::format("ΔV-sum limit {:.1f} m/s (margin {:.1f} m/s)",
                                        last.delta_v_sum_limit_mps,
                                        last.delta_v_sum_limit_mps - out.result.total_dv_mps()));
    } else {
      out.summary.push_back(fmt::format(
          "no ΔV-sum limit on the {} stage (the propellant budget is the limit)", last.name));
    }
    // The entry values are the entry constraints' rows, printed by the CLI.
    attach_ephemeris(out, [&] {
      return inertial_history(
          table_samples(out.result.trajectory, mission_.epoch), out.result.maneuvers, Body::Earth,
          "ICRF",
          {"targetkit two_level_targeter (trans_earth_injection): Earth-centred states of "
           "the Sun-Earth-Moon ephemeris model"});
    });
    return out;
  }

  // The `impulsive_seed` entry of the optimization block and its console line.
  static void render_seed(const TeiImpulsiveSeed& seed, const TrajectoryOptimizationResult& o,
                          const SolveResult& after, nlohmann::json& j, RunOutput& out) {
    const auto& so = seed.optimization;
    nlohmann::json s = {{"used", seed.used},
                        {"status", std::string(to_string(so.status))},
                        {"message", so.message},
                        {"ipopt_status", so.ipopt_status},
                        {"iterations", so.iterations},
                        {"level1_evaluations", so.evaluations},
                        {"objective", so.objective_name},
                        {"start", so.objective_start},
                        {"optimal", so.objective},
                        {"dual_infeasibility", so.dual_infeasibility},
                        {"constraint_violation_of_tolerance", so.constraint_violation}};
    nlohmann::json imps = nlohmann::json::array();
    for (const auto& [name, dv] : seed.impulses)
      imps.push_back({{"name", name}, {"delta_v_mps", dv}});
    s["impulses"] = imps;
    if (!seed.message.empty()) s["not_used_because"] = seed.message;
    if (!seed.stages.empty()) {
      const TeiStage& st = seed.stages.back();
      s["seeded_stage"] = {{"name", st.name},
                           {"status", std::string(to_string(st.solved.result.status))},
                           {"iterations", st.solved.result.iterations},
                           {"delta_v_sum_mps", DeltaVSumLimit::delta_v_sum(st.solved.points)}};
    }
    const bool both = seed.used && so.status == SolveStatus::Converged &&
                      o.status == SolveStatus::Converged && so.objective_name == "delta_v_sum_mps";
    if (both) s["gravity_loss_mps"] = after.total_dv_mps() - so.objective;
    j["impulsive_seed"] = s;
    if (seed.used) {
      const TeiStage& st = seed.stages.back();
      out.summary.push_back(
          fmt::format("started from the impulsive optimum {:.4f} m/s (Ipopt {}, {}), the {} "
                      "stage re-targeted from it to {:.4f} m/s in {}{}",
                      so.objective, so.ipopt_status, count_text(so.iterations, "iteration"),
                      st.name, DeltaVSumLimit::delta_v_sum(st.solved.points),
                      count_text(st.solved.result.iterations, "iteration"),
                      both ? fmt::format("; gravity loss over the impulsive optimum {:.2f} m/s",
                                         after.total_dv_mps() - so.objective)
                           : ""));
    } else {
      out.summary.push_back(
          fmt::format("not started from the impulsive optimum: {}", seed.message));
    }
  }

  // result.json block `optimization` and the console lines of an optimized chain.
  void render_optimization(const TeiCase& c, RunOutput& out) const {
    const TeiOptimization& opt = *c.optimization;
    const auto& o = opt.optimization;
    const SolveResult& before = *c.feasible_report;
    const SolveResult& after = *c.optimal_report;
    const double t0 = mission_.epoch.tdb_seconds();
    nlohmann::json j = {{"status", std::string(to_string(o.status))},
                        {"message", o.message},
                        {"ipopt_status", o.ipopt_status},
                        {"iterations", o.iterations},
                        {"level1_evaluations", o.evaluations},
                        {"failed_level1_evaluations", o.failed_evaluations},
                        {"objective", o.objective_name},
                        {"from_stage", opt.feasible_stage},
                        {"feasible", o.objective_start},
                        {"optimal", o.objective},
                        {"improvement", o.objective_start - o.objective},
                        {"feasible_delta_v_sum_mps", before.total_dv_mps()},
                        {"optimal_delta_v_sum_mps", after.total_dv_mps()},
                        {"dual_infeasibility", o.dual_infeasibility},
                        {"multipliers", o.least_squares_multipliers ? "least_squares" : "ipopt"},
                        {"ipopt_dual_infeasibility", o.ipopt_dual_infeasibility},
                        {"complementarity", o.complementarity},
                        {"constraint_violation_of_tolerance", o.constraint_violation},
                        {"variables", o.variables},
                        {"constraint_rows", o.constraint_rows},
                        {"jacobian_nonzeros", o.jacobian_nonzeros},
                        {"reflight_within_entry_limits", opt.reflight_ok},
                        {"min_lunar_altitude_km", mission_.optimization->min_lunar_altitude / 1e3},
                        {"reflight_above_lunar_altitude_limit", opt.altitude_ok}};
    nlohmann::json solves = nlohmann::json::array();
    for (const auto& s : o.stages) {
      solves.push_back({{"smoothing_mps", s.smoothing},
                        {"ipopt_status", s.ipopt_status},
                        {"iterations", s.iterations},
                        {"objective", s.objective},
                        {"dual_infeasibility", s.dual_infeasibility},
                        {"constraint_violation_of_tolerance", s.constraint_violation}});
    }
    j["solves"] = solves;
    if (c.seed) render_seed(*c.seed, o, after, j, out);
    if (opt.retarget.attempted) {
      const auto& rt = opt.retarget;
      j["retarget"] = {{"status", std::string(to_string(rt.status))},
                       {"message", rt.message},
                       {"iterations", rt.iterations},
                       {"from_point", rt.from_point},
                       {"cut_position_gap_m", rt.cut_position_gap_m},
                       {"cut_velocity_gap_mps", rt.cut_velocity_gap_mps},
                       {"objective_optimum", rt.objective_optimum},
                       {"objective", rt.objective},
                       {"objective_change", rt.objective - rt.objective_optimum},
                       {"max_position_change_m", rt.max_position_change_m},
                       {"max_epoch_change_s", rt.max_epoch_change_s}};
    }
    if (opt.stage.reflight) {
      j["reflight_min_lunar_altitude_km"] = opt.stage.reflight->min_moon_altitude_m / 1e3;
      j["reflight_min_lunar_altitude_at_s"] = opt.stage.reflight->min_moon_altitude_t - t0;
    }
    nlohmann::json man = nlohmann::json::array();
    for (std::size_t k = 0; k < after.maneuvers.size(); ++k) {
      const auto& a = after.maneuvers[k];
      nlohmann::json m = {{"name", a.name},
                          {"optimal_delta_v_mps", a.dv_mps},
                          {"optimal_ignition_s", a.start_s},
                          {"optimal_duration_s", a.duration_s},
                          {"optimal_propellant_kg", a.propellant_kg}};
      if (k < before.maneuvers.size()) {
        const auto& f = before.maneuvers[k];
        m["feasible_delta_v_mps"] = f.dv_mps;
        m["feasible_ignition_s"] = f.start_s;
        m["feasible_duration_s"] = f.duration_s;
        m["feasible_propellant_kg"] = f.propellant_kg;
      }
      man.push_back(m);
    }
    j["maneuvers"] = man;
    out.summary.push_back(fmt::format("optimization ({} stage): Ipopt {} after {}",
                                      opt.feasible_stage, o.ipopt_status,
                                      count_text(o.iterations, "iteration")));
    out.summary.push_back(
        fmt::format("ΔV sum feasible {:.4f} km/s -> {} {:.4f} km/s ({:+.1f} m/s)",
                    before.total_dv_mps() / 1000.0,
                    o.status == SolveStatus::Converged ? "optimal" : "last iterate (not converged)",
                    after.total_dv_mps() / 1000.0, after.total_dv_mps() - before.total_dv_mps()));
    for (const auto& m : man) {
      out.summary.push_back(fmt::format("  {:<8} feasible {:.4f} km/s  optimal {:.4f} km/s",
                                        m["name"].get<std::string>(),
                                        m.value("feasible_delta_v_mps", 0.0) / 1000.0,
                                        m["optimal_delta_v_mps"].get<double>() / 1000.0));
    }
    out.summary.push_back(
        fmt::format("KKT at the answer: dual infeasibility {:.2e}, complementarity {:.2e}, "
                    "constraint violation {:.2e} of the tolerances",
                    o.dual_infeasibility, o.complementarity, o.constraint_violation));
    if (opt.retarget.attempted) {
      const auto& rt = opt.retarget;
      out.summary.push_back(
          rt.status == SolveStatus::Converged
              ? fmt::format("re-targeted from {} on the uncached ephemeris (flown state off by "
                            "{:.3f} m, {:.2e} m/s) in {}: {} {:.4f} -> {:.4f}, points "
                            "moved up to {:.3f} m and {:.3f} s",
                            rt.from_point, rt.cut_position_gap_m, rt.cut_velocity_gap_mps,
                            count_text(rt.iterations, "iteration"), o.objective_name,
                            rt.objective_optimum, rt.objective, rt.max_position_change_m,
                            rt.max_epoch_change_s)
              : fmt::format("re-targeting from {} on the uncached ephemeris: {} ({}); the "
                            "optimum itself is re-flown",
                            rt.from_point, to_string(rt.status), rt.message));
    }
    if (opt.primer) {
      const auto& pr = *opt.primer;
      nlohmann::json p;
      p["max_norm_between_impulses"] = pr.max_norm_between;
      p["max_norm_extrapolated"] = pr.max_norm_extrapolated;
      std::string where;
      if (pr.max_segment >= 0) {
        const auto& sg = pr.segments[static_cast<std::size_t>(pr.max_segment)];
        where = fmt::format("between {} and {}, {:.1f} h after the epoch", sg.from, sg.to,
                            (sg.t_max - t0) / 3600.0);
        p["max_at_s"] = sg.t_max - t0;
        p["max_between"] = {sg.from, sg.to};
        p["max_direction_icrf"] = {sg.p_max[0] / sg.max_norm, sg.p_max[1] / sg.max_norm,
                                   sg.p_max[2] / sg.max_norm};
      }
      nlohmann::json segs = nlohmann::json::array();
      for (const auto& sg : pr.segments) {
        segs.push_back({{"from", sg.from},
                        {"to", sg.to},
                        {"max_norm", sg.max_norm},
                        {"max_at_s", sg.t_max - t0}});
      }
      p["segments"] = segs;
      auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
      nlohmann::json imps = nlohmann::json::array();
      for (const auto& im : pr.impulses) {
        imps.push_back({{"name", im.name},
                        {"t_s", im.t - t0},
                        {"delta_v_mps", im.delta_v},
                        {"norm_rate_before_per_s", num(im.slope_before)},
                        {"norm_rate_after_per_s", num(im.slope_after)},
                        {"rate_jump_per_s", im.rate_jump},
                        {"cost_rate_mps_per_s", num(im.cost_rate)}});
      }
      p["impulses"] = imps;
      std::vector<double> ts, ns;
      std::vector<int> ex;
      for (const auto& sm : pr.samples) {
        ts.push_back(sm.t - t0);
        ns.push_back(sm.norm);
        ex.push_back(sm.extrapolated ? 1 : 0);
      }
      p["samples"] = {{"t_s", ts}, {"norm", ns}, {"extrapolated", ex}};
      std::string verdict;
      // An added impulse of size δv where |p| = 1 + δ gains δ·δv to first order: an excess
      // up to 1e-3 is reported as within the optimization's precision, not as a failure.
      if (pr.max_norm_between > 1.0 + 1e-3) {
        verdict = fmt::format(
            "primer norm {:.6f} > 1 {}: Lawden's condition fails; an added impulse there along "
            "the primer would lower the cost",
            pr.max_norm_between, where);
      } else if (pr.max_norm_between > 1.0 + 1e-6) {
        verdict = fmt::format(
            "primer norm {:.6f} {}: Lawden's condition holds to 1e-3 (an added impulse there "
            "would gain at most {:.1e} m/s per m/s of its size, to first order)",
            pr.max_norm_between, where, pr.max_norm_between - 1.0);
      } else {
        verdict = fmt::format("primer norm <= 1 between impulses (max {:.6f} {})",
                              pr.max_norm_between, where);
      }
      p["verdict"] = verdict;
      j["primer"] = p;
      out.summary.push_back(verdict);
      if (pr.max_norm_extrapolated > 1.0 + 1e-6) {
        out.summary.push_back(fmt::format(
            "primer norm {:.4f} > 1 on the coasts before the first or after the last impulse",
            pr.max_norm_extrapolated));
      }
    }
    out.block["optimization"] = j;
  }

 private:
  TeiMission mission_;
  int samples_;
  std::shared_ptr<const Ephemeris> ephemeris_;
};

Vec3 vec_km(const ScenarioNode& n, std::string_view key) { return n.vec3(key) * 1000.0; }

// The `system` (a paper's l*, t*, mu) and `vehicle` blocks of the CR3BP cases (l1_l2_low_thrust,
// dro_mission), into options with system, mass_kg, isp_s, thrust_n and g0_mps2.
template <class Options>
void read_cr3bp_case_vehicle(const ScenarioNode& root, Options& o) {
  if (auto sys = root.child_opt("system")) {
    o.system.length_m =
        1000.0 * sys->number_or("length_km", o.system.length_m / 1000.0, Range::positive());
    o.system.time_s =
        86400.0 * sys->number_or("time_days", o.system.time_s / 86400.0, Range::positive());
    o.system.mu = sys->number_or("mu", o.system.mu, Range{0.0, 0.5, true, false});
  }
  if (auto v = root.child_opt("vehicle")) {
    o.mass_kg = v->number_or("mass_kg", o.mass_kg, Range::positive());
    o.isp_s = v->number_or("isp_s", o.isp_s, Range::positive());
    o.thrust_n = v->number_or("thrust_N", o.thrust_n, Range::positive());
    o.g0_mps2 = v->number_or("g0_mps2", o.g0_mps2, Range::closed(9.0, 10.0));
  }
}

// The `solver` block of the CR3BP cases: global iterations and the nondimensional velocity and
// Level I position tolerances; the block (if any) for a case's own keys.
std::optional<ScenarioNode> read_cr3bp_case_solver(const ScenarioNode& root, TargeterOptions& t) {
  auto s = root.child_opt("solver");
  if (s) {
    t.max_iterations = s->integer_or("max_iterations", t.max_iterations, 0, 10000);
    t.velocity_tolerance =
        s->number_or("velocity_tolerance_nd", t.velocity_tolerance, Range::positive());
    t.level1.position_tolerance = s->number_or("level1_position_tolerance_nd",
                                               t.level1.position_tolerance, Range::positive());
  }
  return s;
}

// ------------------------------------------------------------ case: l1_l2_low_thrust
class LowThrustRun final : public ProblemRun {
 public:
  LowThrustRun(LowThrustTransferOptions options, int samples)
      : options_(std::move(options)), samples_(samples) {}

  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    const auto& o = options_;
    const LowThrustCase c = solve_l1_l2_case(o, samples_, ctx.progress);
    const LowThrustTransferProblem& pb = c.problem;
    const auto& g = pb.guess;
    const double l_km = o.system.length_m / 1000.0, v_mps = o.system.velocity_mps();
    const double days = o.system.time_s / 86400.0;
    const auto& stages = c.stages;
    const LowThrustStage& last = stages.back();
    out.result = c.report;
    if (!ctx.output_dir.empty()) {
      write_patch_point_csv(
          ctx.output_dir + "/guess_points.csv", patch_point_rows(g.points, 0.0, 1.0, 1.0, true),
          true,
          {fmt::format("Guess of the L1-L2 generator (manifold arcs and a bridge of thrust arcs, "
                       "angles arc-constant in the inertial frame), {}, nondimensional",
                       pb.propagator->description()),
           "Patch-point file of docs/methods-targeting.md: `patch_points: {file: ...}` reads it; "
           "its burns are on the engine 'electric'"});
      write_patch_point_csv(
          ctx.output_dir + "/patch_points.csv",
          patch_point_rows(last.solved.points, 0.0, 1.0, 1.0, true), true,
          {fmt::format("Patch points of the {} stage's answer ({}), {}, nondimensional", last.name,
                       to_string(last.solved.result.status), pb.propagator->description()),
           "Burns are on the scenario's engines (by name); the engines themselves are not in this "
           "file"});
    }
    auto& b = out.block;
    b["case"] = "l1_l2_low_thrust";
    b["model"] = pb.propagator->description();
    b["system"] = {
        {"length_km", l_km}, {"time_days", days}, {"mu", o.system.mu}, {"velocity_mps", v_mps}};
    b["stage"] = last.name;
    b["patch_points"] = g.points.size();
    b["orbits"] = {{"l1",
                    {{"jacobi", g.l1.jacobi},
                     {"period_days", g.l1.period * days},
                     {"x0_km", g.l1.x0[0] * l_km},
                     {"phase", g.phase_l1}}},
                   {"l2",
                    {{"jacobi", g.l2.jacobi},
                     {"period_days", g.l2.period * days},
                     {"x0_km", g.l2.x0[0] * l_km},
                     {"phase", g.phase_l2}}}};
    b["guess"] = {{"cut_position_gap_km", g.cut_position_gap * l_km},
                  {"cut_velocity_gap_mps", g.cut_velocity_gap * v_mps},
                  {"manifold_time_l1_days", g.manifold_time_l1 * days},
                  {"manifold_time_l2_days", g.manifold_time_l2 * days},
                  {"bridge_arcs", o.bridge_arcs},
                  {"bridge_iterations", g.bridge_iterations},
                  {"bridge_residual_nd", g.bridge_residual}};
    nlohmann::json list = nlohmann::json::array();
    for (std::size_t k = 0; k < stages.size(); ++k) {
      const LowThrustStage& st = stages[k];
      const auto& r = st.solved.result;
      nlohmann::json j = {
          {"name", st.name},
          {"thrust_axes", st.axes == dynamics::ThrustAxes::Inertial ? "inertial" : "rotating"},
          {"weighting",
           st.weighting == Level2Weighting::LocalLyapunov ? "local_lyapunov" : "minimum_norm"},
          {"status", std::string(to_string(r.status))},
          {"message", r.message},
          {"iterations", r.iterations},
          {"guess_position_discontinuity_km", st.guess_discontinuity.position * l_km},
          {"guess_velocity_discontinuity_mps", st.guess_discontinuity.velocity * v_mps},
          {"propellant_kg", st.propellant_kg},
          {"reflight_position_gap_km", st.reflight_position_gap * l_km},
          {"reflight_velocity_gap_mps", st.reflight_velocity_gap * v_mps},
          {"lle_weights", st.lle_weights}};
      if (st.polish.attempted) {
        const auto& pl = st.polish;
        j["polish"] = {{"closes", pl.closes},
                       {"iterations", pl.iterations},
                       {"continuity_tolerance_nd", pl.steps.back().tolerance},
                       {"reflight_position_gap_km", pl.reflight.max_position_gap * l_km},
                       {"reflight_velocity_gap_mps", pl.reflight.max_velocity_gap * v_mps},
                       {"propellant_kg", st.polish_propellant_kg}};
      }
      // The path for the plots (rotating frame), the patch points and the thrust direction at
      // the start of each thrust arc.
      const LowThrustPath& lp = c.stage_paths[k];
      const nlohmann::json path = {
          {"x_km", lp.x_km}, {"y_km", lp.y_km}, {"thrusting", lp.thrusting}};
      nlohmann::json arrows = nlohmann::json::array();
      nlohmann::json points = nlohmann::json::array();
      for (const auto& p : st.solved.points) {
        points.push_back({p.r[0] * l_km, p.r[1] * l_km});
        if (!p.burn) continue;
        const Vec3 d = dynamics::FiniteThrustAngles<dynamics::Cr3bp>::direction_in_axes(
            p.burn->angles[1], p.burn->angles[2]);
        arrows.push_back({p.r[0] * l_km, p.r[1] * l_km, d[0], d[1],
                          p.burn->thrust() / p.burn->engine_parameters.thrust});
      }
      j["path"] = path;
      j["patch_points_km"] = points;
      j["thrust_arrows"] = arrows;  // [x_km, y_km, dir_x, dir_y, throttle T/T_max]
      list.push_back(j);
    }
    b["stages"] = list;
    for (const bool l2 : {false, true}) {
      const LowThrustPath& op = l2 ? c.l2_orbit_path : c.l1_orbit_path;
      b["orbits"][l2 ? "l2" : "l1"]["path"] = {{"x_km", op.x_km}, {"y_km", op.y_km}};
    }
    b["propellant_kg"] = last.propellant_kg;
    for (const auto& st : stages) {
      out.summary.push_back(fmt::format(
          "{:<22} {:<14} {:>2} iterations  propellant {:.6f} kg  guess gaps {:.3f} km {:.4f} m/s  "
          "re-flight gaps {:.3g} km {:.3g} m/s",
          st.name, to_string(st.solved.result.status), st.solved.result.iterations,
          st.propellant_kg, st.guess_discontinuity.position * l_km,
          st.guess_discontinuity.velocity * v_mps, st.reflight_position_gap * l_km,
          st.reflight_velocity_gap * v_mps));
      if (const auto& pl = st.polish; pl.attempted) {
        out.summary.push_back(fmt::format(
            "{:<22} polish: {} to continuity tolerance {:.0e}; re-flight gaps {:.3g} m, "
            "{:.3g} mm/s ({} {:.0e}, {:.0e} nondimensional); propellant {:.6f} kg",
            "", count_text(pl.iterations, "iteration"), pl.steps.back().tolerance,
            pl.reflight.max_position_gap * l_km * 1e3, pl.reflight.max_velocity_gap * v_mps * 1e3,
            pl.closes ? "within" : "NOT within", pb.options.polish.criterion.position,
            pb.options.polish.criterion.velocity, st.polish_propellant_kg));
      }
    }
    {
      const auto& sys = options_.system;
      const Epoch t0 = Epoch::from_tdb_seconds(options_.epoch_tdb_s);
      attach_ephemeris(out, [&] {
        return cr3bp_earth_history(table_samples(out.result.trajectory, t0), out.result.maneuvers,
                                   {sys.mu, sys.length_m, sys.time_s}, std::string(sys.name), t0,
                                   {"targetkit two_level_targeter (l1_l2_low_thrust)"});
      });
    }
    return out;
  }

 private:
  LowThrustTransferOptions options_;
  int samples_;
};

}  // namespace

LowThrustSpec parse_l1_l2_low_thrust(const ScenarioNode& root, const Epoch& epoch) {
  LowThrustTransferOptions o;
  // t = 0 of the reports: the scenario's epoch if it gives one, else J2000.
  if (root.has("epoch")) o.epoch_tdb_s = epoch.tdb_seconds();
  read_cr3bp_case_vehicle(root, o);
  if (auto orb = root.child_opt("orbits")) {
    o.jacobi_l1 = orb->number_or("l1_jacobi", o.jacobi_l1, Range::closed(2.9, 3.2));
    o.jacobi_l2 = orb->number_or("l2_jacobi", o.jacobi_l2, Range::closed(2.9, 3.2));
  }
  if (auto gs = root.child_opt("guess")) {
    o.patch_points = gs->integer_or("patch_points", o.patch_points, 10, 1000);
    o.phases = gs->integer_or("phases", o.phases, 8, 10000);
    o.manifold_offset =
        gs->number_or("manifold_offset_nd", o.manifold_offset, Range{0.0, 1e-2, true, true});
    o.max_manifold_time =
        gs->number_or("max_manifold_time_nd", o.max_manifold_time, Range::positive());
    o.bridge_arcs = gs->integer_or("bridge_arcs", o.bridge_arcs, 1, 1000);
    o.bridge_time = gs->number_or("bridge_time_nd", o.bridge_time, Range::positive());
    o.initial_gamma =
        gs->number_or("initial_gamma_rad", o.initial_gamma, Range{0.0, constants::kPi, true, true});
  }
  read_cr3bp_case_solver(root, o.targeter);
  int samples = LowThrustSpec{}.samples_per_arc;
  if (auto out = root.child_opt("output"))
    samples = out->integer_or("samples_per_arc", samples, 2, 10000);
  try {
    validate(o);  // check finds what run would reject before solving
  } catch (const InputError& e) {
    root.fail("guess", e.what());
  }
  return {o, samples};
}

namespace {

std::unique_ptr<ProblemRun> load_l1_l2_low_thrust(const ScenarioNode& root, const Epoch& epoch) {
  auto s = parse_l1_l2_low_thrust(root, epoch);
  return std::make_unique<LowThrustRun>(std::move(s.options), s.samples_per_arc);
}

// Entry-interface targets (TEI case and the custom entry_interface constraint): geodetic
// altitude, east longitude, azimuth and flight-path angle, the velocity they refer to, and the
// tolerances.
EntryTargets read_entry_targets(const ScenarioNode& ei) {
  EntryTargets e;
  e.altitude_m = 1000.0 * ei.number("altitude_km", Range::closed(0.0, 1000.0));
  e.longitude_rad = kDeg * ei.number("longitude_deg", Range::closed(-360.0, 360.0));
  e.azimuth_rad = kDeg * ei.number("azimuth_deg", Range::closed(-360.0, 360.0));
  e.flight_path_angle_rad = kDeg * ei.number("flight_path_angle_deg", Range::closed(-90.0, 90.0));
  e.velocity = ei.string_or("velocity", "inertial", {"inertial", "earth_relative"}) == "inertial"
                   ? EntryVelocity::Inertial
                   : EntryVelocity::EarthRelative;
  e.altitude_tolerance_m =
      ei.number_or("altitude_tolerance_m", e.altitude_tolerance_m, Range::positive());
  e.angle_tolerance_rad =
      kDeg * ei.number_or("angle_tolerance_deg", e.angle_tolerance_rad / kDeg, Range::positive());
  return e;
}

// ------------------------------------------------------------ case: custom
class CustomRun final : public ProblemRun {
 public:
  CustomRun(CustomProblemSpec spec, double epoch_tdb_s, int samples)
      : spec_(std::move(spec)), epoch_(epoch_tdb_s), samples_(samples) {}

  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    const CustomCase c = solve_custom_case(spec_, epoch_, samples_);
    const CustomSolution& sol = c.solution;
    out.result = c.report;
    const bool cr3bp = spec_.model.type == CustomModelSpec::Type::Cr3bp;
    const double l = cr3bp ? spec_.model.system.length_m : 1.0;
    const double v = cr3bp ? spec_.model.system.velocity_mps() : 1.0;
    if (!ctx.output_dir.empty()) {
      write_patch_point_csv(
          ctx.output_dir + "/patch_points.csv",
          patch_point_rows(sol.solved.points, spec_.model.time_origin, cr3bp ? 1.0 : 1e3,
                           cr3bp ? 1.0 : 1e3),
          cr3bp,
          {fmt::format("Patch points of the answer ({}), {}", to_string(sol.solved.result.status),
                       sol.model_description),
           "Burns are on the scenario's engines (by name); the engines themselves are not in this "
           "file"});
    }
    auto& b = out.block;
    b["case"] = "custom";
    b["model"] = sol.model_description;
    if (cr3bp) {  // the system the dimensional rows are in (the figures draw L1..L5 from it)
      const auto& sys = spec_.model.system;
      b["system"] = {{"length_km", sys.length_m / 1000.0},
                     {"time_days", sys.time_s / 86400.0},
                     {"mu", sys.mu},
                     {"velocity_mps", sys.velocity_mps()}};
    }
    b["patch_points"] = sol.solved.points.size();
    b["iterations"] = out.result.iterations;
    b["delta_v_sum_mps"] = out.result.total_dv_mps();
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : sol.solved.points) {
      pts.push_back(
          {{"name", p.name},
           {"t_s", (p.t - spec_.model.time_origin) * (cr3bp ? spec_.model.system.time_s : 1.0)},
           {"position_km", {p.r[0] * l / 1e3, p.r[1] * l / 1e3, p.r[2] * l / 1e3}},
           {"velocity_in_kmps",
            {p.v_minus[0] * v / 1e3, p.v_minus[1] * v / 1e3, p.v_minus[2] * v / 1e3}},
           {"velocity_out_kmps",
            {p.v_plus[0] * v / 1e3, p.v_plus[1] * v / 1e3, p.v_plus[2] * v / 1e3}},
           {"maneuver", p.maneuver}});
    }
    b["points"] = pts;
    if (sol.solved.result.status == SolveStatus::Converged) {
      b["reflight"] = {{"max_position_gap_km", sol.reflight.max_position_gap * l / 1e3},
                       {"max_velocity_gap_mps", sol.reflight.max_velocity_gap * v}};
      out.summary.push_back(
          fmt::format("re-flight (one continuous propagation): largest gaps {:.3g} km, {:.3g} m/s",
                      sol.reflight.max_position_gap * l / 1e3, sol.reflight.max_velocity_gap * v));
    }
    if (cr3bp) {
      const auto& sys = spec_.model.system;
      attach_ephemeris(out, [&] {
        return cr3bp_earth_history(
            table_samples(out.result.trajectory, Epoch::from_tdb_seconds(epoch_)),
            out.result.maneuvers, {sys.mu, sys.length_m, sys.time_s}, std::string(sys.name),
            Epoch::from_tdb_seconds(epoch_), {"targetkit two_level_targeter (custom, CR3BP)"});
      });
    } else {
      attach_ephemeris(out, [&] {
        return inertial_history(
            table_samples(out.result.trajectory, Epoch::from_tdb_seconds(epoch_)),
            out.result.maneuvers, spec_.model.central, "ICRF",
            {"targetkit two_level_targeter (custom, two-body or ephemeris model)"});
      });
    }
    return out;
  }

 private:
  CustomProblemSpec spec_;
  double epoch_;
  int samples_;
};

// The engine `name` of the `engines` block, in the model's units (the CR3BP: nondimensionalized
// with the vehicle mass). `where` names the key that chose it in messages.
dynamics::EngineParameters custom_engine(const ScenarioNode& eng, const std::string& name,
                                         bool cr3bp, const CustomProblemSpec& spec, double mass_kg,
                                         const std::function<void(const std::string&)>& fail) {
  const auto names = eng.keys();
  if (std::find(names.begin(), names.end(), name) == names.end())
    fail(
        fmt::format("no engine '{}' in `engines` (its engines: {})", name, fmt::join(names, ", ")));
  const auto e = eng.child(name);
  const double thrust = e.number("thrust_N", Range::positive());
  const double isp = e.number("isp_s", Range::positive());
  const double g0 = e.number_or("g0_mps2", constants::kG0, Range::closed(9.0, 10.0));
  if (!cr3bp) return dynamics::EngineParameters::from_si(thrust, isp, g0);
  if (!(mass_kg > 0.0)) fail("a burn in the CR3BP needs vehicle.mass_kg > 0 (the mass unit)");
  return dynamics::cr3bp_engine(spec.model.system, thrust, isp, mass_kg, g0);
}

// Axes a burn's direction is constant in: inertial / vnb for two-body and ephemeris models;
// model (rotating) / inertial / vnb for the CR3BP.
std::vector<std::string> burn_axes_names(bool cr3bp) {
  return cr3bp ? std::vector<std::string>{"model", "inertial", "vnb"}
               : std::vector<std::string>{"inertial", "vnb"};
}
dynamics::ThrustAxes burn_axes(const std::string& axes, bool cr3bp) {
  return axes == "vnb"                   ? dynamics::ThrustAxes::Vnb
         : (cr3bp && axes == "inertial") ? dynamics::ThrustAxes::Inertial
                                         : dynamics::ThrustAxes::Model;
}

// A finite burn of a custom patch point on an engine of the `engines` block: a split arc
// (`duration_s` / `duration_nd`) or a thrust arc (`whole_arc: true`), direction u
// (`direction`, with `axes` inertial / vnb for two-body models; model / inertial for the CR3BP)
// or throttle angles (`angles_rad`: γ, α, β with T = T_max sin²γ), and whether Level I also
// varies v⁺ (`velocity_design`).
Burn read_custom_burn(const std::optional<ScenarioNode>& engines, const ScenarioNode& bn,
                      bool cr3bp, const CustomProblemSpec& spec, double mass_kg) {
  Burn b;
  if (!engines) bn.fail("engine", "a burn needs an `engines` block naming its engine");
  const ScenarioNode& eng = *engines;
  b.engine = bn.string("engine", eng.keys());
  b.engine_parameters = custom_engine(eng, b.engine, cr3bp, spec, mass_kg,
                                      [&](const std::string& msg) { bn.fail("engine", msg); });
  b.whole_arc = bn.boolean_or("whole_arc", false);
  const char* dur_key = cr3bp ? "duration_nd" : "duration_s";
  if (b.whole_arc) {
    bn.accept({dur_key});
  } else {
    b.duration = bn.number(dur_key, Range::positive());
  }
  b.velocity_design = bn.boolean_or("velocity_design", false);
  if (bn.has("angles_rad")) {
    b.controls = BurnControls::ThrottleAngles;
    b.angles = bn.vec3("angles_rad");
    bn.accept({"direction"});
  } else {
    b.direction = bn.vec3("direction");
    if (!(b.direction.norm() > 0.0)) bn.fail("direction", "the burn direction must be non-zero");
  }
  const auto names = burn_axes_names(cr3bp);
  b.axes.axes = burn_axes(bn.string_or("axes", names.front(), names), cr3bp);
  return b;
}

// The same burn from a row of a patch-point file; `fail` names the file and the line.
Burn custom_burn_from_row(const std::optional<ScenarioNode>& engines, const BurnRow& in, bool cr3bp,
                          const CustomProblemSpec& spec, double mass_kg,
                          const std::function<void(const std::string&)>& fail) {
  Burn b;
  b.engine = in.engine;
  if (!engines) fail(fmt::format("the burn's engine '{}' needs an `engines` block", in.engine));
  b.engine_parameters = custom_engine(*engines, in.engine, cr3bp, spec, mass_kg, fail);
  b.whole_arc = in.whole_arc;
  if (in.duration) b.duration = *in.duration;
  b.velocity_design = in.velocity_design;
  if (in.angles) {
    b.controls = BurnControls::ThrottleAngles;
    b.angles = *in.angles;
  } else {
    b.direction = *in.direction;
    if (!(b.direction.norm() > 0.0)) fail("the burn direction must be non-zero");
  }
  const auto names = burn_axes_names(cr3bp);
  const std::string axes = in.axes.empty() ? names.front() : in.axes;
  if (std::find(names.begin(), names.end(), axes) == names.end())
    fail(fmt::format("column 'burn_axes': expected one of {}, found '{}'", fmt::join(names, ", "),
                     axes));
  b.axes.axes = burn_axes(axes, cr3bp);
  return b;
}

}  // namespace

CustomTargetingSpec parse_custom_targeting(const ScenarioNode& root, const Epoch& epoch) {
  CustomProblemSpec spec;
  auto& m = spec.model;
  const auto model = root.child("model");
  const std::string type = model.string("type", {"two_body", "two_body_j2", "cr3bp", "ephemeris"});
  m.type = type == "cr3bp"         ? CustomModelSpec::Type::Cr3bp
           : type == "two_body_j2" ? CustomModelSpec::Type::TwoBodyJ2
           : type == "ephemeris"   ? CustomModelSpec::Type::Ephemeris
                                   : CustomModelSpec::Type::TwoBody;
  const bool cr3bp = m.type == CustomModelSpec::Type::Cr3bp;
  if (m.type == CustomModelSpec::Type::Ephemeris) {
    // Sun-Earth-Moon point masses on the analytic ephemeris; patch-point epochs in TDB seconds
    // since J2000 inside (t = epoch + t_s).
    if (!root.has("epoch")) root.fail("epoch", "the ephemeris model needs an epoch");
    m.central = parse_body(model.string_or("central_body", "earth", {"earth", "moon"}));
    m.sun = model.boolean_or("sun", true);
    model.accept({"ephemeris"});  // read once the patch points' span is known
    m.ephemeris_cache_step_s = read_cache_step(model, m.ephemeris_cache_step_s);
    m.time_origin = epoch.tdb_seconds();
    m.integrator.rel_tol = model.number_or("rel_tol", 1e-12, Range::closed(1e-15, 1e-3));
    m.integrator.abs_tol = model.number_or("abs_tol_m", 1e-7, Range::positive());
    model.accept({"system", "abs_tol_nd"});
  } else if (cr3bp) {
    m.system = dynamics::cr3bp_system(model.string_or("system", "earth-moon", {"earth-moon"}));
    // A paper's own constants (e.g. York & Howell Table 1) in place of the library's.
    m.system.length_m =
        1000.0 * model.number_or("length_km", m.system.length_m / 1000.0, Range::positive());
    m.system.time_s =
        86400.0 * model.number_or("time_days", m.system.time_s / 86400.0, Range::positive());
    m.system.mu = model.number_or("mu", m.system.mu, Range{0.0, 0.5, true, false});
    m.integrator.rel_tol = model.number_or("rel_tol", 1e-12, Range::closed(1e-15, 1e-3));
    m.integrator.abs_tol = model.number_or("abs_tol_nd", 1e-12, Range::positive());
    model.accept({"central_body", "abs_tol_m"});
  } else {
    m.central = parse_body(model.string_or("central_body", "earth", {"earth", "moon"}));
    m.integrator.rel_tol = model.number_or("rel_tol", 1e-12, Range::closed(1e-15, 1e-3));
    m.integrator.abs_tol = model.number_or("abs_tol_m", 1e-6, Range::positive());
    model.accept({"system", "abs_tol_nd"});
  }
  // Units of the file: km, km/s and s (two-body), or nondimensional (CR3BP).
  const char* pos_key = cr3bp ? "position_nd" : "position_km";
  const char* vel_key = cr3bp ? "velocity_nd" : "velocity_kmps";
  const char* t_key = cr3bp ? "t_nd" : "t_s";
  const double k = cr3bp ? 1.0 : 1000.0;
  double mass = 0.0;
  if (auto veh = root.child_opt("vehicle")) {
    mass = veh->number_or("mass_kg", 0.0, Range::non_negative());
    spec.targeter.impulsive_isp_s = veh->number_or("isp_s", 0.0, Range::non_negative());
  }
  // The keys a patch point may carry beyond its state: maneuver, outgoing velocity, holds,
  // Level I freedoms, a burn. The inline form gives them with the state; the file form in
  // `patch_points.settings`, by point name.
  const char* vout_key = cr3bp ? "velocity_out_nd" : "velocity_out_kmps";
  std::optional<ScenarioNode> engines;
  if (root.has("engines")) engines = root.child("engines");
  auto apply_point_keys = [&](const ScenarioNode& n, PatchPoint& p) {
    p.maneuver = n.boolean_or("maneuver", p.maneuver);
    // A maneuver point may give the outgoing velocity of its guess separately.
    if (n.has(vout_key)) {
      if (!p.maneuver) n.fail(vout_key, "only a maneuver point has a separate outgoing velocity");
      p.v_plus = n.vec3(vout_key) * k;
    }
    const auto holds = n.has("hold") ? n.strings("hold", {"position", "x", "y", "z", "epoch"})
                                     : std::vector<std::string>{};
    for (const auto& h : holds) {
      if (h == "position") p.free_position = {false, false, false};
      if (h == "x") p.free_position[0] = false;
      if (h == "y") p.free_position[1] = false;
      if (h == "z") p.free_position[2] = false;
      if (h == "epoch") p.free_epoch = false;
    }
    if (n.has("level1_free_velocity")) {
      const auto fv = n.strings("level1_free_velocity", {"x", "y", "z"});
      p.level1_free_velocity = {false, false, false};
      for (const auto& c : fv) p.level1_free_velocity[static_cast<std::size_t>(c[0] - 'x')] = true;
    }
    if (auto bn = n.child_opt("burn")) {
      p.burn = read_custom_burn(engines, *bn, cr3bp, spec, mass);
      p.burn->axes.reference_time = p.t;  // inertial axes coincide with the model's at ignition
    }
  };
  if (root.is_sequence("patch_points")) {
    const auto nodes = root.children("patch_points");
    if (nodes.size() < 2) root.fail("patch_points", "give at least two patch points");
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const auto& n = nodes[i];
      PatchPoint p;
      p.name = n.string_or("name", fmt::format("P{}", i));
      p.t = n.number(t_key) + m.time_origin;
      p.r = n.vec3(pos_key) * k;
      p.v_minus = p.v_plus = n.vec3(vel_key) * k;
      apply_point_keys(n, p);
      spec.points.push_back(p);
    }
  } else {
    // Patch points from a CSV file (io/patch_point_file.hpp), settings by point name.
    // Or from a CCSDS OEM (io/oem.hpp): its states, maneuvers where segments meet at one epoch.
    const auto pp = root.child("patch_points");
    std::vector<PatchPointRow> rows;
    std::string file;
    if (pp.has("oem")) {
      if (pp.has("file")) pp.fail("oem", "give `file` (a patch-point CSV) or `oem`, not both");
      if (cr3bp)
        pp.fail("oem",
                "an OEM holds inertial states; the CR3BP model takes its rotating-frame patch "
                "points from a CSV file (`file`)");
      file = pp.file_path("oem");
      const int count = pp.integer_or("points", 0, 0, 100000);
      if (count == 1) pp.fail("points", "give 0 (every sample) or at least 2");
      try {
        rows = oem_patch_point_rows(read_oem(file), std::string(to_string(m.central)), epoch, count,
                                    file);
      } catch (const InputError& e) {
        pp.fail("oem", e.what());
      }
      for (auto& r : rows) r.name.clear();
    } else {
      file = pp.file_path("file");
      try {
        rows = read_patch_point_csv(file, cr3bp);
      } catch (const InputError& e) {
        pp.fail("file", e.what());
      }
    }
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const auto& row = rows[i];
      PatchPoint p;
      p.name = row.name.empty() ? fmt::format("P{}", i) : row.name;
      for (const auto& q : spec.points)
        if (q.name == p.name)
          pp.fail("file",
                  fmt::format("{}:{}: the point name '{}' repeats", file, row.line, p.name));
      p.t = row.t + m.time_origin;
      p.r = row.position * k;
      p.v_minus = p.v_plus = row.velocity * k;
      p.maneuver = row.maneuver;
      if (row.velocity_out) p.v_plus = *row.velocity_out * k;
      if (row.burn) {
        p.burn = custom_burn_from_row(
            engines, *row.burn, cr3bp, spec, mass, [&](const std::string& msg) {
              pp.fail("file", fmt::format("{}:{}: {}", file, row.line, msg));
            });
        p.burn->axes.reference_time = p.t;
      }
      spec.points.push_back(p);
    }
    // The axes of every burn of the file at once (York & Howell's procedure: the same angles,
    // now arc-constant in another frame).
    if (pp.has("burn_axes")) {
      const auto names = burn_axes_names(cr3bp);
      const auto axes = burn_axes(pp.string("burn_axes", names), cr3bp);
      for (auto& p : spec.points)
        if (p.burn) p.burn->axes.axes = axes;
    }
    if (auto set = pp.child_opt("settings")) {
      for (const auto& name : set->keys()) {
        auto it = std::find_if(spec.points.begin(), spec.points.end(),
                               [&](const PatchPoint& q) { return q.name == name; });
        if (it == spec.points.end()) {
          std::string names;
          for (const auto& q : spec.points) names += (names.empty() ? "" : ", ") + q.name;
          set->fail(name,
                    fmt::format("no patch point of that name in {} (its points: {})", file, names));
        }
        apply_point_keys(set->child(name), *it);
      }
    }
  }
  if (engines) {
    // Every engine is validated, used or not (one node for the whole file: each engine's keys
    // are read once).
    for (const auto& name : engines->keys()) {
      const auto e = engines->child(name);
      (void)e.number("thrust_N", Range::positive());
      (void)e.number("isp_s", Range::positive());
      (void)e.number_or("g0_mps2", constants::kG0, Range::closed(9.0, 10.0));
    }
  }
  if (m.type == CustomModelSpec::Type::Ephemeris) {
    // The ephemeris must cover the patch points (analytic, or an SPK kernel: read_ephemeris).
    m.ephemeris = read_ephemeris(model, epoch, spec.points.back().t - m.time_origin);
  }
  // The CR3BP's mass unit is the initial mass (cr3bp_engine): the mass state starts at 1.
  spec.mass_unit_kg = cr3bp && mass > 0.0 ? mass : 1.0;
  // The targeter's impulsive exhaust velocity Isp g0 is in model units: scale by 1/v* in the
  // CR3BP.
  if (cr3bp) spec.targeter.impulsive_isp_s /= spec.model.system.velocity_mps();
  spec.points.front().mass = cr3bp && mass > 0.0 ? 1.0 : mass;
  const int np = static_cast<int>(spec.points.size());
  const double vtol_default = cr3bp ? 1e-6 : 1e-3;
  if (auto cons = root.children("constraints"); !cons.empty()) {
    for (const auto& c : cons) {
      CustomConstraintSpec cs;
      const std::string t =
          c.string("type", {"fixed_velocity", "apse", "minimum_altitude", "delta_v_sum",
                            "propellant", "epoch_bounds", "entry_interface"});
      const bool pointwise = t != "delta_v_sum" && t != "propellant";
      if (pointwise) {
        // By index or by name.
        const std::string ps = c.string("point");
        const bool index = !ps.empty() && ps.find_first_not_of("0123456789") == std::string::npos;
        if (index) {
          cs.point = c.integer("point", 0, np - 1);
        } else {
          auto it = std::find_if(spec.points.begin(), spec.points.end(),
                                 [&](const PatchPoint& q) { return q.name == ps; });
          if (it == spec.points.end())
            c.fail("point", fmt::format("no patch point is named '{}' (give an index 0..{} or a "
                                        "point's name)",
                                        ps, np - 1));
          cs.point = static_cast<int>(it - spec.points.begin());
        }
      }
      if (t == "fixed_velocity") {
        cs.type = CustomConstraintSpec::Type::FixedVelocity;
        cs.outgoing = c.string_or("which", "outgoing", {"outgoing", "incoming"}) == "outgoing";
        const auto& p = spec.points[static_cast<std::size_t>(cs.point)];
        cs.velocity =
            c.has(vel_key) ? Vec3(c.vec3(vel_key) * k) : (cs.outgoing ? p.v_plus : p.v_minus);
        cs.tolerance =
            c.number_or(cr3bp ? "tolerance_nd" : "tolerance_mps", vtol_default, Range::positive());
      } else if (t == "apse") {
        cs.type = CustomConstraintSpec::Type::Apse;
        cs.tolerance = c.number_or("tolerance", cr3bp ? 1e-9 : 1e-3, Range::positive());
      } else if (t == "minimum_altitude") {
        cs.type = CustomConstraintSpec::Type::MinimumAltitude;
        cs.value = c.number(cr3bp ? "altitude_nd" : "altitude_km", Range::non_negative()) * k;
        cs.tolerance = c.number_or(cr3bp ? "tolerance_nd" : "tolerance_m", cr3bp ? 1e-9 : 1.0,
                                   Range::positive());
      } else if (t == "delta_v_sum") {
        cs.type = CustomConstraintSpec::Type::DeltaVSum;
        cs.value = c.number(cr3bp ? "max_nd" : "max_kmps", Range::positive()) * k;
        cs.tolerance =
            c.number_or(cr3bp ? "tolerance_nd" : "tolerance_mps", vtol_default, Range::positive());
      } else if (t == "propellant") {
        cs.type = CustomConstraintSpec::Type::Propellant;
        cs.value = c.number("max_kg", Range::positive());
        cs.tolerance = c.number_or("tolerance_kg", 1e-3, Range::positive());
      } else if (t == "entry_interface") {
        if (m.type != CustomModelSpec::Type::Ephemeris)
          c.fail("type", "the entry_interface constraint needs model.type: ephemeris");
        cs.type = CustomConstraintSpec::Type::EntryInterface;
        cs.entry = read_entry_targets(c);
      } else {
        cs.type = CustomConstraintSpec::Type::EpochBounds;
        if (c.has(cr3bp ? "min_nd" : "min_s")) cs.lower = c.number(cr3bp ? "min_nd" : "min_s");
        if (c.has(cr3bp ? "max_nd" : "max_s")) cs.upper = c.number(cr3bp ? "max_nd" : "max_s");
        if (!cs.lower && !cs.upper) c.fail("type", "epoch_bounds needs min_s or max_s (or both)");
        cs.tolerance = c.number_or("tolerance", 1e-3, Range::positive());
      }
      spec.constraints.push_back(cs);
    }
  }
  auto& o = spec.targeter;
  o.velocity_tolerance = vtol_default;
  o.level1.position_tolerance = cr3bp ? 1e-8 : 1e-3;
  if (cr3bp) o.position_scale = 1.0;
  if (auto s = root.child_opt("solver")) {
    o.max_iterations = s->integer_or("max_iterations", 40, 0, 10000);
    o.velocity_tolerance = s->number_or(cr3bp ? "velocity_tolerance_nd" : "velocity_tolerance_mps",
                                        o.velocity_tolerance, Range::positive());
    o.level1.position_tolerance =
        s->number_or(cr3bp ? "level1_position_tolerance_nd" : "level1_position_tolerance_m",
                     o.level1.position_tolerance, Range::positive());
    o.weighting = s->string_or("weighting", "minimum_norm", {"minimum_norm", "local_lyapunov"}) ==
                          "local_lyapunov"
                      ? Level2Weighting::LocalLyapunov
                      : Level2Weighting::MinimumNorm;
    if (!cr3bp)
      o.position_scale = 1000.0 * s->number_or("position_scale_km", 1.0, Range::positive());
    o.time_scale = s->number_or(cr3bp ? "time_scale_nd" : "time_scale_s", 1.0, Range::positive());
    // Defaults: the library's TargeterOptions.
    o.level1.max_iterations =
        s->integer_or("level1_max_iterations", o.level1.max_iterations, 1, 1000);
    o.level1.line_search = s->boolean_or("level1_line_search", o.level1.line_search);
    o.level2_line_search = s->boolean_or("level2_line_search", o.level2_line_search);
    o.max_backtracks = s->integer_or("max_backtracks", o.max_backtracks, 0, 100);
    o.stall_iterations = s->integer_or("stall_iterations", o.stall_iterations, 1, 1000);
  }
  int samples = CustomTargetingSpec{}.samples_per_arc;
  if (auto out = root.child_opt("output"))
    samples = out->integer_or("samples_per_arc", samples, 2, 10000);
  const double epoch_s = root.has("epoch") ? epoch.tdb_seconds() : 0.0;
  return {std::move(spec), epoch_s, samples};
}

namespace {

std::unique_ptr<ProblemRun> load_custom(const ScenarioNode& root, const Epoch& epoch) {
  auto s = parse_custom_targeting(root, epoch);
  return std::make_unique<CustomRun>(std::move(s.problem), s.epoch_tdb_s, s.samples_per_arc);
}

// The `optimization:` block (docs/methods-optimization.md).
TrajectoryOptimizationOptions read_optimization(const ScenarioNode& n) {
  TrajectoryOptimizationOptions o;
  o.objective =
      n.string_or("objective", "delta_v_sum", {"delta_v_sum", "propellant"}) == "propellant"
          ? OptimizationObjective::Propellant
          : OptimizationObjective::DeltaVSum;
  o.max_iterations = n.integer_or("max_iterations", o.max_iterations, 1, 100000);
  o.tolerance = n.number_or("tolerance", o.tolerance, Range::positive());
  o.constraint_tolerance =
      n.number_or("constraint_tolerance", o.constraint_tolerance, Range{0.0, 1.0, true, false});
  o.dual_tolerance = n.number_or("dual_tolerance", o.dual_tolerance, Range::positive());
  o.position_scale = 1000.0 * n.number_or("position_scale_km", 1.0, Range::positive());
  o.time_scale = n.number_or("time_scale_s", 1.0, Range::positive());
  o.hessian_memory = n.integer_or("hessian_memory", o.hessian_memory, 1, 1000);
  o.hessian_initial_value =
      n.number_or("hessian_initial_value", o.hessian_initial_value, Range::positive());
  o.lyapunov_scaling = n.boolean_or("lyapunov_scaling", o.lyapunov_scaling);
  o.max_cpu_time_s = n.number_or("max_cpu_time_s", 0.0, Range::non_negative());
  o.level1_position_tolerance =
      n.number_or("level1_position_tolerance_m", o.level1_position_tolerance, Range::positive());
  o.min_lunar_altitude =
      1000.0 * n.number_or("min_lunar_altitude_km", o.min_lunar_altitude / 1000.0,
                           Range{-constants::kMoonMeanRadius / 1000.0, 1e6, true, false});
  o.restarts = n.integer_or("restarts", 0, 0, 1000);
  o.fix_coast_epochs = n.boolean_or("fix_coast_epochs", o.fix_coast_epochs);
  o.fix_thrust_junction_epochs =
      n.boolean_or("fix_thrust_junction_epochs", o.fix_thrust_junction_epochs);
  o.condense_coast_points = n.boolean_or("condense_coast_points", o.condense_coast_points);
  o.curvature_scaling = n.boolean_or("curvature_scaling", o.curvature_scaling);
  o.dense_hessian =
      n.string_or("hessian", "limited_memory", {"limited_memory", "dense_bfgs"}) == "dense_bfgs";
  o.condensation_tolerance =
      n.number_or("condensation_tolerance", o.condensation_tolerance, Range::positive());
  o.epoch_separation = n.number_or("epoch_separation_s", 0.0, Range::non_negative());
  if (n.has("smoothing_mps")) o.smoothing = n.numbers("smoothing_mps", Range::non_negative());
  o.respreads = n.integer_or("respreads", 0, 0, 1000);
  return o;
}

// ------------------------------------------------------------ case: dro_mission
// The EM-1-like DRO mission (York & Howell, "Translunar Finite Burn Mission"): the generated
// impulsive reference, the finite-burn mission from it, and (with a `continuation` block) the
// Isp and thrust continuation. Scenario keys: docs/methods-targeting.md, "The DRO mission".
class DroMissionRun final : public ProblemRun {
 public:
  DroMissionRun(DroMissionOptions options, std::optional<DroContinuationOptions> continuation,
                std::optional<DroOptimizationSpec> optimization, int samples)
      : o_(std::move(options)),
        co_(std::move(continuation)),
        opt_(std::move(optimization)),
        samples_(samples) {}

  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    const auto& sys = o_.system;
    const double l_km = sys.length_m / 1000.0, v_mps = sys.velocity_mps();
    const double days = sys.time_s / 86400.0;
    const DroMissionOptimalCase oc = solve_dro_mission_optimal_case(
        o_, co_, opt_, samples_, ctx.progress, ctx.status ? ctx.status : ctx.progress);
    const DroMissionCase& c = oc.mission;
    const DroImpulsiveReference& ref = c.reference;
    const CustomSolution& imp = c.impulsive;
    auto& b = out.block;
    b["case"] = "dro_mission";
    b["model"] = imp.model_description;
    b["system"] = {
        {"length_km", l_km}, {"time_days", days}, {"mu", sys.mu}, {"velocity_mps", v_mps}};
    const auto path_json = [&](const RotatingPath& p) {
      nlohmann::json x = nlohmann::json::array(), y = nlohmann::json::array();
      for (std::size_t i = 0; i < p.x.size(); ++i) {
        x.push_back(p.x[i] * l_km);
        y.push_back(p.y[i] * l_km);
      }
      nlohmann::json j = {{"x_km", x}, {"y_km", y}};
      if (!p.thrusting.empty()) j["thrusting"] = p.thrusting;
      return j;
    };
    {
      nlohmann::json impulses = nlohmann::json::object();
      double total = 0.0;
      for (const auto& p : imp.solved.points) {
        if (!p.maneuver) continue;
        impulses[p.name] = delta_v(p).norm() * v_mps;
        total += delta_v(p).norm() * v_mps;
      }
      b["dro"] = {{"x0_nd", ref.dro.x0[0]},        {"vy0_nd", ref.dro.x0[4]},
                  {"x_from_moon_km", o_.dro_x_km}, {"period_days", ref.dro.period * days},
                  {"jacobi", ref.dro.jacobi},      {"path", path_json(c.dro_path)}};
      b["impulsive"] = {{"status", std::string(to_string(imp.solved.result.status))},
                        {"message", imp.solved.result.message},
                        {"iterations", imp.solved.result.iterations},
                        {"dri_phase", ref.dri_phase},
                        {"dri_velocity_scale", ref.dri_scale},
                        {"opf_angle_deg", ref.opf_angle / kDeg},
                        {"phases_feasible", ref.phases_feasible},
                        {"outbound_days", ref.outbound_time * days},
                        {"transfer_days", ref.transfer_time * days},
                        {"dro_coast_days", ref.dro_coast_time * days},
                        {"delta_v_mps", impulses},
                        {"delta_v_total_mps", total},
                        {"retained_mass_fraction",
                         imp.solved.points.empty() ? 0.0 : imp.solved.points.back().mass_minus},
                        {"path", path_json(c.impulsive_path)}};
      out.summary.push_back(
          fmt::format("impulsive reference: {} in {}, OPF {:.2f} + DRI {:.2f} + DRD {:.2f} + RPF "
                      "{:.2f} = {:.2f} m/s",
                      to_string(imp.solved.result.status),
                      count_text(imp.solved.result.iterations, "iteration"),
                      impulses.value("OPF", 0.0), impulses.value("DRI", 0.0),
                      impulses.value("DRD", 0.0), impulses.value("RPF", 0.0), total));
    }
    if (c.impulsive_report) {
      out.result = *c.impulsive_report;
      out.result.message = "impulsive reference: " + out.result.message;
      return out;
    }
    const CustomProblemSpec& fb = c.finite_problem;
    const Discontinuity& gap = c.finite_guess_gap;
    const CustomSolution& fin = c.finite;
    out.result = c.finite_report;
    {
      nlohmann::json burns = nlohmann::json::array();
      for (const auto& p : fin.solved.points) {
        if (!p.burn) continue;
        burns.push_back({{"name", p.name},
                         {"start_days", p.t * days},
                         {"duration_s", p.burn->duration * sys.time_s},
                         {"delta_v_mps", p.burn->delta_v(p.mass) * v_mps},
                         {"propellant_kg", p.burn->propellant() * o_.mass_kg},
                         {"throttle", p.burn->thrust() / p.burn->engine_parameters.thrust}});
      }
      const double retained = fin.solved.points.empty() ? 0.0 : fin.solved.points.back().mass_minus;
      b["finite"] = {{"status", std::string(to_string(fin.solved.result.status))},
                     {"iterations", fin.solved.result.iterations},
                     {"thrust_N", o_.thrust_n},
                     {"isp_s", o_.isp_s},
                     {"guess_position_discontinuity_km", gap.position * l_km},
                     {"guess_velocity_discontinuity_mps", gap.velocity * v_mps},
                     {"burns", burns},
                     {"retained_mass_fraction", retained},
                     {"propellant_kg", (1.0 - retained) * o_.mass_kg},
                     {"reflight_position_gap_km", fin.reflight.max_position_gap * l_km},
                     {"reflight_velocity_gap_mps", fin.reflight.max_velocity_gap * v_mps},
                     {"path", path_json(c.finite_path)}};
      out.summary.push_back(
          fmt::format("finite-burn mission: {} in {} from guess gaps {:.1f} km, {:.2f} "
                      "m/s; retained "
                      "mass {:.5f}; re-flight gaps {:.3g} km, {:.3g} m/s",
                      to_string(fin.solved.result.status),
                      count_text(fin.solved.result.iterations, "iteration"), gap.position * l_km,
                      gap.velocity * v_mps, retained, fin.reflight.max_position_gap * l_km,
                      fin.reflight.max_velocity_gap * v_mps));
      if (const auto& pl = fin.polish; pl.attempted) {
        const double kept = pl.solved.points.empty() ? 0.0 : pl.solved.points.back().mass_minus;
        b["finite"]["polish"] = {
            {"closes", pl.closes},
            {"iterations", pl.iterations},
            {"continuity_tolerance_nd", pl.steps.back().tolerance},
            {"reflight_position_gap_km", pl.reflight.max_position_gap * l_km},
            {"reflight_velocity_gap_mps", pl.reflight.max_velocity_gap * v_mps},
            {"propellant_kg", (1.0 - kept) * o_.mass_kg}};
        out.summary.push_back(fmt::format(
            "polish: {} to continuity tolerance {:.0e}; re-flight gaps {:.3g} m, {:.3g} "
            "mm/s ({} {:.0e}, {:.0e} nondimensional)",
            count_text(pl.iterations, "iteration"), pl.steps.back().tolerance,
            pl.reflight.max_position_gap * l_km * 1e3, pl.reflight.max_velocity_gap * v_mps * 1e3,
            pl.closes ? "within" : "NOT within", o_.polish.criterion.position,
            o_.polish.criterion.velocity));
      }
    }
    if (!ctx.output_dir.empty()) {
      write_patch_point_csv(
          ctx.output_dir + "/guess_points.csv", patch_point_rows(fb.points, 0.0, 1.0, 1.0, true),
          true,
          {fmt::format("Finite-burn guess of the DRO mission (eq. 42 from the impulsive "
                       "reference), {}",
                       fin.model_description),
           "Burns are on the engine 'main'"});
      write_patch_point_csv(
          ctx.output_dir + "/patch_points.csv",
          patch_point_rows(fin.solved.points, 0.0, 1.0, 1.0, true), true,
          {fmt::format("Patch points of the finite-burn DRO mission ({}), {}",
                       to_string(fin.solved.result.status), fin.model_description),
           "Burns are on the engine 'main'"});
    }
    if (c.continuation) {
      const DroContinuation& cont = *c.continuation;
      nlohmann::json family = nlohmann::json::array();
      for (std::size_t k = 0; k < cont.members.size(); ++k) {
        const DroFamilyMember& m = cont.members[k];
        family.push_back({{"thrust_N", m.thrust_n},
                          {"isp_s", m.isp_s},
                          {"iterations", m.iterations},
                          {"propellant_kg", m.propellant_kg},
                          {"retained_mass_fraction", m.retained_fraction},
                          {"patch_points", m.points.size()},
                          {"coast_arcs", m.coast_arcs},
                          {"split_arcs", m.split_arcs},
                          {"thrust_arcs", m.thrust_arcs},
                          {"min_moon_altitude_km", m.min_moon_altitude_km},
                          {"min_earth_altitude_km", m.min_earth_altitude_km},
                          {"failed_attempts", m.failed_attempts},
                          {"repairs", m.repairs},
                          {"path", path_json(c.member_paths[k])}});
      }
      b["continuation"] = {{"members", family},
                           {"reached_milestone", cont.reached_milestone},
                           {"milestone_N", co_->thrust_milestone_n},
                           {"floor_N", co_->thrust_floor_n},
                           {"lowest_thrust_N", cont.lowest_thrust_n},
                           {"stop_reason", cont.stop_reason}};
      ConstraintRecord rec;
      rec.name = "continuation_lowest_thrust_N";
      rec.achieved = cont.lowest_thrust_n;
      rec.target = co_->thrust_milestone_n;
      rec.kind = "upper_bound";
      rec.satisfied = cont.reached_milestone;
      out.result.constraints.push_back(rec);
      out.summary.push_back(fmt::format(
          "continuation: {} members, lowest T_max {:.6g} N (milestone {:g} N {}); stopped: {}",
          cont.members.size(), cont.lowest_thrust_n, co_->thrust_milestone_n,
          cont.reached_milestone ? "reached" : "NOT reached", cont.stop_reason));
      if (!cont.reached_milestone && out.result.status == SolveStatus::Converged) {
        out.result.status = SolveStatus::NotConverged;
        out.result.message = fmt::format(
            "the finite-burn mission converged, but the continuation stopped at T_max {:.6g} N, "
            "above the {:g} N milestone: {}",
            cont.lowest_thrust_n, co_->thrust_milestone_n, cont.stop_reason);
      }
    }
    if (oc.optimization) render_optimization(*oc.optimization, path_json, out);
    attach_ephemeris(out, [&] {
      return cr3bp_earth_history(
          table_samples(out.result.trajectory, Epoch::from_tdb_seconds(o_.epoch_tdb_s)),
          out.result.maneuvers, {sys.mu, sys.length_m, sys.time_s}, std::string(sys.name),
          Epoch::from_tdb_seconds(o_.epoch_tdb_s), {"targetkit two_level_targeter (dro_mission)"});
    });
    return out;
  }

  // result.json block `optimization` and its console lines; the optimized design becomes the
  // run's result (status, constraints, maneuvers, trajectory).
  template <class PathJson>
  void render_optimization(const DroOptimization& d, const PathJson& path_json,
                           RunOutput& out) const {
    const auto& o = d.optimization;
    const double l_km = o_.system.length_m / 1000.0, v_mps = o_.system.velocity_mps();
    nlohmann::json j = {
        {"status", std::string(to_string(d.report.status))},
        {"message", d.report.message},
        {"ipopt_status", o.ipopt_status},
        {"iterations", o.iterations},
        {"level1_evaluations", o.evaluations},
        {"failed_level1_evaluations", o.failed_evaluations},
        {"objective", o.objective_name},
        {"from", d.start == DroOptimizationStart::Mission ? "mission" : "lowest_thrust"},
        {"thrust_N", d.thrust_n},
        {"isp_s", d.isp_s},
        {"held_dro_points", d.held_dro_points},
        {"feasible", o.objective_start},
        {"feasible_delta_v_sum_mps", d.feasible_delta_v_mps},
        {"polished_propellant_kg", d.polished_propellant_kg},
        {"dual_infeasibility", o.dual_infeasibility},
        {"multipliers", o.least_squares_multipliers ? "least_squares" : "ipopt"},
        {"ipopt_dual_infeasibility", o.ipopt_dual_infeasibility},
        {"complementarity", o.complementarity},
        {"constraint_violation_of_tolerance", o.constraint_violation},
        {"variables", o.variables},
        {"constraint_rows", o.constraint_rows},
        {"jacobian_nonzeros", o.jacobian_nonzeros},
        {"feasible_min_moon_altitude_km", d.feasible_altitudes.moon_km},
        {"optimal_min_moon_altitude_km", d.optimal_altitudes.moon_km},
        {"optimal_min_earth_altitude_km", d.optimal_altitudes.earth_km}};
    nlohmann::json solves = nlohmann::json::array();
    for (const auto& s : o.stages) {
      solves.push_back({{"ipopt_status", s.ipopt_status},
                        {"iterations", s.iterations},
                        {"objective", s.objective},
                        {"dual_infeasibility", s.dual_infeasibility},
                        {"constraint_violation_of_tolerance", s.constraint_violation}});
    }
    j["solves"] = solves;
    if (!o.solved.points.empty()) {  // else: no point, no optimal values
      j["optimal"] = o.objective;
      j["improvement"] = o.objective_start - o.objective;
      j["optimal_delta_v_sum_mps"] = d.optimal_delta_v_mps;
    }
    if (d.arrival_epoch_shift_s != 0.0) {
      j["arrival_epoch_shift_s"] = d.arrival_epoch_shift_s;
      j["arrival_shift_iterations"] = d.shift_iterations;
      j["unshifted_propellant_kg"] = d.unshifted_propellant_kg;
    }
    if (d.arrival_sensitivity_kg_per_h) {
      j["arrival_sensitivity_kg_per_h"] = *d.arrival_sensitivity_kg_per_h;
    }
    const auto& fl = d.optimal.reflight;
    if (!o.solved.points.empty()) {
      j["reflight_position_gap_km"] = fl.max_position_gap * l_km;
      j["reflight_velocity_gap_mps"] = fl.max_velocity_gap * v_mps;
    }
    if (const auto& pl = d.optimal.polish; pl.attempted) {
      nlohmann::json steps = nlohmann::json::array();
      for (const auto& st : pl.steps) {
        steps.push_back({{"tolerance_nd", st.tolerance},
                         {"status", std::string(to_string(st.status))},
                         {"iterations", st.iterations},
                         {"message", st.message}});
      }
      j["polish"] = {
          {"closes", pl.closes},
          {"steps", steps},
          {"iterations", pl.iterations},
          {"continuity_tolerance_nd", pl.steps.empty() ? 0.0 : pl.steps.back().tolerance},
          {"reflight_position_gap_km", pl.reflight.max_position_gap * l_km},
          {"reflight_velocity_gap_mps", pl.reflight.max_velocity_gap * v_mps}};
    }
    nlohmann::json man = nlohmann::json::array();
    for (std::size_t k = 0; k < d.optimal_burns.size(); ++k) {
      const auto& a = d.optimal_burns[k];
      nlohmann::json m = {{"name", a.name},
                          {"optimal_start_days", a.start_days},
                          {"optimal_duration_s", a.duration_s},
                          {"optimal_delta_v_mps", a.delta_v_mps},
                          {"optimal_propellant_kg", a.propellant_kg}};
      if (k < d.feasible_burns.size() && d.feasible_burns[k].name == a.name) {
        const auto& f = d.feasible_burns[k];
        m["feasible_start_days"] = f.start_days;
        m["feasible_duration_s"] = f.duration_s;
        m["feasible_delta_v_mps"] = f.delta_v_mps;
        m["feasible_propellant_kg"] = f.propellant_kg;
      }
      man.push_back(m);
    }
    j["maneuvers"] = man;
    if (!d.optimization.solved.points.empty()) {
      j["path"] = path_json(d.optimal_path);
    }
    out.block["optimization"] = j;
    out.result = d.report;
    out.summary.push_back(
        fmt::format("optimization (from the {}, T_max {:.6g} N): Ipopt {} after {}",
                    d.start == DroOptimizationStart::Mission ? "mission" : "lowest-thrust member",
                    d.thrust_n, o.ipopt_status, count_text(o.iterations, "iteration")));
    if (o.solved.points.empty()) {
      out.summary.push_back(fmt::format(
          "propellant feasible {:.3f} kg; the optimization returned no point (the result is the "
          "feasible mission's)",
          o.objective_start));
    } else {
      out.summary.push_back(fmt::format(
          "propellant feasible {:.3f} kg -> {} {:.3f} kg ({:+.3f} kg); ΔV sum {:.2f} -> {:.2f} "
          "m/s",
          o.objective_start,
          o.status == SolveStatus::Converged ? "optimal" : "last iterate (not converged)",
          o.objective, o.objective - o.objective_start, d.feasible_delta_v_mps,
          d.optimal_delta_v_mps));
    }
    out.summary.push_back(
        fmt::format("KKT at the answer: dual infeasibility {:.2e} kg per variable unit, "
                    "complementarity {:.2e}, constraint violation {:.2e} of the tolerances",
                    o.dual_infeasibility, o.complementarity, o.constraint_violation));
    if (const auto& pl = d.optimal.polish; pl.attempted && pl.solved.points.empty()) {
      out.summary.push_back(
          fmt::format("optimum re-flown: gaps {:.3g} km, {:.3g} m/s; no polish step converged ({})",
                      fl.max_position_gap * l_km, fl.max_velocity_gap * v_mps,
                      pl.steps.empty() ? std::string("no step") : pl.steps.back().message));
    } else if (pl.attempted) {
      out.summary.push_back(fmt::format(
          "optimum re-flown: gaps {:.3g} km, {:.3g} m/s; polished ({}, {:.3f} kg) "
          "re-flight gaps {:.3g} m, {:.3g} mm/s ({})",
          fl.max_position_gap * l_km, fl.max_velocity_gap * v_mps,
          count_text(pl.iterations, "iteration"), d.polished_propellant_kg,
          pl.reflight.max_position_gap * l_km * 1e3, pl.reflight.max_velocity_gap * v_mps * 1e3,
          pl.closes ? "closes" : "does NOT close"));
    }
  }

 private:
  DroMissionOptions o_;
  std::optional<DroContinuationOptions> co_;
  std::optional<DroOptimizationSpec> opt_;
  int samples_;
};

}  // namespace

DroMissionSpec parse_dro_mission(const ScenarioNode& root, const Epoch& epoch) {
  DroMissionOptions o;
  if (root.has("epoch")) o.epoch_tdb_s = epoch.tdb_seconds();
  read_cr3bp_case_vehicle(root, o);
  if (auto m = root.child_opt("mission")) {
    o.dro_x_km = m->number_or("dro_x_km", o.dro_x_km, Range::positive());
    o.flyby_altitude_km = m->number_or("flyby_altitude_km", o.flyby_altitude_km, Range::positive());
    o.tli_altitude_km = m->number_or("tli_altitude_km", o.tli_altitude_km, Range::positive());
    o.departure_delay_days =
        m->number_or("departure_delay_days", o.departure_delay_days, Range::non_negative());
    o.dro_extra_revolutions =
        m->integer_or("dro_extra_revolutions", o.dro_extra_revolutions, 0, 20);
  }
  if (auto g = root.child_opt("guess")) {
    o.dri_phases = g->integer_or("dri_phases", o.dri_phases, 4, 10000);
    o.max_leg_days = g->number_or("max_leg_days", o.max_leg_days, Range::positive());
    o.outbound_arcs = g->integer_or("outbound_arcs", o.outbound_arcs, 1, 200);
    o.transfer_arcs = g->integer_or("transfer_arcs", o.transfer_arcs, 1, 200);
    o.dro_arcs = g->integer_or("dro_arcs", o.dro_arcs, 1, 200);
    o.initial_gamma =
        g->number_or("initial_gamma_rad", o.initial_gamma, Range{0.0, constants::kPi, true, true});
  }
  if (auto s = read_cr3bp_case_solver(root, o.targeter)) {
    o.apse_tolerance_deg =
        s->number_or("apse_tolerance_deg", o.apse_tolerance_deg, Range{0.0, 1.0, true, true});
  }
  std::optional<DroContinuationOptions> co;
  if (auto c = root.child_opt("continuation")) {
    DroContinuationOptions d;
    if (c->has("isp_s")) d.isp_s = c->numbers("isp_s", Range::positive());
    d.thrust_milestone_n =
        c->number_or("thrust_milestone_N", d.thrust_milestone_n, Range::positive());
    d.thrust_floor_n = c->number_or("thrust_floor_N", d.thrust_floor_n, Range::positive());
    d.first_step = c->number_or("first_step", d.first_step, Range{0.0, 1.0, true, true});
    d.largest_step = c->number_or("largest_step", d.largest_step, Range{0.0, 1.0, true, true});
    d.smallest_step = c->number_or("smallest_step", d.smallest_step, Range{0.0, 1.0, true, true});
    d.max_iterations = c->integer_or("max_iterations", d.max_iterations, 1, 1000);
    d.split_fill = c->number_or("split_fill", d.split_fill, Range{0.0, 1.0, true, false});
    d.max_burn_turn_deg =
        c->number_or("max_burn_turn_deg", d.max_burn_turn_deg, Range{0.0, 180.0, true, false});
    d.min_burn_arc_hours =
        c->number_or("min_burn_arc_hours", d.min_burn_arc_hours, Range::positive());
    d.max_refinements = c->integer_or("max_refinements", d.max_refinements, 0, 100);
    d.keep_apse = c->boolean_or("keep_apse", d.keep_apse);
    d.velocity_design = c->boolean_or("velocity_design", d.velocity_design);
    d.burn_axes = c->string_or("burn_axes", "vnb", {"vnb", "model"}) == "vnb"
                      ? dynamics::ThrustAxes::Vnb
                      : dynamics::ThrustAxes::Model;
    d.max_members = c->integer_or("max_members", d.max_members, 1, 100000);
    d.max_patch_points = c->integer_or("max_patch_points", d.max_patch_points, 10, 100000);
    if (d.thrust_floor_n > d.thrust_milestone_n)
      c->fail("thrust_floor_N", fmt::format("must not exceed thrust_milestone_N ({:g} N), got {:g}",
                                            d.thrust_milestone_n, d.thrust_floor_n));
    if (d.thrust_milestone_n >= o.thrust_n)
      c->fail("thrust_milestone_N",
              fmt::format("must be below the vehicle's thrust_N ({:g} N), got {:g}", o.thrust_n,
                          d.thrust_milestone_n));
    if (d.smallest_step > d.first_step || d.first_step > d.largest_step)
      c->fail("first_step", "expected smallest_step <= first_step <= largest_step");
    for (std::size_t i = 0; i < d.isp_s.size(); ++i) {
      if (d.isp_s[i] <= (i == 0 ? o.isp_s : d.isp_s[i - 1]))
        c->fail("isp_s", fmt::format("must increase from the vehicle's isp_s ({:g} s), entry {} is "
                                     "{:g} s",
                                     o.isp_s, i, d.isp_s[i]));
    }
    co = d;
  }
  std::optional<DroOptimizationSpec> opt;
  if (auto op = root.child_opt("optimization")) {
    for (const char* key : {"min_lunar_altitude_km", "smoothing_mps"}) {
      if (op->has(key))
        op->fail(key,
                 "not used by case dro_mission (its flyby_altitude_km rows bound the flybys; its "
                 "burns are finite)");
    }
    DroOptimizationSpec d;
    if (op->has("objective")) (void)op->string("objective", {"propellant"});
    d.start = op->string_or("from", "mission", {"mission", "lowest_thrust"}) == "mission"
                  ? DroOptimizationStart::Mission
                  : DroOptimizationStart::LowestThrust;
    if (d.start == DroOptimizationStart::LowestThrust && !co)
      op->fail("from", "lowest_thrust needs a continuation block");
    d.hold_dro = op->boolean_or("hold_dro", d.hold_dro);
    d.hold_arrival_epoch = op->boolean_or("hold_arrival_epoch", d.hold_arrival_epoch);
    if (op->has("arrival_epoch_shift_s")) {
      d.arrival_epoch_shift_s = op->number("arrival_epoch_shift_s");
      if (!d.hold_arrival_epoch)
        op->fail("arrival_epoch_shift_s",
                 "needs hold_arrival_epoch: true (it sets the flight time of the fixed-time "
                 "problem)");
    }
    d.options = read_optimization(*op);
    d.options.objective = OptimizationObjective::Propellant;
    opt = d;
  }
  int samples = DroMissionSpec{}.samples_per_arc;
  if (auto out = root.child_opt("output"))
    samples = out->integer_or("samples_per_arc", samples, 2, 10000);
  try {
    validate(o);
  } catch (const InputError& e) {
    root.fail("mission", e.what());
  }
  return {o, co, opt, samples};
}

namespace {

std::unique_ptr<ProblemRun> load_dro_mission(const ScenarioNode& root, const Epoch& epoch) {
  auto s = parse_dro_mission(root, epoch);
  return std::make_unique<DroMissionRun>(std::move(s.options), std::move(s.continuation),
                                         std::move(s.optimization), s.samples_per_arc);
}

// ------------------------------------------------------------ case: trans_earth_injection
std::unique_ptr<ProblemRun> load_targeter(const ScenarioNode& root, const Epoch& epoch) {
  const std::string which =
      root.string("case", {"trans_earth_injection", "l1_l2_low_thrust", "custom", "dro_mission"});
  if (which == "l1_l2_low_thrust") return load_l1_l2_low_thrust(root, epoch);
  if (which == "dro_mission") return load_dro_mission(root, epoch);
  if (which == "custom") return load_custom(root, epoch);
  auto s = parse_trans_earth_injection(root, epoch);
  return std::make_unique<TargeterRun>(std::move(s.mission), s.samples_per_arc,
                                       std::move(s.ephemeris));
}

}  // namespace

TeiSpec parse_trans_earth_injection(const ScenarioNode& root, const Epoch& epoch) {
  TeiMission m;
  if (!root.has("epoch")) root.fail("epoch", "the two-level targeter needs an epoch");
  m.epoch = epoch;
  // Model.
  const auto model_node = root.child_opt("model");
  if (const auto& model = model_node) {
    m.central = parse_body(model->string_or("central_body", "moon", {"moon", "earth"}));
    m.sun = model->boolean_or("sun", true);
    model->accept({"ephemeris"});  // read below, once the maneuver times are known
    m.ephemeris_cache_step_s = read_cache_step(*model, m.ephemeris_cache_step_s);
    m.integrator.rel_tol =
        model->number_or("rel_tol", m.integrator.rel_tol, Range::closed(1e-15, 1e-3));
    m.integrator.abs_tol = model->number_or("abs_tol_m", m.integrator.abs_tol, Range::positive());
  }
  // Initial state (Moon-centred ICRF).
  const auto st = root.child("initial_state");
  (void)st.string("center", {"moon"});  // validated: states are Moon-centred
  read_inertial_frame(st);
  // Both read before the comma initializer starts: an InputError thrown between its terms
  // would unwind through an unfinished initializer (an assertion in Debug builds).
  const Vec3 r0 = vec_km(st, "position_km"), v0 = vec_km(st, "velocity_kmps");
  m.initial_state_moon << r0, v0;
  require_outside_body(st, "position_km", m.initial_state_moon.head<3>(), Body::Moon);
  if (auto v = root.child_opt("vehicle")) {
    m.initial_mass_kg = v->number_or("mass_kg", m.initial_mass_kg, Range::positive());
    m.isp_s = v->number_or("isp_s", m.isp_s, Range::non_negative());
  }
  // Maneuvers and guess generator.
  const auto man = root.child("maneuvers");
  (void)man.integer("count", 3, 3);  // validated: three maneuvers
  m.tei1_delay_s =
      60.0 * man.number_or("tei1_delay_min", m.tei1_delay_s / 60.0, Range::closed(1.0, 1e4));
  m.tei1_search_s =
      60.0 * man.number_or("tei1_search_min", m.tei1_search_s / 60.0, Range::closed(0.0, 1e4));
  m.intermediate_apoapsis_radius_m =
      1000.0 * man.number_or("intermediate_apoapsis_km", m.intermediate_apoapsis_radius_m / 1000.0,
                             Range::closed(2000.0, 60000.0));
  m.search_apoapsis = man.boolean_or("search_apoapsis", m.search_apoapsis);
  if (auto ret = root.child_opt("return")) {
    m.return_tof_s =
        86400.0 * ret->number_or("tof_days", m.return_tof_s / 86400.0, Range::closed(1.5, 10.0));
    m.departure_leg_s = 3600.0 * ret->number_or("departure_leg_h", m.departure_leg_s / 3600.0,
                                                Range::closed(1.0, 48.0));
  }
  if (auto pp = root.child_opt("patch_points")) {
    m.lunar_arc_points = pp->integer_or("lunar_arc", m.lunar_arc_points, 0, 20);
    m.departure_points = pp->integer_or("departure", m.departure_points, 0, 20);
    m.return_points = pp->integer_or("return", m.return_points, 1, 40);
  }
  // Finite burns, engines, engine out.
  if (auto bn = root.child_opt("burns")) {
    const auto eng = root.child("engines");
    auto engine = [&](const std::string& name) {
      const auto e = eng.child(name);
      TeiEngine te;
      te.name = name;
      te.thrust_n = e.number("thrust_N", Range::positive());
      te.isp_s = e.number("isp_s", Range::positive());
      te.g0_mps2 = e.number_or("g0_mps2", te.g0_mps2, Range::closed(9.0, 10.0));
      return te;
    };
    TeiFiniteBurns fb;
    const auto names = bn->strings("engines", eng.keys());
    if (names.size() != 3) {
      bn->fail("engines", fmt::format("give one engine per maneuver (TEI-1, TEI-2, TEI-3), got {}",
                                      names.size()));
    }
    for (std::size_t k = 0; k < 3; ++k) fb.engines[k] = engine(names[k]);
    // One axes name for all three burns, or a list of three (TEI-1, TEI-2, TEI-3).
    const auto axes_of = [](const std::string& a) {
      return a == "vnb" ? dynamics::ThrustAxes::Vnb : dynamics::ThrustAxes::Model;
    };
    if (bn->is_sequence("axes")) {
      const auto list = bn->strings("axes", {"inertial", "vnb"});
      if (list.size() != 3) {
        bn->fail("axes", fmt::format("give one axes name per maneuver (TEI-1, TEI-2, TEI-3) or "
                                     "one for all, got {}",
                                     list.size()));
      }
      for (std::size_t k = 0; k < 3; ++k) fb.axes[k] = axes_of(list[k]);
    } else {
      fb.axes.fill(axes_of(bn->string_or("axes", "inertial", {"inertial", "vnb"})));
    }
    fb.placement = bn->number_or("placement", fb.placement, Range::closed(0.0, 1.0));
    fb.margin_s = bn->number_or("margin_s", fb.margin_s, Range::closed(0.0, 3600.0));
    fb.continuation_steps = bn->integer_or("continuation_steps", fb.continuation_steps, 0, 100);
    if (fb.continuation_steps > 0) {
      fb.continuation_engine = engine(bn->string("continuation_from", eng.keys()));
    } else {
      bn->accept({"continuation_from"});
    }
    m.finite = fb;
    if (auto eo = root.child_opt("engine_out")) {
      const auto name = eo->string("engine", eng.keys());
      m.engine_out = TeiEngineOut{engine(name)};
    }
    for (const auto& k : eng.keys()) (void)engine(k);  // every engine is validated
  } else if (root.has("engine_out")) {
    root.fail("engine_out", "an engine-out re-plan needs finite burns (a `burns` block)");
  }
  m.reflight = root.boolean_or("reflight", m.reflight);
  // Constraints.
  const auto con = root.child("constraints");
  m.propellant_budget_kg =
      con.number_or("propellant_budget_kg", m.propellant_budget_kg, Range::non_negative());
  m.entry = read_entry_targets(con.child("entry_interface"));
  m.max_delta_v_sum_mps = 1000.0 * con.number_or("delta_v_sum_max_kmps",
                                                 m.max_delta_v_sum_mps / 1000.0, Range::positive());
  // Solver.
  auto& o = m.targeter;
  if (auto s = root.child_opt("solver")) {
    o.max_iterations = s->integer_or("max_iterations", o.max_iterations, 0, 10000);
    o.velocity_tolerance =
        s->number_or("velocity_tolerance_mps", o.velocity_tolerance, Range::positive());
    o.level1.position_tolerance =
        s->number_or("level1_position_tolerance_m", o.level1.position_tolerance, Range::positive());
    o.level1.max_iterations =
        s->integer_or("level1_max_iterations", o.level1.max_iterations, 1, 1000);
    o.level1.line_search = s->boolean_or("level1_line_search", o.level1.line_search);
    o.position_scale =
        1000.0 * s->number_or("position_scale_km", o.position_scale / 1000.0, Range::positive());
    o.time_scale = s->number_or("time_scale_s", o.time_scale, Range::positive());
    const bool lle = o.weighting == Level2Weighting::LocalLyapunov;
    o.weighting = s->string_or("weighting", lle ? "local_lyapunov" : "minimum_norm",
                               {"minimum_norm", "local_lyapunov"}) == "minimum_norm"
                      ? Level2Weighting::MinimumNorm
                      : Level2Weighting::LocalLyapunov;
    o.level2_line_search = s->boolean_or("level2_line_search", o.level2_line_search);
    o.max_position_step =
        1000.0 *
        s->number_or("max_position_step_km", o.max_position_step / 1000.0, Range::non_negative());
    o.max_time_step = s->number_or("max_time_step_s", o.max_time_step, Range::non_negative());
    o.max_backtracks = s->integer_or("max_backtracks", o.max_backtracks, 0, 100);
    o.stall_iterations = s->integer_or("stall_iterations", o.stall_iterations, 1, 1000);
  }
  if (auto op = root.child_opt("optimization")) {
    m.optimization = read_optimization(*op);
    // The impulsive optimization whose answer seeds the optimized finite stages: an
    // optimization block of its own (docs/methods-optimization.md, "Impulsive-optimum seed").
    if (auto sp = op->child_opt("impulsive_seed")) {
      if (!m.finite) {
        op->fail("impulsive_seed",
                 "an impulsive-optimum seed is for finite-burn chains (a `burns` block)");
      }
      m.impulsive_seed = read_optimization(*sp);
    }
  }
  int samples = TeiSpec{}.samples_per_arc;
  if (auto out = root.child_opt("output"))
    samples = out->integer_or("samples_per_arc", samples, 2, 10000);
  // The ephemeris must cover the departure search, the burns and the return.
  const double span_s = m.tei1_delay_s + m.tei1_search_s + 2.0 * m.return_tof_s + 2.0 * 86400.0;
  std::shared_ptr<const Ephemeris> eph = std::make_shared<AnalyticEphemeris>();
  if (model_node) eph = read_ephemeris(*model_node, m.epoch, span_s);
  return {std::move(m), samples, std::move(eph)};
}

KindHandler kind_two_level_targeter() {
  return {"two_level_targeter",
          "two-level targeter: three-burn trans-Earth injection from lunar orbit to "
          "entry-interface targets with a ΔV-sum limit, impulsive then (burns) finite burns and "
          "(engine_out) an engine-out re-plan; or (case l1_l2_low_thrust) the CR3BP low-thrust "
          "transfer between L1 and L2 Lyapunov orbits on thrust and coast arcs; or (case custom) a "
          "problem of your own: model, patch points, maneuvers and constraints by name",
          &load_targeter};
}

}  // namespace targetkit::io
