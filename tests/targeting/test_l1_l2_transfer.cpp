// The L1-to-L2 low-thrust transfer of York & Howell ("Low-Thrust L1-to-L2 Transfer", Table 1)
// from the generated guess: the orbits, the manifold cuts and the thrust bridge make a
// continuous guess with inertially fixed thrust directions; held arc-constant in the rotating
// frame they open discontinuities that the TLT-LT closes with minimum-norm and with LLE-weighted
// updates; the answers re-fly; bad options are named.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/reflight_polish.hpp"

namespace {
using namespace targetkit;
using namespace targetkit::targeting;

const LowThrustTransferProblem& problem() {
  static const LowThrustTransferProblem kProblem = build_l1_l2_transfer(LowThrustTransferOptions{});
  return kProblem;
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

// Largest patch-point gaps of one continuous propagation from P0 through every arc, written out
// here (not fly_continuously): r and v at each point against r_k and v⁺_k (v⁻ at the last).
struct Gaps {
  double r = 0.0, v = 0.0;
};
Gaps reflight_gaps(const ArcPropagator& prop, const std::vector<PatchPoint>& pts) {
  Gaps g;
  Vec6 x = make_state(pts.front().r, pts.front().v_plus);
  double m = pts.front().mass;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto& p = pts[k];
    const auto& q = pts[k + 1];
    if (p.burn) {
      Burn b = *p.burn;
      b.duration = q.t - p.t;  // every burn of this transfer is a thrust arc
      const ArcEnd e = prop.propagate_burn(p.t, x, m, b, q.t, false);
      x = e.x;
      m = e.mass;
    } else {
      x = prop.propagate(p.t, x, q.t, false).x;
    }
    g.r = std::max(g.r, (x.head<3>() - q.r).norm());
    g.v = std::max(g.v, (x.tail<3>() - (k + 2 == pts.size() ? q.v_minus : q.v_plus)).norm());
  }
  return g;
}

TEST(L1L2Transfer, PolishedAnswersReflyWithinTheTolerances) {
  // Issue 12's acceptance: one continuous propagation of the solution, with the thrust arcs,
  // closes every patch point within 1e-8 (position) and 1e-6 (velocity). The answers at the
  // paper's tolerances miss by 1.4e-5 and 3.8e-5 l*; the polish closes them (measured 1.7e-9
  // and 4.2e-9 l* on its integrator, 4.2e-9 and 6.4e-9 on one at 3e-15).
  const auto& pb = problem();
  const auto stages = solve_l1_l2_transfer(pb);
  ASSERT_EQ(stages.size(), 3u);
  EXPECT_FALSE(stages[0].polish.attempted);
  const dynamics::Cr3bp model(pb.options.system.mu);
  const ModelArcPropagator<dynamics::Cr3bp> same(model, pb.options.polish.integrator, "polish");
  propagation::IntegratorOptions tighter = pb.options.polish.integrator;
  tighter.rel_tol = tighter.abs_tol = 3e-15;
  const ModelArcPropagator<dynamics::Cr3bp> finer(model, tighter, "tighter");
  for (int i = 1; i < 3; ++i) {
    const auto& st = stages[static_cast<std::size_t>(i)];
    SCOPED_TRACE(st.name);
    ASSERT_EQ(st.solved.result.status, SolveStatus::Converged);
    // The answer at the paper's tolerances does not re-fly within them.
    EXPECT_GT(reflight_gaps(same, st.solved.points).r, 1e-6);
    ASSERT_TRUE(st.polish.attempted);
    ASSERT_TRUE(st.polish.closes) << st.polish.steps.back().message;
    const auto& pts = st.polish.solved.points;
    ASSERT_EQ(pts.size(), st.solved.points.size());
    for (const Gaps g : {reflight_gaps(same, pts), reflight_gaps(finer, pts)}) {
      EXPECT_LE(g.r, 1e-8);
      EXPECT_LE(g.v, 1e-6);
    }
    // The polished answer is still the same problem's: ends held, thrust arcs rotating-frame
    // constant, the boundary velocities met, and the propellant within a gram.
    EXPECT_EQ((pts.front().r - pb.guess.departure.head<3>()).norm(), 0.0);
    EXPECT_EQ((pts.back().r - pb.guess.arrival.head<3>()).norm(), 0.0);
    EXPECT_LE((pts.front().v_plus - pb.guess.departure.tail<3>()).norm(), 1e-6);
    EXPECT_LE((pts.back().v_minus - pb.guess.arrival.tail<3>()).norm(), 1e-6);
    for (const auto& p : pts) {
      if (p.burn) EXPECT_EQ(p.burn->axes.axes, dynamics::ThrustAxes::Model);
    }
    EXPECT_NEAR(st.polish_propellant_kg, st.propellant_kg, 1e-3);
    EXPECT_GT(st.polish.iterations, 0);
  }
}

TEST(L1L2Transfer, PolishOptionsAreChecked) {
  const auto& pb = problem();
  const auto make = [&](const propagation::IntegratorOptions&, double) {
    return make_l1_l2_targeter(pb, Level2Weighting::MinimumNorm, pb.guess.points);
  };
  PolishOptions o;  // disabled by default: nothing is solved
  EXPECT_FALSE(polish_until_reflight_closes(make, pb.guess.points, o).attempted);
  o.enabled = true;
  o.tolerances = {1e-13, -1.0};
  try {
    (void)polish_until_reflight_closes(make, pb.guess.points, o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tolerances must be > 0, got -1"), std::string::npos)
        << e.what();
  }
  o.tolerances.clear();
  EXPECT_THROW((void)polish_until_reflight_closes(make, pb.guess.points, o), InputError);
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
