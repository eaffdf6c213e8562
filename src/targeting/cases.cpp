// The custom problem and the CR3BP cases in one call each (targeting/cases.hpp).
#include "targetkit/targeting/cases.hpp"

#include <fmt/format.h>

namespace targetkit::targeting {

CustomCase solve_custom_case(const CustomProblemSpec& spec, double epoch_tdb_s,
                             int samples_per_arc) {
  CustomCase c;
  c.solution = solve_custom_problem(spec);
  c.report = custom_problem_report(spec, c.solution, epoch_tdb_s, samples_per_arc);
  return c;
}

LowThrustCase solve_l1_l2_case(const LowThrustTransferOptions& o, int samples_per_arc,
                               const CaseProgress& progress) {
  LowThrustCase c;
  c.problem = build_l1_l2_transfer(o);
  const auto& g = c.problem.guess;
  if (progress) {
    const double l_km = o.system.length_m / 1000.0, v_mps = o.system.velocity_mps();
    const double days = o.system.time_s / 86400.0;
    progress(fmt::format(
        "guess: L1 Lyapunov C = {:.6f} (period {:.3f} d), L2 Lyapunov C = {:.6f} (period "
        "{:.3f} d); manifold cuts {:.1f} km, {:.3f} m/s apart; bridge of {} thrust arcs closed "
        "in {} Newton iterations",
        g.l1.jacobi, g.l1.period * days, g.l2.jacobi, g.l2.period * days, g.cut_position_gap * l_km,
        g.cut_velocity_gap * v_mps, o.bridge_arcs, g.bridge_iterations));
  }
  c.stages = solve_l1_l2_transfer(c.problem, progress);
  c.report = low_thrust_stage_report(c.problem, c.stages.back(), samples_per_arc);
  // York & Howell's re-flight criterion of every polished stage, as reported constraints.
  for (const auto& st : c.stages) {
    if (!st.polish.attempted) continue;
    ContinuousFlight unpolished;
    unpolished.max_position_gap = st.reflight_position_gap;
    unpolished.max_velocity_gap = st.reflight_velocity_gap;
    for (auto& r :
         reflight_records(st.polish, unpolished, o.polish.criterion, o.system.length_m / 1000.0,
                          o.system.velocity_mps(), st.name + "_")) {
      c.report.constraints.push_back(std::move(r));
    }
  }
  c.stage_paths.reserve(c.stages.size());
  for (const auto& st : c.stages) {
    c.stage_paths.push_back(low_thrust_stage_path(c.problem, st, samples_per_arc));
  }
  c.l1_orbit_path = low_thrust_orbit_path(c.problem, false);
  c.l2_orbit_path = low_thrust_orbit_path(c.problem, true);
  return c;
}

RotatingPath rotating_path(const ArcPropagator& propagator, const std::vector<PatchPoint>& points,
                           int samples_per_arc) {
  RotatingPath p;
  for (const auto& ps : sample_patch_points(propagator, points, samples_per_arc)) {
    p.x.push_back(ps.sample.x[0]);
    p.y.push_back(ps.sample.x[1]);
    p.thrusting.push_back(ps.sample.thrusting ? 1 : 0);
  }
  return p;
}

DroMissionCase solve_dro_mission_case(const DroMissionOptions& o,
                                      const std::optional<DroContinuationOptions>& co,
                                      int samples_per_arc, const CaseProgress& progress,
                                      const CaseProgress& status) {
  DroMissionCase c;
  c.reference = build_dro_reference(o);
  const DroImpulsiveReference& ref = c.reference;
  if (progress) {
    const double days = o.system.time_s / 86400.0;
    progress(fmt::format(
        "impulsive reference: DRO x0 {:.1f} km beyond the Moon (period {:.3f} d); DRI at phase "
        "{:.4f} ({} of {} phases feasible); outbound {:.3f} d, OPF -> DRI {:.3f} d, DRO coast "
        "{:.3f} d",
        o.dro_x_km, ref.dro.period * days, ref.dri_phase, ref.phases_feasible, o.dri_phases,
        ref.outbound_time * days, ref.transfer_time * days, ref.dro_coast_time * days));
  }
  c.impulsive = solve_custom_problem(ref.spec);
  for (const auto& [t, x] : c.impulsive.propagator->sample(0.0, ref.dro.x0, ref.dro.period, 200)) {
    (void)t;
    c.dro_path.x.push_back(x[0]);
    c.dro_path.y.push_back(x[1]);
  }
  c.impulsive_path =
      rotating_path(*c.impulsive.propagator, c.impulsive.solved.points, samples_per_arc);
  if (c.impulsive.solved.result.status != SolveStatus::Converged) {
    c.impulsive_report =
        custom_problem_report(ref.spec, c.impulsive, o.epoch_tdb_s, samples_per_arc);
    return c;
  }
  c.finite_problem = dro_finite_burn_problem(o, ref.spec, c.impulsive.solved.points, ref.events);
  c.finite_guess_gap = patch_point_discontinuity(*c.impulsive.propagator, c.finite_problem.points);
  c.finite = solve_custom_problem(c.finite_problem);
  c.finite_report =
      custom_problem_report(c.finite_problem, c.finite, o.epoch_tdb_s, samples_per_arc);
  if (c.finite.polish.attempted) {
    for (auto& r : reflight_records(c.finite.polish, c.finite.reflight, o.polish.criterion,
                                    o.system.length_m / 1000.0, o.system.velocity_mps())) {
      c.finite_report.constraints.push_back(std::move(r));
    }
  }
  c.finite_path = rotating_path(*c.finite.propagator, c.finite.solved.points, samples_per_arc);
  if (co && c.finite.solved.result.status == SolveStatus::Converged) {
    c.continuation = continue_dro_mission(o, c.finite_problem, c.finite.solved.points, *co, status);
    const auto propagator = make_custom_targeter(c.continuation->problem).propagator_ptr();
    c.member_paths.reserve(c.continuation->members.size());
    for (const auto& m : c.continuation->members) {
      c.member_paths.push_back(rotating_path(*propagator, m.points, samples_per_arc));
    }
  }
  return c;
}

}  // namespace targetkit::targeting
