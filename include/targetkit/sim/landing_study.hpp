#pragma once
/// @file The closed-loop landing runs as the problem kinds report them: one entry per kind that
/// flies everything its report needs (the flight, the guidance's first-call optimum, the flight
/// without the divert, the dispersed runs kept for plots), so that the io layer only renders.
#include <cstddef>
#include <optional>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/descent/solution.hpp"
#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/monte_carlo.hpp"

namespace targetkit::sim {

/// The guidance's own flat-model optimum of a flight's first recorded call: the
/// constant-acceleration problem (a_T = config.accel) from the call's guidance-frame state and
/// eq 109 gravity to the primary target, solved by descent::solve_constant_acceleration (its
/// default options). Empty when nothing was recorded, the first call failed, or the solve is
/// infeasible.
std::optional<descent::DescentSolution> first_call_optimum(const LandingResult& flight,
                                                           const LandingConfig& config);

/// What the landing_simulation kind reports.
struct LandingStudy {
  LandingResult flight;  ///< the flight of `config` (recorded when config.sample_interval_s > 0)
  std::optional<descent::DescentSolution> first_call;  ///< first_call_optimum(flight, config)
  /// config.divert set: the same flight without the divert (nothing recorded).
  std::optional<LandingOutcome> primary_nominal;
};
/// @throws as simulate_landing
LandingStudy study_landing(const LandingConfig& config, const GuidanceLaw& guidance);

/// What the landing_monte_carlo kind reports.
struct MonteCarloStudy {
  LandingResult nominal;  ///< the undispersed flight (recorded as config says)
  std::optional<descent::DescentSolution> first_call;  ///< first_call_optimum(nominal, config)
  MonteCarloResult campaign;                           ///< run_monte_carlo(config, ...)
  /// config.divert set: the nominal flight without the divert, recorded as config says.
  std::optional<LandingResult> primary_nominal;
  /// The first `plot_runs` dispersed runs (index order) flown again with recording, for plots.
  std::vector<LandingResult> plotted;
};
/// @throws as run_monte_carlo
MonteCarloStudy study_monte_carlo(const LandingConfig& config, const GuidanceLaw& guidance,
                                  const MonteCarloOptions& options, std::size_t plot_runs);

/// The touchdown acceptance and the vehicle figures of a landing kind's report.
struct LandingReportOptions {
  double position_tolerance_m = MonteCarloOptions{}.position_tolerance_m;
  double velocity_tolerance_mps = MonteCarloOptions{}.velocity_tolerance_mps;
  /// Propellant of the maneuver record by the rocket equation (propellant_kg); 0: not reported.
  double initial_mass_kg = 0.0;
  double isp_s = 0.0;
};

/// The landing_simulation kind's result (its message is the caller's): status converged for a
/// completed flight, infeasible when the guidance failed, not converged otherwise; the flight's
/// samples as the trajectory (columns landing_sample_columns() and `run` = -1); the final
/// position and velocity errors as upper-bound constraints; the descent as one maneuver.
SolveResult landing_report(const LandingStudy& study, const LandingReportOptions& options);

/// The landing_monte_carlo kind's result (its message is the caller's): converged when every
/// run and the nominal flight completed; trajectory rows of the nominal flight (run -1), the
/// flight without the divert (-2) and the plotted runs (0, 1, ...); the nominal flight's final
/// errors and runs_within_tolerance (all runs) as constraints; the nominal descent as the
/// maneuver "powered descent (nominal run)".
SolveResult monte_carlo_report(const MonteCarloStudy& study, const LandingReportOptions& options);

}  // namespace targetkit::sim
