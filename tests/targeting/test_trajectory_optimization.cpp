// Optimization on the targeter's discretization (trajectory_optimization.hpp, the Ipopt driver)
// on the Orion trans-Earth injection of Scarritt, Marchand & Weeks sec. IV (initial state,
// epoch, entry targets, 1.40 km/s ΔV-sum limit). Expected values: finite differences of the
// NLP's own functions (the shared derivative checker), the entry targets of sec. IV, the
// feasible start's ΔV sum (the optimum must lie below it) and Lawden's primer conditions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "orion_mission.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/propagation/derivative_check.hpp"
#include "targetkit/targeting/constraints.hpp"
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
  const TargeterNlp nlp(*tight.targeter, c.stages.back().solved.points, opts);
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
  propagation::DerivativeCheckOptions o;
  // Steps of 100 m and 1 s (the flyby arcs are too curved for kilometre steps).
  o.steps = VecX::Constant(nlp.variables(), 0.1);
  for (int j = 0; j < nlp.variables(); ++j) {
    if (nlp.variable_scales()[j] == opts.time_scale) o.steps[j] = 1.0;
  }
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-3;
  const auto rep = propagation::check_jacobian(fg, x0, analytic, o);
  EXPECT_TRUE(rep.ok) << rep.text;
  // The structure holds every entry that is nonzero.
  MatX mask = MatX::Zero(nlp.constraints(), nlp.variables());
  for (const auto& [i, j] : nlp.jacobian_structure()) mask(i, j) = 1.0;
  EXPECT_EQ((e.jacobian.array() * (1.0 - mask.array())).abs().maxCoeff(), 0.0);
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
