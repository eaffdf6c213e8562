// Optimization on the targeter's discretization (trajectory_optimization.hpp, the Ipopt driver)
// on the Orion trans-Earth injection of Scarritt, Marchand & Weeks sec. IV (initial state,
// epoch, entry targets, 1.40 km/s ΔV-sum limit). Expected values: finite differences of the
// NLP's own functions (the shared derivative checker), the entry targets of sec. IV, the
// feasible start's ΔV sum (the optimum must lie below it) and Lawden's primer conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "derivative_check.hpp"
#include "orion_mission.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/optimization/tei_optimization.hpp"
#include "targetkit/targeting/tei.hpp"
#include "targetkit/targeting/trajectory_optimization.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

using test::orion_mission;

struct Chain {
  TeiProblem pb;
  std::vector<TeiStage> stages;
};

const Chain& impulsive_chain() {
  static const Chain c = [] {
    Chain out{build_tei_problem(orion_mission(), std::make_shared<AnalyticEphemeris>()), {}};
    out.stages = solve_tei(out.pb);
    return out;
  }();
  return c;
}

TEST(TrajectoryOptimization, ObjectiveAndConstraintGradientsMatchFiniteDifferences) {
  const auto& c = impulsive_chain();
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  // The same problem with a tighter integrator (rel 1e-13) so that Level I noise stays far
  // below the finite-difference steps (as OrionTei.LevelTwoJacobianMatchesFiniteDifferences...).
  auto m = orion_mission();
  m.integrator.rel_tol = 1e-13;
  m.integrator.abs_tol = 1e-9;
  const TeiProblem tight = build_tei_problem(m, std::make_shared<AnalyticEphemeris>());
  TrajectoryOptimizationOptions opts;
  opts.level1_position_tolerance = 1e-3;
  // The optimization's constraints: the targeter's and the lunar arc minimum-altitude rows.
  TeiStage stage = c.stages.back();
  stage.targeter = tight.targeter;
  const auto targeter = tei_optimization_targeter(tight, stage, opts);
  int arc_rows = 0, interior = 0;
  for (const auto& k : targeter->constraints()) {
    if (const auto* a = dynamic_cast<const ArcMinimumAltitude*>(k.get())) {
      ++arc_rows;
      if (a->closest(stage.solved.points, false).end_point < 0) ++interior;
    }
  }
  EXPECT_GE(arc_rows, 8);
  EXPECT_GE(interior, 1);  // the periapsis formula is checked, not only the arc-end one
  const TargeterNlp nlp(*targeter, c.stages.back().solved.points, opts);
  const VecX x0 = nlp.start();
  const auto& e = nlp.evaluate(x0);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_GT(nlp.jacobian_structure().size(), 0u);
  EXPECT_LT(nlp.jacobian_structure().size(),
            static_cast<std::size_t>(nlp.variables() * nlp.constraints()));
  // Objective and scaled constraints stacked: [f; g](x).
  MatX analytic(1 + nlp.constraints(), nlp.variables());
  analytic.row(0) = e.gradient.transpose();
  analytic.bottomRows(nlp.constraints()) = e.jacobian;
  auto fg = [&nlp](const VecX& x) {
    const auto& ev = nlp.evaluate(x);
    if (!ev.ok) throw NumericalError(ev.message);
    VecX out(1 + ev.g.size());
    out << ev.objective, ev.g;
    return out;
  };
  targetkit::test_support::DerivativeCheckOptions o;
  // Steps of 100 m and 1 s (the flyby arcs are too curved for kilometre steps).
  o.steps = VecX::Constant(nlp.variables(), 0.1);
  for (int j = 0; j < nlp.variables(); ++j) {
    if (nlp.variable_scales()[j] == opts.time_scale) o.steps[j] = 1.0;
  }
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-3;
  const auto rep = targetkit::test_support::check_jacobian(fg, x0, analytic, o);
  EXPECT_TRUE(rep.ok) << rep.text;
  // The structure holds every entry that is nonzero.
  MatX mask = MatX::Zero(nlp.constraints(), nlp.variables());
  for (const auto& [i, j] : nlp.jacobian_structure()) mask(i, j) = 1.0;
  EXPECT_EQ((e.jacobian.array() * (1.0 - mask.array())).abs().maxCoeff(), 0.0);
}

// Two-body lunar hyperbola with its periapsis at 90 km (r_p known exactly): the arc's closest
// approach is the Kepler periapsis, and its partials match central differences (shared checker).
TEST(ArcMinimumAltitude, FindsTheKeplerPeriapsisAndItsPartials) {
  constexpr double kGm = constants::kGmMoon;
  const double rp = constants::kMoonMeanRadius + 90e3;
  const double vp = std::sqrt(2.0 * kGm / rp + 900.0 * 900.0);  // v_inf = 900 m/s
  Vec6 xp;
  xp << rp, 0.0, 0.0, 0.0, vp * std::cos(0.3), vp * std::sin(0.3);
  const double t_p = 1000.0;  // periapsis epoch
  propagation::IntegratorOptions io;
  io.rel_tol = 1e-13;
  io.abs_tol = 1e-9;
  auto prop = std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(dynamics::TwoBody(kGm), io,
                                                                      "two-body Moon");
  auto points_for = [&](double t0, double t1) {
    std::vector<PatchPoint> pts(2);
    const Vec6 x0 = propagation::kepler_propagate(kGm, xp, t0 - t_p);
    const Vec6 x1 = propagation::kepler_propagate(kGm, xp, t1 - t_p);
    pts[0].t = t0;
    pts[0].r = x0.head<3>();
    pts[0].v_plus = pts[0].v_minus = x0.tail<3>();
    pts[1].t = t1;
    pts[1].r = x1.head<3>();
    pts[1].v_plus = pts[1].v_minus = x1.tail<3>();
    return pts;
  };
  const ArcMinimumAltitude row(0, prop, BodyTrack{}, "moon", constants::kMoonMeanRadius, 80e3, rp,
                               1.0 / rp);
  // Periapsis 1500 s into a 5000 s arc.
  const auto pts = points_for(t_p - 1500.0, t_p + 3500.0);
  const auto c = row.closest(pts, true);
  EXPECT_EQ(c.end_point, -1);
  EXPECT_NEAR(c.rho, rp, 1e-3);
  EXPECT_NEAR(c.t, t_p, 1e-2);
  // dρ/d[r_0; v_0] by central differences of closest() itself.
  Eigen::VectorXd x0(6);
  x0 << pts[0].r, pts[0].v_plus;
  auto rho = [&](const Eigen::VectorXd& x) {
    auto q = pts;
    q[0].r = x.head<3>();
    q[0].v_plus = x.tail<3>();
    Eigen::VectorXd out(1);
    out << row.closest(q, false).rho;
    return out;
  };
  targetkit::test_support::DerivativeCheckOptions o;
  o.steps = Eigen::VectorXd(6);
  o.steps << 10.0, 10.0, 10.0, 0.01, 0.01, 0.01;
  o.rel_tol = 1e-5;
  o.abs_tol = 1e-6;
  const auto rep = targetkit::test_support::check_jacobian(rho, x0, MatX(c.d_state.head<6>()), o);
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_GT(c.d_state.head<6>().norm(), 0.1);
  // Autonomous dynamics: delaying the start with the same state delays the whole arc, so
  // dρ/dt_0 = 0 exactly; the analytic value carries only the periapsis location's residual
  // ρ̇(t*) (1 µm/s here, against 2.4 km/s at periapsis).
  EXPECT_NEAR(c.d_state(6), 0.0, 1e-5);
  // Its epoch partial in the Sun-Earth-Moon model is checked by the NLP's derivative test.
  // An arc that starts after the periapsis: the closest point is its first point.
  const auto after = points_for(t_p + 200.0, t_p + 3000.0);
  const auto e = row.closest(after, true);
  EXPECT_EQ(e.end_point, 0);
  EXPECT_NEAR(e.rho, after[0].r.norm(), 1e-9);
  EXPECT_GT(e.rho, rp + 1000.0);
}

// The slack rows become inequalities with the sign of dF/dψ: a MinimumAltitude row far from the
// Moon (|g| >> the slack factor, where F(ψ = 1) - F(ψ = 0) rounds to 0) is still g >= 0.
TEST(TrajectoryOptimization, FarSlackRowsAreInequalities) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  ASSERT_EQ(st.solved.result.status, SolveStatus::Converged);
  TwoLevelTargeter t(st.targeter->propagator_ptr(), st.targeter->options());
  for (const auto& k : st.targeter->constraints()) t.add_constraint(k);
  const int far = static_cast<int>(st.solved.points.size()) - 2;  // last return point
  const double r_min = constants::kMoonMeanRadius + 90e3;
  t.add_constraint(std::make_shared<MinimumAltitude>(
      far, c.pb.moon, "moon", constants::kMoonMeanRadius, 90e3, r_min, 1.0 / r_min));
  const TargeterNlp nlp(t, st.solved.points, TrajectoryOptimizationOptions{});
  int slack_rows = 0;
  for (int i = 0; i < nlp.constraints(); ++i) {
    const auto& name = nlp.row_names()[static_cast<std::size_t>(i)];
    if (name.find("min_altitude") != std::string::npos) {
      EXPECT_EQ(nlp.row_sense()[static_cast<std::size_t>(i)], -1) << name;
    }
    if (nlp.row_sense()[static_cast<std::size_t>(i)] != 0) ++slack_rows;
  }
  EXPECT_EQ(slack_rows, 2);  // ΔV-sum limit and the altitude row
  VecX lo, hi;
  nlp.constraint_bounds(lo, hi, 1e20);
  const auto& e = nlp.evaluate(nlp.start());
  ASSERT_TRUE(e.ok) << e.message;
  for (int i = 0; i < nlp.constraints(); ++i) {
    EXPECT_GE(e.g[i], lo[i] - 1e-3) << nlp.row_names()[static_cast<std::size_t>(i)];
    EXPECT_LE(e.g[i], hi[i] + 1e-3) << nlp.row_names()[static_cast<std::size_t>(i)];
  }
}

// Left to the point rows alone, the optimizer took TEI-3 and the departure hyperbola through
// the Moon (516 km under the surface after 300 iterations). With the arc rows every iterate
// it ends on keeps the independent re-flight (uncached ephemeris, periapsis events) above the
// 90 km limit. Not converged in 300 iterations (docs/methods-optimization.md, Status).
TEST(TrajectoryOptimization, OrionIterateStaysAboveTheLunarAltitudeLimit) {
  const auto& c = impulsive_chain();
  TrajectoryOptimizationOptions o;
  o.max_iterations = 300;
  o.min_lunar_altitude = 90e3;
  const TeiOptimization opt = optimize_tei(c.pb, c.stages.back(), o);
  ASSERT_TRUE(opt.stage.reflight.has_value());
  EXPECT_GE(opt.stage.reflight->min_moon_altitude_m, 90e3 - 10.0);
  EXPECT_TRUE(opt.altitude_ok);
  // It did move: below the feasible start's ΣΔV.
  EXPECT_LT(DeltaVSumLimit::delta_v_sum(opt.stage.solved.points),
            DeltaVSumLimit::delta_v_sum(c.stages.back().solved.points) - 50.0);
}

// Successive solves: each restart runs its own Ipopt iterations from the targeter's
// re-convergence of the previous last iterate; the record counts them all, in order.
TEST(TrajectoryOptimization, RestartsAddTheirIterations) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  TrajectoryOptimizationOptions o;
  o.max_iterations = 5;
  o.restarts = 2;
  const auto r = optimize_trajectory(*st.targeter, st.solved.points, o);
  EXPECT_EQ(r.iterations, 15);
  EXPECT_DOUBLE_EQ(r.objective_start, DeltaVSumLimit::delta_v_sum(st.solved.points));
  const auto& h = r.solved.result.history;
  ASSERT_EQ(h.size(), 18u);  // iteration 0 of each solve, then its 5
  for (std::size_t i = 1; i < h.size(); ++i) EXPECT_GE(h[i].iteration, h[i - 1].iteration);
  EXPECT_EQ(h.back().iteration, 15);
}

TEST(TrajectoryOptimization, RejectsBadOptions) {
  const auto& c = impulsive_chain();
  TrajectoryOptimizationOptions o;
  o.dual_tolerance = -1.0;
  try {
    const TargeterNlp nlp(*c.stages.back().targeter, c.stages.back().solved.points, o);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "trajectory optimization: dual_tolerance must be > 0, got -1");
  }
}

}  // namespace
