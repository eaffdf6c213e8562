// The DRO mission optimized on its own discretization
// (targeting/optimization/dro_optimization.hpp).
#include "targetkit/targeting/optimization/dro_optimization.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <optional>
#include <utility>

#include "targetkit/core/error.hpp"
#include "targetkit/core/result.hpp"

namespace targetkit::targeting {

TrajectoryOptimizationOptions dro_nondimensional_options(const DroMissionOptions& m,
                                                         const TrajectoryOptimizationOptions& si) {
  if (!si.smoothing.empty()) {
    throw InputError(
        "DRO mission optimization: smoothing applies to impulsive maneuvers; the mission's "
        "burns are finite");
  }
  TrajectoryOptimizationOptions o = si;
  o.objective = OptimizationObjective::Propellant;
  o.position_scale = si.position_scale / m.system.length_m;
  o.level1_position_tolerance = si.level1_position_tolerance / m.system.length_m;
  o.time_scale = si.time_scale / m.system.time_s;
  o.epoch_separation = si.epoch_separation / m.system.time_s;
  o.dual_tolerance = si.dual_tolerance / m.mass_kg;
  o.hessian_initial_value = si.hessian_initial_value / m.mass_kg;
  return o;
}

int hold_dro_coast(std::vector<PatchPoint>& points) {
  int held = 0;
  for (auto& p : points) {
    if (p.name == "DRI" || p.name == "DRD") {
      p.free_epoch = false;  // the DRO stay: arrival and departure epochs
      continue;
    }
    if (p.name.rfind("dro-", 0) != 0) continue;
    p.free_position = {false, false, false};
    p.free_epoch = false;
    ++held;
  }
  return held;
}

namespace {

std::vector<DroBurnFigures> burn_figures(const DroMissionOptions& o,
                                         const std::vector<PatchPoint>& points, double* total_dv) {
  std::vector<DroBurnFigures> out;
  const double v = o.system.velocity_mps();
  *total_dv = 0.0;
  for (const auto& p : points) {
    if (!p.burn) continue;
    DroBurnFigures b;
    b.name = p.name;
    b.start_days = p.t * o.system.time_s / 86400.0;
    b.duration_s = p.burn->duration * o.system.time_s;
    b.delta_v_mps = p.burn->delta_v(p.mass) * v;
    b.propellant_kg = p.burn->propellant() * o.mass_kg;
    *total_dv += b.delta_v_mps;
    out.push_back(std::move(b));
  }
  return out;
}

double propellant_kg(const DroMissionOptions& o, const std::vector<PatchPoint>& points) {
  return points.empty() ? 0.0 : PropellantBudget::used(points) * o.mass_kg;
}

// The envelope theorem at a fixed-time optimum: the NLP with the arrival epoch free again,
// evaluated at the answer, and ∂L/∂t_arrival = ∂f/∂t + λᵀ ∂g/∂t with the optimum's
// multipliers (the rows are the same with the epoch held or free). In the NLP's units (of the
// initial mass per variable unit), converted to kg per hour. Empty if the rows differ.
std::optional<double> arrival_sensitivity(const DroMissionOptions& o,
                                          const TwoLevelTargeter& targeter,
                                          std::vector<PatchPoint> answer,
                                          const TrajectoryOptimizationOptions& nd,
                                          const TrajectoryOptimizationResult& opt) {
  if (answer.empty()) return std::nullopt;
  const int last = static_cast<int>(answer.size()) - 1;
  answer.back().free_epoch = true;
  const TargeterNlp nlp(targeter, std::move(answer), nd);
  const int j = nlp.epoch_variable(last);
  if (j < 0 || static_cast<std::size_t>(nlp.constraints()) != opt.multipliers.size()) {
    return std::nullopt;
  }
  const auto& e = nlp.evaluate(nlp.start());
  if (!e.ok) return std::nullopt;
  const Eigen::Map<const VecX> lambda(opt.multipliers.data(),
                                      static_cast<Eigen::Index>(opt.multipliers.size()));
  const double per_unit = e.gradient[j] + e.jacobian.col(j).dot(lambda);
  const double unit_s = nlp.variable_scales()[j] * o.system.time_s;
  return per_unit * o.mass_kg / unit_s * 3600.0;
}

}  // namespace

DroOptimization optimize_dro_mission(const DroMissionOptions& o, const DroMissionCase& c,
                                     const DroOptimizationSpec& spec, int samples_per_arc) {
  DroOptimization out;
  out.start = spec.start;
  if (spec.start == DroOptimizationStart::Mission) {
    if (c.finite.solved.result.status != SolveStatus::Converged) {
      throw InputError("DRO mission optimization: the finite-burn mission did not converge (" +
                       c.finite.solved.result.message + ")");
    }
    out.problem = c.finite_problem;
    out.problem.points = c.finite.solved.points;
    out.thrust_n = o.thrust_n;
    out.isp_s = o.isp_s;
  } else {
    if (!c.continuation || c.continuation->members.size() < 2) {
      throw InputError(
          "DRO mission optimization: `start: lowest_thrust` needs a continuation with at least "
          "one member below the mission's thrust");
    }
    const DroFamilyMember& last = c.continuation->members.back();
    out.problem = c.continuation->problem;
    out.problem.points = last.points;
    // The continuation's members are not re-flown; the optimum is, as the mission.
    out.problem.polish = c.finite_problem.polish;
    out.problem.targeter = c.finite_problem.targeter;
    out.thrust_n = last.thrust_n;
    out.isp_s = last.isp_s;
  }
  // The freedoms of the mission's own problem (only the flags are used), for the re-solve and
  // polish of the answer.
  const std::vector<PatchPoint> unheld = out.problem.points;
  if (spec.hold_dro) out.held_dro_points = hold_dro_coast(out.problem.points);
  if (spec.hold_arrival_epoch) out.problem.points.back().free_epoch = false;
  if (spec.arrival_epoch_shift_s != 0.0) {
    if (!spec.hold_arrival_epoch) {
      throw InputError(
          "DRO mission optimization: arrival_epoch_shift_s needs hold_arrival_epoch: true (it "
          "sets the flight time of the fixed-time problem)");
    }
    if (!std::isfinite(spec.arrival_epoch_shift_s)) {
      throw InputError("DRO mission optimization: arrival_epoch_shift_s must be finite");
    }
    // The start at the new arrival, re-converged with the same points held (the held DRO stays
    // where it was), so that only the flight time differs. The shift is spread over the points
    // after the last held epoch before the arrival, each moved in proportion to its time from
    // that epoch (moving the arrival alone, 6 h on the 49.71 N member, left a Level II update
    // that reordered the epochs).
    out.unshifted_propellant_kg = propellant_kg(o, out.problem.points);
    out.arrival_epoch_shift_s = spec.arrival_epoch_shift_s;
    std::vector<PatchPoint> moved = out.problem.points;
    std::size_t anchor = 0;
    for (std::size_t k = 1; k + 1 < moved.size(); ++k) {
      if (!moved[k].free_epoch) anchor = k;
    }
    const double t0 = moved[anchor].t, span = moved.back().t - t0;
    const double stretch = 1.0 + spec.arrival_epoch_shift_s / o.system.time_s / span;
    if (!(span > 0.0) || !(stretch > 0.0)) {
      throw InputError(fmt::format(
          "DRO mission optimization: arrival_epoch_shift_s {:g} s moves the arrival before "
          "{}, {:g} s ahead of it (the point the shift is spread from)",
          spec.arrival_epoch_shift_s, moved[anchor].name, span * o.system.time_s));
    }
    for (std::size_t k = anchor + 1; k < moved.size(); ++k) {
      moved[k].t = t0 + (moved[k].t - t0) * stretch;
    }
    const TargeterResult r = make_custom_targeter(out.problem).solve(std::move(moved));
    if (r.result.status != SolveStatus::Converged) {
      throw NumericalError(fmt::format(
          "DRO mission optimization: the start with its arrival moved by {:g} h did not "
          "re-converge: {}",
          spec.arrival_epoch_shift_s / 3600.0, r.result.message));
    }
    out.shift_iterations = r.result.iterations;
    out.problem.points = r.points;
  }
  const TrajectoryOptimizationOptions nd = dro_nondimensional_options(o, spec.options);
  const TwoLevelTargeter targeter = make_custom_targeter(out.problem);
  out.optimization = optimize_trajectory(targeter, out.problem.points, nd);
  auto& opt = out.optimization;
  opt.objective_name = "propellant_kg";
  opt.objective *= o.mass_kg;
  opt.objective_start *= o.mass_kg;
  opt.dual_infeasibility *= o.mass_kg;
  opt.ipopt_dual_infeasibility *= o.mass_kg;
  opt.complementarity *= o.mass_kg;
  for (auto& s : opt.stages) {
    s.objective *= o.mass_kg;
    s.dual_infeasibility *= o.mass_kg;
  }
  if (opt.status == SolveStatus::Converged) {
    opt.message = fmt::format(
        "optimized in {}: propellant {:.3f} -> {:.3f} kg, dual infeasibility "
        "{:.2e} kg per variable unit{}, constraint violation {:.2e} of the tolerances",
        count_text(opt.iterations, "Ipopt iteration"), opt.objective_start, opt.objective,
        opt.dual_infeasibility, least_squares_note(opt), opt.constraint_violation);
    opt.solved.result.message = opt.message;
  } else if (!opt.solved.points.empty() && opt.ipopt_status != "Solve_Succeeded") {
    // Ipopt's own failure: the solve's message gives the certificates in the NLP's units (of
    // the initial mass); in kg here, as the block.
    opt.message = fmt::format(
        "optimization did not converge: Ipopt {} after {}: propellant {:.3f} -> "
        "{:.3f} kg, dual infeasibility {:.2e} kg per variable unit, constraint violation {:.2e} "
        "of the tolerances{}",
        opt.ipopt_status, count_text(opt.iterations, "iteration"), opt.objective_start,
        opt.objective, opt.dual_infeasibility, opt.constraint_violation,
        opt.last_accepted_iterate ? "; Ipopt's last accepted iterate is reported" : "");
    opt.solved.result.message = opt.message;
  }
  if (spec.hold_arrival_epoch && opt.status == SolveStatus::Converged) {
    try {
      out.arrival_sensitivity_kg_per_h =
          arrival_sensitivity(o, targeter, opt.solved.points, nd, opt);
    } catch (const Error&) {
      // Level I fails at the answer with the arrival free: no sensitivity to report.
    }
  }
  out.feasible_propellant_kg = propellant_kg(o, out.problem.points);
  out.feasible_burns = burn_figures(o, out.problem.points, &out.feasible_delta_v_mps);
  out.feasible_altitudes = dro_min_altitudes(o, targeter.propagator(), out.problem.points);
  if (opt.solved.points.empty()) {
    // No point to report: the feasible mission's report with the optimizer's status.
    out.report = c.finite_report;
    out.report.status =
        opt.status == SolveStatus::Converged ? SolveStatus::NotConverged : opt.status;
    out.report.message = opt.message;
    return out;
  }
  out.optimal_propellant_kg = propellant_kg(o, opt.solved.points);
  out.optimal_burns = burn_figures(o, opt.solved.points, &out.optimal_delta_v_mps);
  out.optimal_altitudes = dro_min_altitudes(o, targeter.propagator(), opt.solved.points);
  out.optimal_path = rotating_path(targeter.propagator(), opt.solved.points, samples_per_arc);
  // The answer re-solved (no iteration expected), re-flown and polished like the mission.
  // On the mission's own problem (the DRO points free again): the polish closes the re-flight by
  // moving the points within its tighter tolerances, which the held points would not allow.
  CustomProblemSpec answer = out.problem;
  answer.points = opt.solved.points;
  for (std::size_t k = 0; k < answer.points.size() && k < unheld.size(); ++k) {
    answer.points[k].free_position = unheld[k].free_position;
    answer.points[k].free_epoch = unheld[k].free_epoch;
  }
  out.optimal = solve_custom_problem(answer);
  out.report = custom_problem_report(answer, out.optimal, o.epoch_tdb_s, samples_per_arc);
  const auto& pl = out.optimal.polish;
  if (pl.attempted) {
    out.polished_propellant_kg = propellant_kg(o, pl.solved.points);
    for (auto& r : reflight_records(pl, out.optimal.reflight, o.polish.criterion,
                                    o.system.length_m / 1000.0, o.system.velocity_mps())) {
      out.report.constraints.push_back(std::move(r));
    }
  }
  auto& res = out.report;
  res.iterations = opt.iterations;
  res.history = opt.solved.result.history;
  for (auto& h : res.history) {
    for (auto& [key, value] : h.values) {
      if (key == "objective") value *= o.mass_kg;  // kg, as the block's objective
    }
  }
  std::vector<std::string> failed;
  for (const auto& r : res.constraints) {
    if (!r.satisfied) failed.push_back(r.name);
  }
  if (opt.status != SolveStatus::Converged) {
    res.status = opt.status;
    res.message = opt.message;
  } else if (out.optimal.solved.result.status != SolveStatus::Converged || !failed.empty()) {
    res.status = SolveStatus::ConstraintsNotMet;
    res.message = fmt::format("{}; but {}", opt.message,
                              failed.empty() ? "the targeter's re-solve of the answer failed: " +
                                                   out.optimal.solved.result.message
                                             : fmt::format("not met: {}", fmt::join(failed, ", ")));
  } else {
    res.status = SolveStatus::Converged;
    res.message = opt.message;
  }
  return out;
}

DroMissionOptimalCase solve_dro_mission_optimal_case(
    const DroMissionOptions& options, const std::optional<DroContinuationOptions>& continuation,
    const std::optional<DroOptimizationSpec>& optimization, int samples_per_arc,
    const CaseProgress& progress, const CaseProgress& status) {
  DroMissionOptimalCase out;
  out.mission = solve_dro_mission_case(options, continuation, samples_per_arc, progress, status);
  if (!optimization) return out;
  const DroMissionCase& c = out.mission;
  const bool ready = optimization->start == DroOptimizationStart::Mission
                         ? c.finite.solved.result.status == SolveStatus::Converged
                         : c.continuation && c.continuation->members.size() >= 2;
  if (!ready) return out;  // the unconverged mission's own status stands
  out.optimization = optimize_dro_mission(options, c, *optimization, samples_per_arc);
  if (progress) progress("optimization: " + out.optimization->report.message);
  return out;
}

}  // namespace targetkit::targeting
