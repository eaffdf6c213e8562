#include "targetkit/targeting/optimization/tei_optimization.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/error.hpp"

namespace targetkit::targeting {

TeiOptimization optimize_tei(const TeiProblem& pb, const TeiStage& feasible,
                             const TrajectoryOptimizationOptions& options,
                             int primer_samples_per_arc) {
  if (feasible.solved.result.status != SolveStatus::Converged || !feasible.targeter) {
    throw InputError(fmt::format("TEI optimization: the {} stage did not converge ({})",
                                 feasible.name, feasible.solved.result.message));
  }
  TeiOptimization out;
  out.feasible_stage = feasible.name;
  out.optimization = optimize_trajectory(*feasible.targeter, feasible.solved.points, options);
  TeiStage& st = out.stage;
  st.name = "optimized";
  st.targeter = feasible.targeter;
  st.entry = feasible.entry;
  st.guess = feasible.solved.points;
  st.prefix = feasible.prefix;
  st.propellant_budget_kg = feasible.propellant_budget_kg;
  st.delta_v_sum_limit_mps = feasible.delta_v_sum_limit_mps;
  st.continuation_fraction = feasible.continuation_fraction;
  st.solved = out.optimization.solved;
  auto& res = st.solved.result;
  if (out.optimization.status != SolveStatus::Converged) return out;
  st.reflight = reflight_tei(pb, st, pb.source_ephemeris);
  const auto& f = *st.reflight;
  out.reflight_ok =
      std::abs(f.altitude_error_m) <= 10.0 && std::abs(f.longitude_error_deg) <= 1e-3 &&
      std::abs(f.azimuth_error_deg) <= 1e-3 && std::abs(f.flight_path_angle_error_deg) <= 1e-3;
  if (!out.reflight_ok) {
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
    out.primer = impulsive_primer(*pb.propagator, st.flown_points(), primer_samples_per_arc);
  }
  return out;
}

}  // namespace targetkit::targeting
