#include "targetkit/targeting/reflight_polish.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/error.hpp"

namespace targetkit::targeting {

bool reflight_closes(const ContinuousFlight& flight, const ReflightCriterion& criterion) {
  return flight.max_position_gap <= criterion.position &&
         flight.max_velocity_gap <= criterion.velocity;
}

PolishResult polish_until_reflight_closes(const PolishTargeterFactory& make_targeter,
                                          const std::vector<PatchPoint>& converged,
                                          const PolishOptions& options) {
  PolishResult out;
  if (!options.enabled) return out;
  if (options.tolerances.empty()) throw InputError("re-flight polish: no tolerances given");
  for (const double tol : options.tolerances) {
    if (!(tol > 0.0) || !std::isfinite(tol)) {
      throw InputError(fmt::format("re-flight polish: tolerances must be > 0, got {}", tol));
    }
  }
  out.attempted = true;
  std::vector<PatchPoint> start = converged;
  for (const double tol : options.tolerances) {
    const TwoLevelTargeter tlt = make_targeter(options.integrator, tol);
    TargeterResult s = tlt.solve(start);
    PolishStep step;
    step.tolerance = tol;
    step.status = s.result.status;
    step.iterations = s.result.iterations;
    step.message = s.result.message;
    out.iterations += s.result.iterations;
    if (s.result.status != SolveStatus::Converged) {
      out.steps.push_back(step);
      break;
    }
    ContinuousFlight f = fly_continuously(*tlt.propagator_ptr(), s.points);
    step.reflight_position_gap = f.max_position_gap;
    step.reflight_velocity_gap = f.max_velocity_gap;
    out.steps.push_back(step);
    start = s.points;
    out.solved = std::move(s);
    out.reflight = std::move(f);
    out.propagator = tlt.propagator_ptr();
    out.closes = reflight_closes(out.reflight, options.criterion);
    if (out.closes) break;
  }
  return out;
}

std::vector<ConstraintRecord> reflight_records(const PolishResult& polish,
                                               const ContinuousFlight& unpolished,
                                               const ReflightCriterion& criterion, double length_km,
                                               double velocity_mps, const std::string& prefix) {
  const bool polished = !polish.solved.points.empty();
  const ContinuousFlight& f = polished ? polish.reflight : unpolished;
  // Without a polished answer the unpolished one is reported, and judged by the same criterion
  // (a polish that stalls at its first tolerance does not undo a flight that already closes).
  const bool closes = polished ? polish.closes : reflight_closes(unpolished, criterion);
  return {{prefix + "reflight_position_gap_km", f.max_position_gap * length_km,
           criterion.position * length_km, 0.0, closes, "upper_bound"},
          {prefix + "reflight_velocity_gap_mps", f.max_velocity_gap * velocity_mps,
           criterion.velocity * velocity_mps, 0.0, closes, "upper_bound"}};
}

}  // namespace targetkit::targeting
