#include "targetkit/sim/landing_study.hpp"

#include <algorithm>

#include "targetkit/descent/constant_accel.hpp"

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

}  // namespace targetkit::sim
