// The re-flight criterion as reported constraints (reflight_records): achieved values from the
// polished answer or, without one, from the unpolished answer, dimensionalized by the caller's
// scales; satisfied when the flight reported closes within the criterion.
#include <gtest/gtest.h>

#include "targetkit/targeting/reflight_polish.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

ContinuousFlight flight(double position_gap, double velocity_gap) {
  ContinuousFlight f;
  f.max_position_gap = position_gap;
  f.max_velocity_gap = velocity_gap;
  return f;
}

PolishResult polished(double position_gap, double velocity_gap, bool closes) {
  PolishResult p;
  p.attempted = true;
  p.solved.points.resize(2);
  p.reflight = flight(position_gap, velocity_gap);
  p.closes = closes;
  return p;
}

}  // namespace

TEST(ReflightRecords, SatisfiedWhenTheReportedFlightCloses) {
  const ReflightCriterion crit;  // 1e-8, 1e-6
  const auto ok =
      reflight_records(polished(2e-9, 4e-9, true), flight(1e-5, 1e-4), crit, 4e5, 1e3, "stage_");
  ASSERT_EQ(ok.size(), 2u);
  EXPECT_EQ(ok[0].name, "stage_reflight_position_gap_km");
  EXPECT_EQ(ok[1].name, "stage_reflight_velocity_gap_mps");
  EXPECT_DOUBLE_EQ(ok[0].achieved, 2e-9 * 4e5);
  EXPECT_DOUBLE_EQ(ok[0].target, 1e-8 * 4e5);
  EXPECT_DOUBLE_EQ(ok[1].achieved, 4e-9 * 1e3);
  EXPECT_DOUBLE_EQ(ok[1].target, 1e-6 * 1e3);
  EXPECT_TRUE(ok[0].satisfied && ok[1].satisfied);
  EXPECT_EQ(ok[0].kind, "upper_bound");

  const auto miss =
      reflight_records(polished(3e-8, 4e-9, false), flight(1e-5, 1e-4), crit, 1.0, 1.0);
  EXPECT_FALSE(miss[0].satisfied);
  EXPECT_DOUBLE_EQ(miss[0].achieved, 3e-8);

  PolishResult none;  // attempted, but no polish step converged
  none.attempted = true;
  const auto unpolished = reflight_records(none, flight(1e-5, 1e-4), crit, 1.0, 1.0);
  EXPECT_FALSE(unpolished[0].satisfied || unpolished[1].satisfied);
  EXPECT_DOUBLE_EQ(unpolished[0].achieved, 1e-5);
  EXPECT_DOUBLE_EQ(unpolished[1].achieved, 1e-4);
  // No polish step converged, but the unpolished flight already closes (the 49.71 N DRO optimum:
  // 1.8e-3 km and 8.5e-5 m/s against 3.8e-3 km and 1.0e-3 m/s): met, not "NOT MET" next to a
  // value inside its bound.
  const auto closing = reflight_records(none, flight(5e-9, 8e-8), crit, 1.0, 1.0);
  EXPECT_TRUE(closing[0].satisfied && closing[1].satisfied);
  EXPECT_DOUBLE_EQ(closing[0].achieved, 5e-9);
}
