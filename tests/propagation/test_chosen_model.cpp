// Propagation in a model chosen at run time with events (propagate_chosen_model_uniform, the
// `propagate` kind's one entry): apses and a terminal altitude crossing of a Kepler ellipse
// against the closed form, steps independent of the sample count, and the CR3BP's validation.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/body.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/propagation/chosen_model.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace tp = targetkit::propagation;
namespace tc = targetkit::constants;
using targetkit::Vec6;

namespace {
constexpr double kA = 12000e3, kE = 0.3;
double gm() { return targetkit::body_data(targetkit::Body::Earth).gm; }
double period() { return 2.0 * tc::kPi * std::sqrt(kA * kA * kA / gm()); }
Vec6 periapsis_state() {
  const double rp = kA * (1.0 - kE);
  const double vp = std::sqrt(gm() * (1.0 + kE) / rp);
  Vec6 x;
  x << rp, 0.0, 0.0, 0.0, vp * std::cos(0.6), vp * std::sin(0.6);
  return x;
}
tp::IntegratorOptions tight() {
  tp::IntegratorOptions o;
  o.rel_tol = 1e-13;
  o.abs_tol = 1e-13;
  return o;
}
tp::ModelChoice earth_point_mass() {
  tp::ModelChoice m;
  m.type = tp::ModelType::TwoBody;
  m.central = targetkit::Body::Earth;
  return m;
}
}  // namespace

TEST(ChosenModel, ApsesOfAKeplerEllipseAtTheClosedFormTimes) {
  const double T = period();
  const auto r = tp::propagate_chosen_model_uniform(
      earth_point_mass(), 0.0, periapsis_state(), 1.25 * T, 11, tight(), false,
      {{tp::EventType::Apoapsis, 0.0, false}, {tp::EventType::Periapsis, 0.0, false}});
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].name, "apoapsis");
  EXPECT_EQ(r.events[0].index, 0u);
  EXPECT_NEAR(r.events[0].t, 0.5 * T, 1e-9 * T);
  EXPECT_NEAR(r.events[0].x.head<3>().norm(), kA * (1.0 + kE), 1e-3);
  EXPECT_EQ(r.events[1].name, "periapsis");
  EXPECT_NEAR(r.events[1].t, T, 1e-9 * T);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.t_end, 1.25 * T);
  ASSERT_EQ(r.run.t.size(), 11u);
  EXPECT_EQ(r.run.t.back(), 1.25 * T);
  const Vec6 kepler = tp::kepler_propagate(gm(), periapsis_state(), 1.25 * T);
  EXPECT_LT((r.run.final_state.head<3>() - kepler.head<3>()).norm(), 1e-2);
}

TEST(ChosenModel, TerminalAltitudeEventEndsTheSamplesThere) {
  // r = a at eccentric anomaly pi/2: M = pi/2 - e, t = M / n.
  const double n = 2.0 * tc::kPi / period();
  const double t_cross = (0.5 * tc::kPi - kE) / n;
  const double radius = targetkit::body_data(targetkit::Body::Earth).radius;
  const auto r = tp::propagate_chosen_model_uniform(earth_point_mass(), 0.0, periapsis_state(),
                                                    period(), 5, tight(), true,
                                                    {{tp::EventType::Altitude, kA - radius, true}});
  ASSERT_TRUE(r.terminated);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].name, fmt::format("altitude {:.3f} km", (kA - radius) / 1000.0));
  EXPECT_NEAR(r.events[0].t, t_cross, 1e-9 * period());
  EXPECT_EQ(r.t_end, r.events[0].t);
  ASSERT_EQ(r.run.t.size(), 5u);
  EXPECT_EQ(r.run.t.back(), r.t_end);
  EXPECT_NEAR(r.run.final_state.head<3>().norm(), kA, 1e-3);
  ASSERT_EQ(r.run.stm.size(), 5u);
}

TEST(ChosenModel, StepsDoNotDependOnTheSampleCount) {
  const auto few = tp::propagate_chosen_model_uniform(earth_point_mass(), 0.0, periapsis_state(),
                                                      period(), 2, tight(), true);
  const auto many = tp::propagate_chosen_model_uniform(earth_point_mass(), 0.0, periapsis_state(),
                                                       period(), 500, tight(), true);
  EXPECT_EQ(few.run.stats.steps, many.run.stats.steps);
  EXPECT_EQ(few.run.final_state, many.run.final_state);
  EXPECT_EQ(few.run.final_stm, many.run.final_stm);
}

TEST(ChosenModel, ApseOrAltitudeEventsInTheCr3bpAreRejected) {
  tp::ModelChoice m;
  m.type = tp::ModelType::Cr3bp;
  m.cr3bp_mu = 0.012150585609624;
  Vec6 x0;
  x0 << 0.8234, 0.0, 0.0, 0.0, 0.1263, 0.0;
  for (const auto type :
       {tp::EventType::Periapsis, tp::EventType::Apoapsis, tp::EventType::Altitude}) {
    try {
      (void)tp::propagate_chosen_model_uniform(m, 0.0, x0, 1.0, 3, {}, false, {{type, 0.0, false}});
      ADD_FAILURE() << "accepted a " << tp::to_string(type) << " event in the CR3BP";
    } catch (const targetkit::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("y_crossing"), std::string::npos) << e.what();
    }
  }
  const auto r = tp::propagate_chosen_model_uniform(m, 0.0, x0, 3.0, 3, {}, false,
                                                    {{tp::EventType::YCrossing, 0.0, false}});
  EXPECT_FALSE(r.events.empty());
}
