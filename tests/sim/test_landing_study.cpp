// The landing kinds' one solve entry each (sim/landing_study.hpp): what the report needs is
// flown here, and it is the same as flying each piece on its own.
#include <gtest/gtest.h>

#include <cmath>

#include "corrected_config.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/landing_study.hpp"

using namespace targetkit;
using namespace targetkit::sim;

namespace {

LandingConfig divert_config() {
  LandingConfig c = corrected_config();
  c.divert = rea_bishop_divert_target();
  return c;
}

void expect_same(const LandingOutcome& a, const LandingOutcome& b) {
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.guidance_calls, b.guidance_calls);
  EXPECT_EQ(a.time_of_flight_s, b.time_of_flight_s);
  EXPECT_EQ(a.performance_index_mps, b.performance_index_mps);
  EXPECT_EQ(a.final.position_error_m, b.final.position_error_m);
}

}  // namespace

TEST(LandingStudy, FlightFirstCallAndPrimaryNominal) {
  const LandingConfig c = divert_config();
  const GuidanceLaw g = constant_acceleration_guidance();
  const LandingStudy st = study_landing(c, g);
  expect_same(st.flight.outcome, simulate_landing(c, g).outcome);
  ASSERT_TRUE(st.flight.outcome.redesignated);
  // the flight without the divert
  LandingConfig pc = c;
  pc.divert.reset();
  ASSERT_TRUE(st.primary_nominal.has_value());
  expect_same(*st.primary_nominal, simulate_landing(pc, g).outcome);
  EXPECT_FALSE(st.primary_nominal->redesignated);
  // the first call's flat-model optimum is the guidance's own first answer (constant law, target
  // frame): the same time to go as the call recorded
  ASSERT_TRUE(st.first_call.has_value());
  EXPECT_TRUE(st.first_call->certified_minimum);
  EXPECT_NEAR(st.first_call->time_of_flight, st.flight.calls.front().time_to_go_s, 1e-9);
  EXPECT_NEAR(st.first_call->performance_index, st.flight.calls.front().performance_index_mps,
              1e-9);
  // no divert: no second flight
  EXPECT_FALSE(study_landing(pc, g).primary_nominal.has_value());
}

TEST(LandingStudy, NothingRecordedMeansNoFirstCall) {
  LandingConfig c = divert_config();
  c.sample_interval_s = 0.0;
  const LandingResult r = simulate_landing(c, constant_acceleration_guidance());
  EXPECT_TRUE(r.calls.empty());
  EXPECT_FALSE(first_call_optimum(r, c).has_value());
}

TEST(LandingStudy, MonteCarloKeepsThePlottedRunsAsFlown) {
  const LandingConfig c = divert_config();
  const GuidanceLaw g = constant_acceleration_guidance();
  MonteCarloOptions o;
  o.runs = 5;
  o.seed = 7;
  o.threads = 2;
  const MonteCarloStudy st = study_monte_carlo(c, g, o, 3);
  ASSERT_EQ(st.campaign.runs.size(), 5u);
  ASSERT_EQ(st.plotted.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    // the recorded re-flight of run i is run i
    expect_same(st.plotted[i].outcome, st.campaign.runs[i].outcome);
    EXPECT_FALSE(st.plotted[i].trajectory.empty());
  }
  expect_same(st.nominal.outcome, simulate_landing(c, g).outcome);
  ASSERT_TRUE(st.primary_nominal.has_value());
  EXPECT_FALSE(st.primary_nominal->trajectory.empty());  // recorded, for the plots
  EXPECT_TRUE(st.first_call.has_value());
  EXPECT_EQ(study_monte_carlo(c, g, o, 10).plotted.size(), 5u);  // at most the runs
}

// The landing kinds' results from the studies (sim::landing_report, monte_carlo_report): the
// status of each outcome, the acceptance constraints against the given tolerances, the maneuver
// with the rocket-equation propellant, and the Monte Carlo campaign's runs_within_tolerance.
TEST(LandingReport, StatusConstraintsAndManeuverFollowTheOutcome) {
  sim::LandingStudy st;
  auto& o = st.flight.outcome;
  o.status = sim::LandingStatus::Completed;
  o.time_of_flight_s = 400.0;
  o.performance_index_mps = 2000.0;
  o.final.position_error_m = 0.4;
  o.final.velocity_error_mps = 0.7;
  sim::LandingReportOptions opt;
  opt.position_tolerance_m = 1.0;
  opt.velocity_tolerance_mps = 0.5;
  opt.initial_mass_kg = 15000.0;
  opt.isp_s = 311.0;
  const SolveResult r = sim::landing_report(st, opt);
  EXPECT_EQ(r.status, SolveStatus::Converged);
  ASSERT_EQ(r.constraints.size(), 2u);
  EXPECT_EQ(r.constraints[0].name, "final_position_error_m");
  EXPECT_TRUE(r.constraints[0].satisfied);
  EXPECT_EQ(r.constraints[1].name, "final_velocity_error_mps");
  EXPECT_FALSE(r.constraints[1].satisfied);  // 0.7 m/s against 0.5
  EXPECT_EQ(r.constraints[1].tolerance, 0.5);
  ASSERT_EQ(r.maneuvers.size(), 1u);
  EXPECT_EQ(r.maneuvers[0].dv_mps, 2000.0);
  // m0 (1 - exp(-dv / (Isp g0)))
  EXPECT_NEAR(r.maneuvers[0].propellant_kg,
              15000.0 * (1.0 - std::exp(-2000.0 / (311.0 * constants::kG0))), 1e-9);
  EXPECT_EQ(r.trajectory.columns.back(), "run");
  o.status = sim::LandingStatus::GuidanceFailed;
  EXPECT_EQ(sim::landing_report(st, opt).status, SolveStatus::Infeasible);

  sim::MonteCarloStudy mc;
  mc.nominal.outcome = st.flight.outcome;
  mc.nominal.outcome.status = sim::LandingStatus::Completed;
  mc.campaign.summary.runs = 10;
  mc.campaign.summary.completed = 10;
  mc.campaign.summary.within_tolerance = 9;
  const SolveResult m = sim::monte_carlo_report(mc, opt);
  EXPECT_EQ(m.status, SolveStatus::Converged);  // every run completed (one outside tolerance)
  ASSERT_EQ(m.constraints.size(), 3u);
  EXPECT_EQ(m.constraints[2].name, "runs_within_tolerance");
  EXPECT_EQ(m.constraints[2].achieved, 9.0);
  EXPECT_FALSE(m.constraints[2].satisfied);
  EXPECT_EQ(m.maneuvers[0].name, "powered descent (nominal run)");
  mc.campaign.summary.completed = 9;
  EXPECT_EQ(sim::monte_carlo_report(mc, opt).status, SolveStatus::NotConverged);
}
