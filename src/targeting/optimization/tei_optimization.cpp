#include "targetkit/targeting/optimization/tei_optimization.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/targeting/constraints.hpp"

namespace targetkit::targeting {

namespace {
// Radius of the Moon's sphere of influence with respect to the Earth (Laplace) [m].
constexpr double kLunarSphereOfInfluence = 66.1e6;
}  // namespace

std::shared_ptr<TwoLevelTargeter> tei_optimization_targeter(
    const TeiProblem& problem, const TeiStage& stage,
    const TrajectoryOptimizationOptions& options) {
  if (!stage.targeter) throw InputError("TEI optimization: the stage has no targeter");
  const auto& pts = stage.solved.points;
  auto targeter = std::make_shared<TwoLevelTargeter>(stage.targeter->propagator_ptr(),
                                                     stage.targeter->options());
  for (const auto& c : stage.targeter->constraints()) targeter->add_constraint(c);
  const double r_min = constants::kMoonMeanRadius + options.min_lunar_altitude;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto& p = pts[k];
    if (!p.free_position[0] && !p.free_position[1] && !p.free_position[2]) continue;
    if ((p.r - problem.moon.state_at(p.t).head<3>()).norm() > kLunarSphereOfInfluence) continue;
    // Row F = (ρ² - r_min² - ψ²) / (2 r_min²); tolerance 1 m of distance.
    targeter->add_constraint(std::make_shared<ArcMinimumAltitude>(
        static_cast<int>(k), stage.targeter->propagator_ptr(), problem.moon, "moon",
        constants::kMoonMeanRadius, options.min_lunar_altitude, r_min, 1.0 / r_min));
  }
  return targeter;
}

TeiOptimization optimize_tei(const TeiProblem& problem, const TeiStage& feasible,
                             const TrajectoryOptimizationOptions& options,
                             int primer_samples_per_arc) {
  if (feasible.solved.result.status != SolveStatus::Converged || !feasible.targeter) {
    throw InputError(fmt::format("TEI optimization: the {} stage did not converge ({})",
                                 feasible.name, feasible.solved.result.message));
  }
  TeiOptimization out;
  out.feasible_stage = feasible.name;
  const auto& pts = feasible.solved.points;
  const auto targeter = tei_optimization_targeter(problem, feasible, options);
  out.optimization = optimize_trajectory(*targeter, pts, options);
  TeiStage& st = out.stage;
  st.name = "optimized";
  st.targeter = targeter;
  st.entry = feasible.entry;
  st.guess = feasible.solved.points;
  st.prefix = feasible.prefix;
  st.propellant_budget_kg = feasible.propellant_budget_kg;
  st.delta_v_sum_limit_mps = feasible.delta_v_sum_limit_mps;
  st.continuation_fraction = feasible.continuation_fraction;
  st.solved = out.optimization.solved;
  auto& res = st.solved.result;
  // The last iterate is re-flown and certified too (what it lacks is then visible), but only a
  // converged optimization has its status changed by the re-flight.
  if (st.solved.points.empty()) return out;
  const bool converged = out.optimization.status == SolveStatus::Converged;
  try {
    st.reflight = reflight_tei(problem, st, problem.source_ephemeris, true);
  } catch (const NumericalError& e) {
    if (converged) {
      res.status = SolveStatus::ConstraintsNotMet;
      res.message = fmt::format("{}; but the re-flight failed: {}", res.message, e.what());
      out.optimization.status = res.status;
      out.optimization.message = res.message;
    }
    return out;
  }
  const auto& f = *st.reflight;
  out.reflight_ok =
      std::abs(f.altitude_error_m) <= 10.0 && std::abs(f.longitude_error_deg) <= 1e-3 &&
      std::abs(f.azimuth_error_deg) <= 1e-3 && std::abs(f.flight_path_angle_error_deg) <= 1e-3;
  // Between patch points the arcs may dip below the rows at the points: 10 m of slack.
  out.altitude_ok = f.min_moon_altitude_m >= options.min_lunar_altitude - 10.0;
  if (converged && !out.altitude_ok) {
    res.status = SolveStatus::ConstraintsNotMet;
    res.message = fmt::format(
        "{}; but the re-flight passes {:.3f} km above the Moon at t = {:.1f} s, below the "
        "{:.3f} km limit",
        res.message, f.min_moon_altitude_m / 1e3, f.min_moon_altitude_t,
        options.min_lunar_altitude / 1e3);
    out.optimization.status = res.status;
    out.optimization.message = res.message;
  }
  if (converged && !out.reflight_ok) {
    res.status = SolveStatus::ConstraintsNotMet;
    res.message = fmt::format(
        "{}; but the re-flight misses the entry targets (altitude {:+.3f} m, longitude {:+.2e} "
        "deg, azimuth {:+.2e} deg, fpa {:+.2e} deg; limits 10 m, 1e-3 deg)",
        res.message, f.altitude_error_m, f.longitude_error_deg, f.azimuth_error_deg,
        f.flight_path_angle_error_deg);
    out.optimization.status = res.status;
    out.optimization.message = res.message;
  }
  bool impulsive = true;
  for (const auto& p : st.solved.points) impulsive = impulsive && !p.burn;
  if (impulsive) {
    try {
      out.primer = impulsive_primer(*problem.propagator, st.flown_points(), primer_samples_per_arc);
    } catch (const Error&) {
      if (converged) throw;  // a converged impulsive plan always has its primer
    }
  }
  return out;
}

}  // namespace targetkit::targeting
