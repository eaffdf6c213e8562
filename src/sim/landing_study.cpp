#include "targetkit/sim/landing_study.hpp"

#include <algorithm>

#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/report.hpp"

namespace targetkit::sim {

std::optional<descent::DescentSolution> first_call_optimum(const LandingResult& flight,
                                                           const LandingConfig& config) {
  if (flight.calls.empty() || !flight.calls.front().ok) return std::nullopt;
  const GuidanceCallRecord& k = flight.calls.front();
  descent::DescentProblem p;
  p.position = k.position;
  p.velocity = k.velocity;
  p.target_position = Vec3(0.0, 0.0, config.primary.altitude_m);
  p.target_velocity = Vec3(0.0, 0.0, config.primary.altitude_rate_mps);
  p.gravity = k.gravity;
  p.accel = config.accel;
  descent::DescentSolution s = descent::solve_constant_acceleration(p);
  if (!s.ok()) return std::nullopt;
  return s;
}

LandingStudy study_landing(const LandingConfig& config, const GuidanceLaw& guidance) {
  LandingStudy st;
  st.flight = simulate_landing(config, guidance);
  st.first_call = first_call_optimum(st.flight, config);
  if (config.divert) {
    LandingConfig pc = config;
    pc.divert.reset();
    pc.sample_interval_s = 0.0;
    st.primary_nominal = simulate_landing(pc, guidance).outcome;
  }
  return st;
}

MonteCarloStudy study_monte_carlo(const LandingConfig& config, const GuidanceLaw& guidance,
                                  const MonteCarloOptions& options, std::size_t plot_runs) {
  MonteCarloStudy st;
  st.nominal = simulate_landing(config, guidance);
  st.campaign = run_monte_carlo(config, guidance, options);
  if (config.divert) {
    LandingConfig pc = config;
    pc.divert.reset();
    st.primary_nominal = simulate_landing(pc, guidance);
  }
  const std::size_t n = std::min(plot_runs, st.campaign.runs.size());
  st.plotted.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    st.plotted.push_back(simulate_landing(config, st.campaign.runs[i].initial, guidance));
  }
  st.first_call = first_call_optimum(st.nominal, config);
  return st;
}

namespace {

void append_samples(TrajectoryTable& t, const LandingResult& r, double run) {
  if (t.columns.empty()) {
    t.columns = landing_sample_columns();
    t.columns.emplace_back("run");
  }
  for (const auto& s : r.trajectory) {
    auto row = to_row(s);
    row.push_back(run);
    t.rows.push_back(std::move(row));
  }
}

void append_final_errors(SolveResult& r, const LandingOutcome& o, const LandingReportOptions& opt) {
  r.constraints.push_back({"final_position_error_m", o.final.position_error_m, 0.0,
                           opt.position_tolerance_m,
                           o.final.position_error_m <= opt.position_tolerance_m, "upper_bound"});
  r.constraints.push_back(
      {"final_velocity_error_mps", o.final.velocity_error_mps, 0.0, opt.velocity_tolerance_mps,
       o.final.velocity_error_mps <= opt.velocity_tolerance_mps, "upper_bound"});
}

ManeuverRecord descent_of(const LandingOutcome& o, const LandingReportOptions& opt) {
  const double propellant =
      opt.initial_mass_kg > 0.0 && opt.isp_s > 0.0
          ? propellant_kg(o.performance_index_mps, opt.initial_mass_kg, opt.isp_s)
          : 0.0;
  return descent::descent_maneuver({.time_of_flight_s = o.time_of_flight_s,
                                    .performance_index_mps = o.performance_index_mps,
                                    .propellant_kg = propellant});
}

}  // namespace

SolveResult landing_report(const LandingStudy& study, const LandingReportOptions& options) {
  const LandingOutcome& o = study.flight.outcome;
  SolveResult r;
  r.status = o.status == LandingStatus::Completed        ? SolveStatus::Converged
             : o.status == LandingStatus::GuidanceFailed ? SolveStatus::Infeasible
                                                         : SolveStatus::NotConverged;
  r.iterations = 0;  // a simulation: the guidance calls are counted in the message
  append_samples(r.trajectory, study.flight, -1.0);
  append_final_errors(r, o, options);
  r.maneuvers.push_back(descent_of(o, options));
  return r;
}

SolveResult monte_carlo_report(const MonteCarloStudy& study, const LandingReportOptions& options) {
  const LandingOutcome& o = study.nominal.outcome;
  const MonteCarloSummary& sm = study.campaign.summary;
  SolveResult r;
  append_samples(r.trajectory, study.nominal, -1.0);
  if (study.primary_nominal) append_samples(r.trajectory, *study.primary_nominal, -2.0);
  for (std::size_t i = 0; i < study.plotted.size(); ++i) {
    append_samples(r.trajectory, study.plotted[i], static_cast<double>(i));
  }
  r.status =
      sm.completed == sm.runs && o.completed() ? SolveStatus::Converged : SolveStatus::NotConverged;
  r.iterations = 0;  // runs are not iterations: the run count is in the message
  r.maneuvers.push_back(descent_of(o, options));
  r.maneuvers.back().name = "powered descent (nominal run)";
  append_final_errors(r, o, options);
  r.constraints.push_back({"runs_within_tolerance", static_cast<double>(sm.within_tolerance),
                           static_cast<double>(sm.runs), 0.0, sm.within_tolerance == sm.runs,
                           "lower_bound"});
  return r;
}

}  // namespace targetkit::sim
