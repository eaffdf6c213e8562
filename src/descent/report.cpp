// The powered_descent kind's result values (descent/report.hpp).
#include "targetkit/descent/report.hpp"

#include <fmt/format.h>

#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/flight_angles.hpp"

namespace targetkit::descent {

ManeuverRecord descent_maneuver(const DescentManeuverFigures& figures) {
  const auto [time_of_flight_s, performance_index_mps, propellant_kg] = figures;
  ManeuverRecord m;
  m.name = "powered descent";
  m.start_epoch = Epoch::from_tdb_seconds(0.0);
  m.duration_s = time_of_flight_s;
  m.dv_mps = performance_index_mps;
  m.dv_frame = "none";
  m.propellant_kg = propellant_kg;
  return m;
}

PoweredDescentReport solve_powered_descent(const DescentProblem& problem, int samples) {
  PoweredDescentReport out;
  out.solution = solve_constant_acceleration(problem);
  const DescentSolution& sol = out.solution;
  auto& r = out.result;
  if (!sol.ok()) {
    r.status = SolveStatus::Infeasible;
    r.message = fmt::format("infeasible: {}", to_string(sol.reason));
    return out;
  }
  r.status = SolveStatus::Converged;
  r.iterations = sol.function_evaluations + sol.dual_iterations;
  r.message = fmt::format(
      "constant thrust acceleration {} m/s^2: time of flight {:.4f} s, "
      "performance index {:.4f} m/s{}",
      problem.accel.max, sol.time_of_flight, sol.performance_index,
      sol.passes_below_surface ? " (the arc passes below the surface)" : "");
  r.trajectory.columns = flat_sample_columns();
  for (const auto& smp : flat_samples(sol, samples)) r.trajectory.rows.push_back(to_row(smp));
  out.final_state = sol.state_at(sol.time_of_flight);
  r.constraints.push_back({"final_position_miss_m", sol.position_miss, 0.0, 1e-3,
                           sol.position_miss <= 1e-3, "upper_bound"});
  r.constraints.push_back({"final_velocity_miss_mps", sol.velocity_miss, 0.0, 1e-5,
                           sol.velocity_miss <= 1e-5, "upper_bound"});
  // The optimum of the flat problem may dip below the surface on its way (a trajectory no
  // vehicle can fly): the lowest Z of the arc against the surface.
  r.constraints.push_back(
      {"minimum_z_m", sol.min_z, problem.surface_z, 0.0, !sol.passes_below_surface, "lower_bound"});
  r.maneuvers.push_back(descent_maneuver({.time_of_flight_s = sol.time_of_flight,
                                          .performance_index_mps = sol.performance_index,
                                          .propellant_kg = 0.0}));
  return out;
}

}  // namespace targetkit::descent
