// The L1-to-L2 low-thrust transfer of York & Howell ("Low-Thrust L1-to-L2 Transfer", Table 1)
// from the generated guess: the orbits, the manifold cuts and the thrust bridge make a
// continuous guess with inertially fixed thrust directions; held arc-constant in the rotating
// frame they open discontinuities that the TLT-LT closes with minimum-norm and with LLE-weighted
// updates; the answers re-fly; bad options are named.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"

namespace {
using namespace targetkit;
using namespace targetkit::targeting;

const LowThrustTransferProblem& problem() {
  static const LowThrustTransferProblem pb = build_l1_l2_transfer(LowThrustTransferOptions{});
  return pb;
}

TEST(L1L2Transfer, GuessJoinsTheTwoOrbitsContinuouslyWithInertialThrustArcs) {
  const auto& pb = problem();
  const auto& g = pb.guess;
  const dynamics::Cr3bp model(pb.options.system.mu);
  // The orbits have the requested Jacobi constants; the ends lie on their manifolds, within the
  // manifold offset (1e-5 l*, 3.8 km) of the orbits' states.
  EXPECT_NEAR(g.l1.jacobi, 3.15, 1e-10);
  EXPECT_NEAR(g.l2.jacobi, 3.10, 1e-10);
  EXPECT_LT(std::abs(model.jacobi_constant(g.departure) - 3.15), 1e-4);
  EXPECT_LT(std::abs(model.jacobi_constant(g.arrival) - 3.10), 1e-4);
  const double xl1 = model.libration_point(1).x(), xl2 = model.libration_point(2).x();
  EXPECT_LT(std::abs(g.departure[0] - xl1), 0.05);
  EXPECT_LT(std::abs(g.arrival[0] - xl2), 0.1);
  ASSERT_EQ(static_cast<int>(g.points.size()), 53);
  int thrust = 0;
  for (const auto& p : g.points) {
    if (!p.burn) continue;
    ++thrust;
    EXPECT_EQ(p.burn->axes.axes, dynamics::ThrustAxes::Inertial);
    EXPECT_TRUE(p.burn->whole_arc);
  }
  EXPECT_EQ(thrust, pb.options.bridge_arcs);
  // Continuous: each arc flown from its start meets the next point (the bridge solve closes to
  // 1e-9; the patch points come from separate propagations of the manifold arcs).
  const Discontinuity d = patch_point_discontinuity(*pb.propagator, g.points);
  EXPECT_LT(d.position, 1e-9);
  EXPECT_LT(d.velocity, 1e-8);
  // The bridge thrusts: it raises the energy from C = 3.15 to 3.10.
  double propellant = 0.0;
  for (const auto& p : g.points) {
    if (p.burn) propellant += p.burn->propellant();
  }
  EXPECT_GT(propellant * pb.options.mass_kg, 0.5);
}

TEST(L1L2Transfer, RotatingFrameDirectionsOpenGapsThatBothWeightingsClose) {
  const auto& pb = problem();
  const auto stages = solve_l1_l2_transfer(pb);
  ASSERT_EQ(stages.size(), 3u);
  EXPECT_EQ(stages[0].name, "inertial");
  EXPECT_EQ(stages[0].solved.result.iterations, 0);  // the continuous guess needs no update
  const double l_km = pb.options.system.length_m / 1000.0;
  const double v_mps = pb.options.system.velocity_mps();
  for (int i = 1; i < 3; ++i) {
    const auto& st = stages[static_cast<std::size_t>(i)];
    SCOPED_TRACE(st.name);
    EXPECT_EQ(st.axes, dynamics::ThrustAxes::Model);
    // The same angles in the rotating frame open discontinuities of kilometres and dm/s.
    EXPECT_GT(st.guess_discontinuity.position * l_km, 1.0);
    EXPECT_GT(st.guess_discontinuity.velocity * v_mps, 0.1);
    ASSERT_EQ(st.solved.result.status, SolveStatus::Converged) << st.solved.result.message;
    EXPECT_LE(st.solved.result.iterations, 15);
    // Every thrust direction is rotating-frame constant now; the ends are held.
    for (const auto& p : st.solved.points) {
      if (p.burn) EXPECT_EQ(p.burn->axes.axes, dynamics::ThrustAxes::Model);
    }
    EXPECT_EQ((st.solved.points.front().r - pb.guess.departure.head<3>()).norm(), 0.0);
    EXPECT_EQ((st.solved.points.back().r - pb.guess.arrival.head<3>()).norm(), 0.0);
    // Propellant from the mass chain, a few kilograms of the 1000.
    EXPECT_GT(st.propellant_kg, 0.5);
    EXPECT_LT(st.propellant_kg, 50.0);
    // The continuous re-flight: the converged velocity gaps (<= sqrt(3) 1e-6) grow along the
    // unstable arcs; measured 1.4e-5 and 3.9e-5 l* (5.5 and 14.7 km).
    EXPECT_LT(st.reflight_position_gap, 1e-3);
    ASSERT_EQ(st.lle_weights.size(), st.solved.points.size());
    EXPECT_NEAR(*std::min_element(st.lle_weights.begin(), st.lle_weights.end()), 1.0, 1e-12);
  }
}

TEST(L1L2Transfer, BadOptionsAreNamed) {
  LowThrustTransferOptions o;
  o.bridge_arcs = 0;
  try {
    (void)build_l1_l2_transfer(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(
        std::string(e.what()).find("bridge_arcs must be in [1, patch_points - 3 = 50], got 0"),
        std::string::npos)
        << e.what();
  }
  o = LowThrustTransferOptions{};
  o.thrust_n = std::nan("");
  EXPECT_THROW((void)build_l1_l2_transfer(o), InputError);
  // A bridge too short for the gap says so, with the cut gaps.
  o = LowThrustTransferOptions{};
  o.bridge_time = 0.05;
  o.bridge_arcs = 2;
  try {
    (void)build_l1_l2_transfer(o);
    FAIL() << "no error";
  } catch (const NumericalError& e) {
    EXPECT_NE(
        std::string(e.what()).find("the thrust bridge across the manifold cuts did not close"),
        std::string::npos)
        << e.what();
  }
}

}  // namespace
