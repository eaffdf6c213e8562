// The landing kinds' one solve entry each (sim/landing_study.hpp): what the report needs is
// flown here, and it is the same as flying each piece on its own.
#include <gtest/gtest.h>

#include <cmath>

#include "corrected_config.hpp"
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
