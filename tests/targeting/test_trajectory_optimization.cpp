// Optimization on the targeter's discretization (trajectory_optimization.hpp, the Ipopt driver)
// on the Orion trans-Earth injection of Scarritt, Marchand & Weeks sec. IV (initial state,
// epoch, entry targets, 1.40 km/s ΔV-sum limit). Expected values: finite differences of the
// NLP's own functions (the shared derivative checker), the entry targets of sec. IV, the
// feasible start's ΔV sum (the optimum must lie below it) and Lawden's primer conditions.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <cstdio>

#include "derivative_check.hpp"
#include "ipopt_options_file.hpp"
#include "orion_mission.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/optimization/ipopt_trajectory_optimizer.hpp"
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

// The targeter chain of a mission on the analytic ephemeris.
Chain chain_of(const TeiMission& m) {
  Chain out{build_tei_problem(m, std::make_shared<AnalyticEphemeris>()), {}};
  out.stages = solve_tei(out.pb);
  return out;
}

const Chain& impulsive_chain() {
  static const Chain kChain = chain_of(orion_mission());
  return kChain;
}

// The auxiliary-engine chain (sec. IV.C): impulsive, thrust continuation, finite plan.
const Chain& aux_chain() {
  static const Chain kChain = chain_of(test::orion_aux_mission());
  return kChain;
}

// The auxiliary-engine mission with TEI-1 and TEI-3 held in VNB axes about the Moon (TEI-2, a
// braking burn at the apolune, stays inertial: in VNB it would brake through zero speed).
TeiMission aux_vnb_mission() {
  TeiMission m = test::orion_aux_mission();
  m.finite->axes = {dynamics::ThrustAxes::Vnb, dynamics::ThrustAxes::Model,
                    dynamics::ThrustAxes::Vnb};
  return m;
}
const Chain& aux_vnb_chain() {
  static const Chain kChain = chain_of(aux_vnb_mission());
  return kChain;
}

// The same problem with a tighter integrator (rel 1e-13) so that Level I noise stays far below
// the finite-difference steps (as OrionTei.LevelTwoJacobianMatchesFiniteDifferences...).
TeiProblem tight_problem() {
  auto m = orion_mission();
  m.integrator.rel_tol = 1e-13;
  m.integrator.abs_tol = 1e-9;
  return build_tei_problem(m, std::make_shared<AnalyticEphemeris>());
}

// The optimization's targeter (the targeter's constraints and the lunar arc rows) of a solved
// impulsive stage, on the tight problem's propagator.
std::shared_ptr<TwoLevelTargeter> tight_optimization_targeter(
    const TeiProblem& tight, TeiStage stage, const TrajectoryOptimizationOptions& opts) {
  stage.targeter = tight.targeter;
  return tei_optimization_targeter(tight, stage, opts);
}

// Finite-difference steps of 100 m and 1 s (the flyby arcs are too curved for kilometre steps).
VecX check_steps(const TargeterNlp& nlp, const TrajectoryOptimizationOptions& opts) {
  VecX steps = VecX::Constant(nlp.variables(), 0.1);
  for (int j = 0; j < nlp.variables(); ++j) {
    if (nlp.variable_scales()[j] == opts.time_scale) steps[j] = 1.0;
  }
  return steps;
}

// The objective and the scaled constraints stacked, [f; g](x), against central differences at
// the NLP's start (shared checker).
targetkit::test_support::DerivativeCheckReport check_nlp_at_start(
    const TargeterNlp& nlp, const targetkit::test_support::DerivativeCheckOptions& o) {
  const auto& e = nlp.evaluate(nlp.start());
  if (!e.ok) throw NumericalError(e.message);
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
  return targetkit::test_support::check_jacobian(fg, nlp.start(), analytic, o);
}

// The largest Jacobian entry outside the NLP's sparsity structure (0 when it holds them all).
double outside_structure(const TargeterNlp& nlp, const MatX& jacobian) {
  MatX mask = MatX::Zero(nlp.constraints(), nlp.variables());
  for (const auto& [i, j] : nlp.jacobian_structure()) mask(i, j) = 1.0;
  return (jacobian.array() * (1.0 - mask.array())).abs().maxCoeff();
}

TEST(TrajectoryOptimization, ObjectiveAndConstraintGradientsMatchFiniteDifferences) {
  const auto& c = impulsive_chain();
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  const TeiProblem tight = tight_problem();
  TrajectoryOptimizationOptions opts;
  opts.level1_position_tolerance = 1e-3;
  // The optimization's constraints: the targeter's and the lunar arc minimum-altitude rows.
  const auto targeter = tight_optimization_targeter(tight, c.stages.back(), opts);
  int arc_rows = 0, interior = 0;
  for (const auto& k : targeter->constraints()) {
    if (const auto* a = dynamic_cast<const ArcMinimumAltitude*>(k.get())) {
      ++arc_rows;
      if (a->closest(c.stages.back().solved.points, false).end_point < 0) ++interior;
    }
  }
  EXPECT_GE(arc_rows, 8);
  EXPECT_GE(interior, 1);  // the periapsis formula is checked, not only the arc-end one
  const TargeterNlp nlp(*targeter, c.stages.back().solved.points, opts);
  const VecX& x0 = nlp.start();
  // A copy: the checker moves the cache.
  const auto e = nlp.evaluate(x0);  // NOLINT(performance-unnecessary-copy-initialization)
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_GT(nlp.jacobian_structure().size(), 0u);
  EXPECT_LT(nlp.jacobian_structure().size(),
            static_cast<std::size_t>(nlp.variables() * nlp.constraints()));
  targetkit::test_support::DerivativeCheckOptions o;
  o.steps = check_steps(nlp, opts);
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-3;
  const auto rep = check_nlp_at_start(nlp, o);
  EXPECT_TRUE(rep.ok) << rep.text;
  // The structure holds every entry that is nonzero.
  EXPECT_EQ(outside_structure(nlp, e.jacobian), 0.0);
}

// Deferred constraints (TwoLevelTargeter::level2_system with row flags, then
// complete_level2_system; the condensation's Newton trials): a constraint with every row flagged
// is left out (its rows zero), one with only some flagged is evaluated, and the completed system
// is the full one bit for bit (f, U and DF), on the Orion impulsive plan with its lunar rows.
TEST(TrajectoryOptimization, DeferredLevelTwoRowsCompleteToTheFullSystem) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  TrajectoryOptimizationOptions opts;
  const auto targeter = tei_optimization_targeter(c.pb, st, opts);
  std::vector<PatchPoint> pts = st.solved.points;
  const Level1Report l1 = targeter->level1(pts);
  ASSERT_TRUE(l1.converged) << l1.message;
  const VecX slacks = targeter->initial_slacks(pts);
  const Level2System full = targeter->level2_system(pts, l1.ends, slacks);
  std::vector<bool> flags(full.f.size(), false);
  int altitude_rows = 0, partial = -1;
  for (std::size_t i = 0; i < flags.size(); ++i) {
    if (full.row_names[i].find("min_altitude_arc") != std::string::npos) {
      flags[i] = true;
      ++altitude_rows;
    }
    // One row of the four-row entry interface: that constraint is not deferred.
    if (partial < 0 && full.row_names[i].find("entry") != std::string::npos) {
      partial = static_cast<int>(i);
      flags[i] = true;
    }
  }
  ASSERT_GE(altitude_rows, 8);
  ASSERT_GE(partial, 0);
  Level2System sys = targeter->level2_system(pts, l1.ends, slacks, &flags);
  int deferred = 0;
  for (const bool d : sys.deferred) deferred += d ? 1 : 0;
  EXPECT_EQ(deferred, altitude_rows);  // one row each
  for (std::size_t i = 0; i < flags.size(); ++i) {
    const auto r = static_cast<Eigen::Index>(i);
    if (flags[i] && static_cast<int>(i) != partial) {
      EXPECT_EQ(sys.f[r], 0.0) << full.row_names[i];
      EXPECT_EQ(sys.u.row(r).norm(), 0.0) << full.row_names[i];
    } else {
      EXPECT_EQ(sys.f[r], full.f[r]) << full.row_names[i];
    }
  }
  EXPECT_NE(full.f.size(), 0);
  targeter->complete_level2_system(pts, slacks, sys);
  EXPECT_TRUE(sys.deferred.empty());
  EXPECT_EQ(sys.f, full.f);
  EXPECT_EQ(sys.u, full.u);
  EXPECT_EQ(sys.df, full.df);
  EXPECT_EQ(sys.tol, full.tol);
  EXPECT_EQ(sys.row_names, full.row_names);
}

// The finite-burn NLP (auxiliary engines, sec. IV.C) at the targeter's converged finite plan:
// the propellant objective and the scaled constraints, with the lunar minimum-altitude rows on
// the burn arcs (their partials through the burn's mass, direction and duration and Level I's
// V), against central differences (shared checker), with the coast epochs held as in the
// shipped scenario.
class FiniteBurnGradients : public ::testing::TestWithParam<bool> {};

TEST_P(FiniteBurnGradients, MatchFiniteDifferences) {
  const bool vnb = GetParam();
  auto m = vnb ? aux_vnb_mission() : test::orion_aux_mission();
  const TeiStage& finite = (vnb ? aux_vnb_chain() : aux_chain()).stages.back();
  ASSERT_EQ(finite.solved.result.status, SolveStatus::Converged);
  ASSERT_TRUE(finite.solved.points[2].burn.has_value());  // TEI-1
  m.integrator.rel_tol = 1e-13;
  m.integrator.abs_tol = 1e-9;
  const TeiProblem tight = build_tei_problem(m, std::make_shared<AnalyticEphemeris>());
  TeiStage stage = finite;
  stage.targeter = std::make_shared<TwoLevelTargeter>(tight.propagator, finite.targeter->options());
  for (const auto& c : finite.targeter->constraints()) stage.targeter->add_constraint(c);
  TrajectoryOptimizationOptions opts;
  opts.objective = OptimizationObjective::Propellant;
  opts.fix_coast_epochs = true;
  opts.level1_position_tolerance = 1e-3;
  const auto targeter = tei_optimization_targeter(tight, stage, opts);
  int burn_rows = 0;
  const auto& p = finite.solved.points;
  for (const auto& k : targeter->constraints()) {
    if (dynamic_cast<const ArcMinimumAltitude*>(k.get()) == nullptr) continue;
    for (std::size_t i = 0; i + 1 < p.size(); ++i) {
      if (p[i].burn && k->name() == "min_altitude_arc_moon@" + std::to_string(i)) ++burn_rows;
    }
  }
  EXPECT_EQ(burn_rows, 3);  // TEI-1, TEI-2, TEI-3: all start inside the sphere of influence
  const TargeterNlp nlp(*targeter, finite.solved.points, opts);
  const VecX& x0 = nlp.start();
  // A copy: the checker moves the cache.
  const auto e = nlp.evaluate(x0);  // NOLINT(performance-unnecessary-copy-initialization)
  ASSERT_TRUE(e.ok) << e.message;
  targetkit::test_support::DerivativeCheckOptions o;
  // The velocity-continuity rows are divided by their 1e-5 m/s tolerance here (1e-3 m/s in the
  // impulsive test), so Level I's 1e-3 m residuals weigh 100 times more in g: steps of 1 m and
  // 1 s, and an absolute tolerance of 1e-2 (1e-7 m/s per metre on those rows).
  o.steps = check_steps(nlp, opts);
  for (int j = 0; j < nlp.variables(); ++j) {
    if (nlp.variable_scales()[j] != opts.time_scale) o.steps[j] = 1.0;
  }
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-2;
  const auto rep = check_nlp_at_start(nlp, o);
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_EQ(outside_structure(nlp, e.jacobian), 0.0);
  // The burn-arc rows have entries (their partials reach the design through V).
  for (int i = 0; i < nlp.constraints(); ++i) {
    const auto& name = nlp.row_names()[static_cast<std::size_t>(i)];
    if (name.rfind("min_altitude_arc_moon@2", 0) == 0) {
      EXPECT_GT(e.jacobian.row(i).norm(), 0.0) << name;
    }
  }
  // The condensed evaluations' first-order Level I start on the burns (Evaluation::
  // level1_sensitivity, rows 7k+3..7k+6: controls and duration) against central differences of
  // the burns that Level I converges to on the whole design.
  TrajectoryOptimizationOptions condensed = opts;
  condensed.condense_coast_points = true;
  const TargeterNlp reduced(*targeter, finite.solved.points, condensed);
  const auto& r = reduced.evaluate(reduced.start());  // nothing evaluates `reduced` again
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.design.size(), nlp.variables());
  std::vector<Eigen::Index> burns;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p[k].burn) burns.push_back(static_cast<Eigen::Index>(k));
  }
  ASSERT_EQ(burns.size(), 3U);
  MatX analytic(4 * std::ssize(burns), nlp.variables());
  for (std::size_t b = 0; b < burns.size(); ++b) {
    analytic.middleRows(4 * static_cast<Eigen::Index>(b), 4) =
        r.level1_sensitivity.middleRows(7 * burns[b] + 3, 4);
  }
  auto burn_solution = [&](const VecX& x) {
    const auto& ev = nlp.evaluate(x);
    if (!ev.ok) throw NumericalError(ev.message);
    VecX out(analytic.rows());
    for (std::size_t b = 0; b < burns.size(); ++b) {
      const Burn& burn = *ev.points[static_cast<std::size_t>(burns[b])].burn;
      out.segment<4>(4 * static_cast<Eigen::Index>(b)) << burn.control(), burn.duration;
    }
    return out;
  };
  targetkit::test_support::DerivativeCheckOptions ob = o;
  ob.abs_tol = 1e-8;
  const auto rb = targetkit::test_support::check_jacobian(burn_solution, r.design, analytic, ob);
  EXPECT_TRUE(rb.ok) << rb.text;
  EXPECT_GT(analytic.lpNorm<Eigen::Infinity>(), 1e-6);
}

// The impulsive optimum's condensed problem (coast epochs held, Level I at 1 mm, curvature units
// or not) and the whole design's (no condensation, no curvature units), on the tight targeter.
struct CondensedAndWhole {
  explicit CondensedAndWhole(bool curvature)
      : tight(tight_problem()),
        opts(options(curvature)),
        whole(whole_of(opts)),
        targeter(tight_optimization_targeter(tight, impulsive_chain().stages.back(), opts)),
        nlp(*targeter, impulsive_chain().stages.back().solved.points, opts),
        full(*targeter, impulsive_chain().stages.back().solved.points, whole) {}
  static TrajectoryOptimizationOptions options(bool curvature) {
    TrajectoryOptimizationOptions o;
    o.fix_coast_epochs = true;
    o.condense_coast_points = true;
    o.curvature_scaling = curvature;
    o.level1_position_tolerance = 1e-3;
    return o;
  }
  static TrajectoryOptimizationOptions whole_of(TrajectoryOptimizationOptions o) {
    o.condense_coast_points = false;
    o.curvature_scaling = false;
    return o;
  }
  TeiProblem tight;
  TrajectoryOptimizationOptions opts, whole;
  std::shared_ptr<TwoLevelTargeter> targeter;
  TargeterNlp nlp, full;
};

// Condensed coast points (condense_coast_points) with curvature scaling, the shipped impulsive
// configuration: the coast positions, the first maneuver point (on the fixed initial orbit) and
// the entry point are eliminated by their rows, so that only the maneuver points' free columns
// remain; the reduced gradient and Jacobian (implicit-function theorem, S = -J_ED^-1 J_EI)
// against central differences of the NLP's own functions, each of which is a Newton solve of
// the eliminated rows (to 1e-2 of their tolerances: the checker's tolerances allow for that
// noise, far below a wrong S, which is off by the whole coupling).
TEST(TrajectoryOptimization, CondensedGradientsMatchFiniteDifferences) {
  ASSERT_EQ(impulsive_chain().stages.back().solved.result.status, SolveStatus::Converged);
  const CondensedAndWhole pair(true);
  const auto& opts = pair.opts;
  const TargeterNlp& nlp = pair.nlp;
  const TargeterNlp& full = pair.full;
  // TEI-1's epoch (its position lies on the fixed initial orbit), TEI-2's and TEI-3's
  // positions and epochs remain.
  EXPECT_EQ(nlp.variables(), 9);
  EXPECT_EQ(nlp.condensed_variables(), full.variables() - nlp.variables());
  EXPECT_EQ(full.constraints() - nlp.constraints(), nlp.condensed_variables());
  for (const auto& name : nlp.row_names()) {
    EXPECT_EQ(name.find("velocity_continuity"), std::string::npos) << name;
    EXPECT_EQ(name.find("fixed_velocity"), std::string::npos) << name;
    EXPECT_EQ(name.find("entry"), std::string::npos) << name;
  }
  const auto e = nlp.evaluate(nlp.start());  // NOLINT(performance-unnecessary-copy-initialization)
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.objective, full.evaluate(full.start()).objective, 1e-6);
  // Curvature scaling: the units are no longer 1 km and 1 s.
  int rescaled = 0;
  for (int j = 0; j < nlp.variables(); ++j) {
    const double u = nlp.variable_scales()[j];
    rescaled += u != opts.position_scale && u != opts.time_scale ? 1 : 0;
  }
  EXPECT_EQ(rescaled, nlp.variables());
  // Steps of about 100 m and 1 s in the new units (columns: TEI-1 t, TEI-2 x y z t, TEI-3 x y z
  // t). Each row is measured in units of its largest derivative: the Newton residual (1e-2 of
  // the tolerances) moves a day-long coast arc's points by ~1 m, i.e. ~1e-4 of the largest
  // altitude-row derivative in a finite difference, where a wrong S errs by the whole coupling.
  const VecX steps_x = [&] {
    VecX st(nlp.variables());
    for (int j = 0; j < nlp.variables(); ++j) {
      const bool epoch = j == 0 || j == 4 || j == 8;
      st[j] = (epoch ? 1.0 : 100.0) / nlp.variable_scales()[j];
    }
    return st;
  }();
  MatX analytic(1 + nlp.constraints(), nlp.variables());
  analytic.row(0) = e.gradient.transpose();
  analytic.bottomRows(nlp.constraints()) = e.jacobian;
  VecX row_scale = analytic.rowwise().lpNorm<Eigen::Infinity>();
  for (auto& v : row_scale) v = v > 0.0 ? v : 1.0;
  auto fg = [&nlp](const VecX& x) {
    const auto& ev = nlp.evaluate(x);
    if (!ev.ok) throw NumericalError(ev.message);
    VecX out(1 + ev.g.size());
    out << ev.objective, ev.g;
    return out;
  };
  targetkit::test_support::DerivativeCheckOptions o;
  o.steps = steps_x;
  o.rel_tol = 1e-3;
  o.abs_tol = 3e-4;
  const auto rep = targetkit::test_support::check_jacobian_scaled(
      fg, nlp.start(), analytic, VecX::Ones(nlp.variables()), row_scale, o);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// The first-order Level I start of the condensed evaluations: dv⁺_k/dX of every point
// (Evaluation::level1_sensitivity, the targeter's V rows in solver units) against central
// differences of the converged v⁺ of the whole design's evaluations (100 m and 1 s steps).
TEST(TrajectoryOptimization, VelocitySensitivitiesMatchFiniteDifferences) {
  ASSERT_EQ(impulsive_chain().stages.back().solved.result.status, SolveStatus::Converged);
  const CondensedAndWhole pair(false);
  const auto& whole = pair.whole;
  const TargeterNlp& nlp = pair.nlp;
  const TargeterNlp& full = pair.full;
  const auto& pts = impulsive_chain().stages.back().solved.points;
  const auto e = nlp.evaluate(nlp.start());  // NOLINT(performance-unnecessary-copy-initialization)
  ASSERT_TRUE(e.ok) << e.message;
  const auto n = static_cast<Eigen::Index>(pts.size());
  ASSERT_EQ(e.design.size(), full.variables());
  ASSERT_EQ(e.level1_sensitivity.rows(), 7 * n);
  ASSERT_EQ(e.level1_sensitivity.cols(), full.variables());
  MatX dv(3 * n, full.variables());
  for (Eigen::Index k = 0; k < n; ++k)
    dv.middleRows(3 * k, 3) = e.level1_sensitivity.middleRows(7 * k, 3);
  auto v_plus = [&](const VecX& x) {
    const auto& ev = full.evaluate(x);
    if (!ev.ok) throw NumericalError(ev.message);
    VecX out(3 * n);
    for (Eigen::Index k = 0; k < n; ++k) {
      out.segment<3>(3 * k) = ev.points[static_cast<std::size_t>(k)].v_plus;
    }
    return out;
  };
  EXPECT_LT((v_plus(e.design) - v_plus(full.start())).lpNorm<Eigen::Infinity>(), 1.0);
  targetkit::test_support::DerivativeCheckOptions o;
  o.steps = check_steps(full, whole);
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-7;
  const auto rep = targetkit::test_support::check_jacobian(v_plus, e.design, dv, o);
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_GT(dv.lpNorm<Eigen::Infinity>(), 1e-3);
}

// Inertial burns (the paper's model) and TEI-1 / TEI-3 held in VNB axes, whose direction
// depends on the state (the dd/dr, dd/dv terms of the burn partials).
INSTANTIATE_TEST_SUITE_P(TrajectoryOptimization, FiniteBurnGradients, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& i) {
                           return i.param ? std::string("TeiOneAndThreeInVnbAxes")
                                          : std::string("InertialBurns");
                         });

// The smoothed objective Σ(√(|ΔV|² + ε²) − ε) with the coast epochs held: its gradient
// against central differences (shared checker). ε = 100 m/s, comparable to the impulses, so
// that ΔV/√(|ΔV|² + ε²) differs from the unit vector by tens of percent; the held epochs are no
// longer variables, and the maneuver epochs are bounded by their held neighbours.
TEST(TrajectoryOptimization, SmoothedObjectiveGradientMatchesFiniteDifferences) {
  const auto& c = impulsive_chain();
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  const TeiProblem tight = tight_problem();
  TrajectoryOptimizationOptions opts;
  opts.fix_coast_epochs = true;
  opts.epoch_separation = 600.0;
  opts.smoothing = {100.0};
  const auto targeter = tight_optimization_targeter(tight, c.stages.back(), opts);
  const auto& pts = c.stages.back().solved.points;
  const TargeterNlp nlp(*targeter, pts, opts);
  TrajectoryOptimizationOptions free_epochs = opts;
  free_epochs.fix_coast_epochs = false;
  const TargeterNlp all(*targeter, pts, free_epochs);
  int maneuver_epochs = 0;
  for (std::size_t i = 1; i < pts.size(); ++i) maneuver_epochs += pts[i].maneuver ? 1 : 0;
  // Every interior coast epoch is held: only the maneuver epochs and the last one remain.
  int coast = 0;
  for (std::size_t i = 1; i + 1 < pts.size(); ++i) coast += pts[i].maneuver ? 0 : 1;
  EXPECT_EQ(nlp.variables(), all.variables() - coast);
  VecX lo, hi;
  nlp.variable_bounds(lo, hi, 1e20);
  int bounded = 0;
  for (int j = 0; j < nlp.variables(); ++j) {
    if (hi[j] < 1e20) {
      ++bounded;
      EXPECT_GT(hi[j], nlp.start()[j]);
      EXPECT_LT(lo[j], nlp.start()[j]);
    }
  }
  EXPECT_EQ(bounded, maneuver_epochs);
  const VecX x0 = nlp.start();
  const auto& e = nlp.evaluate(x0);
  ASSERT_TRUE(e.ok) << e.message;
  double expected = 0.0;
  for (const auto& p : e.points) {
    if (p.maneuver) expected += std::hypot(delta_v(p).norm(), 100.0) - 100.0;
  }
  EXPECT_NEAR(e.objective, expected, 1e-9 * expected);
  EXPECT_LT(e.objective, DeltaVSumLimit::delta_v_sum(e.points) - 50.0);
  auto f = [&nlp](const VecX& x) {
    const auto& ev = nlp.evaluate(x);
    if (!ev.ok) throw NumericalError(ev.message);
    return VecX::Constant(1, ev.objective);
  };
  targetkit::test_support::DerivativeCheckOptions o;
  o.steps = check_steps(nlp, opts);
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-3;
  const auto rep = targetkit::test_support::check_jacobian(f, x0, e.gradient.transpose(), o);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// Re-spreading the coast points: equally spaced epochs between the anchors (maneuvers, the
// first and last points), the anchors untouched, and the points still on the converged
// trajectory: Level I from them needs no velocity jump at a coast point beyond the targeter's
// own continuity residuals, and the ΔV sum is unchanged.
TEST(TrajectoryOptimization, RespreadCoastPointsStayOnTheTrajectory) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  const auto& pts = st.solved.points;
  auto out = respread_coast_points(st.targeter->propagator(), pts);
  ASSERT_EQ(out.size(), pts.size());
  std::vector<std::size_t> anchors;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (i == 0 || i + 1 == pts.size() || pts[i].maneuver) anchors.push_back(i);
  }
  int moved = 0;
  for (std::size_t k = 0; k + 1 < anchors.size(); ++k) {
    const std::size_t a = anchors[k], b = anchors[k + 1];
    EXPECT_EQ(out[a].t, pts[a].t);
    EXPECT_EQ((out[a].r - pts[a].r).norm(), 0.0);
    const double h = (pts[b].t - pts[a].t) / static_cast<double>(b - a);
    for (std::size_t i = a + 1; i < b; ++i) {
      EXPECT_NEAR(out[i].t - out[i - 1].t, h, 1e-6) << pts[i].name;
      if (std::abs(out[i].t - pts[i].t) > 60.0) ++moved;
    }
  }
  EXPECT_GE(moved, 3);
  const Level1Report l1 = st.targeter->level1(out);
  ASSERT_TRUE(l1.converged) << l1.message;
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 < out.size(); ++i) {
    if (!out[i].maneuver) worst = std::max(worst, delta_v(out[i]).norm());
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(DeltaVSumLimit::delta_v_sum(out), DeltaVSumLimit::delta_v_sum(pts), 0.1);
}

// Re-spread on the auxiliary-engine plan: the coast points after a burn are spread over the
// coast after the burn end, their states flown from the burn's start with the burn, so that the
// trajectory (and the propellant) stays the same.
TEST(TrajectoryOptimization, RespreadAfterABurnStaysOnTheTrajectory) {
  const auto& st = aux_chain().stages.back();
  ASSERT_EQ(st.solved.result.status, SolveStatus::Converged);
  const auto& pts = st.solved.points;
  auto out = respread_coast_points(st.targeter->propagator(), pts);
  ASSERT_EQ(out.size(), pts.size());
  int after_burn = 0;
  for (std::size_t a = 0; a + 2 < pts.size(); ++a) {
    if (!pts[a].burn) continue;
    std::size_t b = a + 1;
    while (b + 1 < pts.size() && !pts[b].burn) ++b;
    const double h = (pts[b].t - pts[a].t) / static_cast<double>(b - a);
    if (!(h > pts[a].burn->duration)) continue;
    for (std::size_t i = a + 1; i < b; ++i) {
      EXPECT_NEAR(out[i].t - pts[a].t, h * static_cast<double>(i - a), 1e-6) << pts[i].name;
      if (std::abs(out[i].t - pts[i].t) > 60.0) ++after_burn;
    }
  }
  EXPECT_GE(after_burn, 2);
  const Level1Report l1 = st.targeter->level1(out);
  ASSERT_TRUE(l1.converged) << l1.message;
  double worst = 0.0;
  for (std::size_t i = 1; i + 1 < out.size(); ++i) {
    if (!out[i].burn) worst = std::max(worst, delta_v(out[i]).norm());
  }
  EXPECT_LT(worst, 0.05);
  EXPECT_NEAR(PropellantBudget::used(out), PropellantBudget::used(pts), 0.1);
}

// The Orion impulsive optimum (scenarios/orion-tei-impulsive-optimal.yaml's settings): coast
// epochs held, maneuver epochs 10 min from them, re-spreads when one reaches its bound. Ipopt
// must report Solve_Succeeded, the plan must beat the targeter's feasible ΔV sum, re-fly on the
// uncached ephemeris within the issue's 10 m / 1e-3 deg and stay above 90 km, and satisfy
// Lawden's conditions: |p| <= 1 between impulses (1e-3 of slack for the sampled STMs) and
// p·ṗ = 0 at the free interior impulse.
TEST(TrajectoryOptimization, OrionImpulsiveOptimumIsCertified) {
  static const Chain kChain = [] {
    auto m = orion_mission();
    m.ephemeris_cache_step_s = 300.0;
    Chain out{build_tei_problem(m, std::make_shared<AnalyticEphemeris>()), {}};
    out.stages = solve_tei(out.pb);
    return out;
  }();
  ASSERT_EQ(kChain.stages.back().solved.result.status, SolveStatus::Converged);
  const TrajectoryOptimizationOptions o = test::orion_optimum_options();
  const TeiOptimization opt = optimize_tei(kChain.pb, kChain.stages.back(), o);
  const auto& r = opt.optimization;
  EXPECT_EQ(r.ipopt_status, "Solve_Succeeded") << r.message;
  EXPECT_EQ(r.status, SolveStatus::Converged) << r.message;
  EXPECT_LE(r.dual_infeasibility, 1e-4);
  EXPECT_LE(r.constraint_violation, 0.1);
  const double feasible = DeltaVSumLimit::delta_v_sum(kChain.stages.back().solved.points);
  EXPECT_LT(r.objective, feasible - 200.0);
  EXPECT_TRUE(opt.reflight_ok);
  EXPECT_TRUE(opt.altitude_ok);
  ASSERT_TRUE(opt.primer.has_value());
  EXPECT_LE(opt.primer->max_norm_between, 1.0 + 1e-3);
  ASSERT_EQ(opt.primer->impulses.size(), 3u);
  const auto& mid = opt.primer->impulses[1];
  EXPECT_LT(std::abs(mid.slope_before), 1e-6);
  EXPECT_LT(std::abs(mid.slope_after), 1e-6);
  std::printf("optimum %.3f m/s (feasible %.3f) in %d iterations, %zu solves; primer max %.5f\n",
              r.objective, feasible, r.iterations, r.stages.size(), opt.primer->max_norm_between);
}

// The main-engine optimization started from the impulsive optimum
// (scenarios/orion-tei-finite-main-optimal.yaml's settings): the impulsive stage is optimized,
// the burns are seeded from that optimum and re-targeted, and the optimization starts there.
// The seeded stage must lie within 10 m/s of the impulsive optimum (the burns' gravity losses;
// the chain's own finite stage is 265 m/s above it), the optimization must start from it,
// converge, re-fly within 10 m / 1e-3 deg and stay above 90 km, and end above the impulsive
// optimum by a positive gravity loss of less than 1 % of the ΔV.
TEST(TrajectoryOptimization, OrionMainEngineFromTheImpulsiveOptimum) {
  auto m = test::orion_main_mission();
  m.ephemeris_cache_step_s = 300.0;
  const Chain c = chain_of(m);
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  const TeiSeededOptimization so = optimize_tei_from_impulsive_optimum(
      c.pb, c.stages.front(), c.stages.back(), test::orion_finite_optimum_options(true),
      test::orion_optimum_options());
  const auto& seed = so.seed;
  ASSERT_EQ(seed.optimization.status, SolveStatus::Converged) << seed.optimization.message;
  ASSERT_TRUE(seed.used) << seed.message;
  ASSERT_FALSE(seed.stages.empty());
  const TeiStage& seeded = seed.stages.back();
  EXPECT_EQ(seeded.name, "seeded-finite");
  ASSERT_EQ(seed.impulses.size(), 3u);
  const double impulsive = seed.optimization.objective;
  const double seeded_dv = DeltaVSumLimit::delta_v_sum(seeded.solved.points);
  const double feasible = DeltaVSumLimit::delta_v_sum(c.stages.back().solved.points);
  EXPECT_LT(seeded_dv, impulsive + 10.0);
  EXPECT_GT(feasible, seeded_dv + 200.0);
  const auto& r = so.optimization.optimization;
  EXPECT_EQ(so.optimization.feasible_stage, "seeded-finite");
  EXPECT_NEAR(r.objective_start, seeded_dv, 1e-9);
  EXPECT_EQ(r.status, SolveStatus::Converged) << r.message;
  EXPECT_TRUE(so.optimization.reflight_ok);
  EXPECT_TRUE(so.optimization.altitude_ok);
  const double loss = r.objective - impulsive;
  EXPECT_GT(loss, 0.0);
  EXPECT_LT(loss, 0.01 * impulsive);
  std::printf(
      "impulsive optimum %.4f m/s (%d iterations), seeded %.4f, finite optimum %.4f in "
      "%d iterations: gravity loss %.3f m/s\n",
      impulsive, seed.optimization.iterations, seeded_dv, r.objective, r.iterations, loss);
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

// A burn arc (auxiliary-engine-like burn, 4448 N on 20 t) from before the periapsis of the same
// lunar hyperbola, with the closest approach measured to a point moving at 300 m/s (so that the
// epoch partial is not zero by symmetry): ρ and its partials with respect to the burn start's
// state, epoch, mass, direction and duration against central differences of closest() itself
// (shared checker), once with the closest approach after the burn end (the duration and the
// moved burn end enter) and once inside the burn (they do not).
TEST(ArcMinimumAltitude, BurnArcPartialsMatchFiniteDifferences) {
  constexpr double kGm = constants::kGmMoon;
  const double rp = constants::kMoonMeanRadius + 90e3;
  const double vp = std::sqrt(2.0 * kGm / rp + 900.0 * 900.0);
  Vec6 xp;
  xp << rp, 0.0, 0.0, 0.0, vp * std::cos(0.3), vp * std::sin(0.3);
  const double t_p = 1000.0;
  propagation::IntegratorOptions io;
  io.rel_tol = 1e-13;
  io.abs_tol = 1e-9;
  auto prop = std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(dynamics::TwoBody(kGm), io,
                                                                      "two-body Moon");
  const Vec3 v_body(120.0, -250.0, 110.0);  // 300 m/s
  BodyTrack body;
  body.state = [v_body](double t) {
    Vec6 x;
    x << v_body * t, v_body;
    return x;
  };
  const ArcMinimumAltitude row(0, prop, body, "moon", constants::kMoonMeanRadius, 80e3, rp,
                               1.0 / rp);
  for (const double duration : {600.0, 2500.0}) {
    SCOPED_TRACE(duration);
    std::vector<PatchPoint> pts(2);
    const double t0 = t_p - 1500.0;
    const Vec6 x0 = propagation::kepler_propagate(kGm, xp, t0 - t_p);
    pts[0].t = t0;
    pts[0].r = x0.head<3>();
    pts[0].v_plus = pts[0].v_minus = x0.tail<3>();
    pts[0].mass = 20000.0;
    Burn b;
    b.engine = "auxiliary";
    b.engine_parameters = dynamics::EngineParameters::from_si(4448.0, 309.0, 9.81);
    b.direction = Vec3(0.3, -1.0, 0.2).normalized();
    b.duration = duration;
    pts[0].burn = b;
    const ArcEnd e1 = prop->propagate_burn(t0, x0, pts[0].mass, b, t0 + 5000.0, false);
    pts[1].t = t0 + 5000.0;
    pts[1].r = e1.x.head<3>();
    pts[1].v_plus = pts[1].v_minus = e1.x.tail<3>();
    const auto c = row.closest(pts, true);
    ASSERT_EQ(c.end_point, -1);
    EXPECT_EQ(c.t > t0 + duration, duration == 600.0);  // after the burn, then inside it
    EXPECT_GT(c.rho, constants::kMoonMeanRadius);
    // x = [r_0 (3), v_0 (3), t_0, m_0, u (3), Δt].
    Eigen::VectorXd x(12);
    x << pts[0].r, pts[0].v_plus, t0, pts[0].mass, b.direction, duration;
    auto rho = [&](const Eigen::VectorXd& y) {
      auto q = pts;
      q[0].r = y.head<3>();
      q[0].v_plus = y.segment<3>(3);
      q[0].t = y[6];
      q[0].mass = y[7];
      q[0].burn->direction = y.segment<3>(8);
      q[0].burn->duration = y[11];
      Eigen::VectorXd out(1);
      out << row.closest(q, false).rho;
      return out;
    };
    MatX analytic(1, 12);
    analytic << c.d_state, c.d_burn;
    targetkit::test_support::DerivativeCheckOptions o;
    o.steps = Eigen::VectorXd(12);
    o.steps << 10.0, 10.0, 10.0, 0.01, 0.01, 0.01, 1.0, 1.0, 1e-4, 1e-4, 1e-4, 1.0;
    o.rel_tol = 1e-5;
    o.abs_tol = 1e-6;
    const auto rep = targetkit::test_support::check_jacobian(rho, x, analytic, o);
    EXPECT_TRUE(rep.ok) << rep.text;
    EXPECT_GT(std::abs(c.d_state(6)), 1.0);  // the moving point: ρ changes with t_0
    if (duration == 600.0) {
      EXPECT_GT(std::abs(c.d_burn(4)), 1.0);
    } else {
      EXPECT_EQ(c.d_burn(4), 0.0);
    }
  }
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

// An ipopt.opt in the working directory is not read: the solve is the options' alone (Ipopt's
// default Initialize() reads that file and lets it override every option set in code).
TEST(TrajectoryOptimization, IgnoresAnIpoptOptionsFileInTheWorkingDirectory) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  const test_support::IpoptOptionsFileDirectory cwd("targetkit-ipopt-opt-trajectory",
                                                    "max_iter 1\n");
  TrajectoryOptimizationOptions o;
  o.max_iterations = 4;
  const auto r = optimize_trajectory(*st.targeter, st.solved.points, o);
  EXPECT_EQ(r.iterations, 4);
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

// The stage's targeter rebuilt on the problem's own model has the stage's constraints (count and
// names) and takes its converged answer as converged at iteration 0.
TEST(TeiStageTargeter, OnTheProblemsOwnModelIsTheStagesProblem) {
  const auto& c = impulsive_chain();
  const auto& st = c.stages.back();
  ASSERT_EQ(st.solved.result.status, SolveStatus::Converged);
  const TeiModel own{c.pb.propagator, c.pb.origin_wrt_earth, c.pb.moon};
  const TeiStageTargeter t = tei_stage_targeter(c.pb, st, own);
  ASSERT_EQ(t.targeter->constraints().size(), st.targeter->constraints().size());
  for (std::size_t i = 0; i < st.targeter->constraints().size(); ++i) {
    EXPECT_EQ(t.targeter->constraints()[i]->name(), st.targeter->constraints()[i]->name());
  }
  const TargeterResult r = t.targeter->solve(st.solved.points);
  EXPECT_EQ(r.result.status, SolveStatus::Converged) << r.result.message;
  EXPECT_EQ(r.result.iterations, 0);
}

// A perturbed plan's re-flight before (kilometres off) and its re-targeting (90 km lunar rows).
struct PerturbedRetarget {
  TeiReflight off;
  TeiTailRetarget tr;
};
PerturbedRetarget retarget_perturbed(const Chain& c, const TeiStage& st) {
  PerturbedRetarget out{reflight_tei(c.pb, st, c.pb.source_ephemeris), {}};
  EXPECT_GT(std::abs(out.off.altitude_error_m), 1000.0);
  TrajectoryOptimizationOptions o;
  o.min_lunar_altitude = 90e3;
  out.tr = retarget_after_last_maneuver(c.pb, st, o);
  EXPECT_GT(out.tr.record.cut_position_gap_m, 1.0);
  return out;
}

// The re-flight after a re-targeting within the issue's 10 m and 1e-3 deg at entry, and within
// the targeter's own entry tolerances (1 m, 1e-5 deg): the tail is propagated on the Hermite
// cache but its constraints see the uncached body states, as the re-flight does (with the
// cache's Earth track the flight-path angle ended 1.3e-5 deg off, the cache's Moon velocity
// being ~3 mm/s off Moon98's).
void expect_reflight_closed(const TeiReflight& before, const TeiReflight& f,
                            const TeiRetarget& record) {
  std::printf(
      "re-flight altitude error %+.1f m before, %+.4f m after (%d iterations from %s); angles "
      "%+.2e %+.2e %+.2e deg\n",
      before.altitude_error_m, f.altitude_error_m, record.iterations, record.from_point.c_str(),
      f.longitude_error_deg, f.azimuth_error_deg, f.flight_path_angle_error_deg);
  EXPECT_LT(std::abs(f.altitude_error_m), 10.0);
  EXPECT_LT(std::abs(f.longitude_error_deg), 1e-3);
  EXPECT_LT(std::abs(f.azimuth_error_deg), 1e-3);
  EXPECT_LT(std::abs(f.flight_path_angle_error_deg), 1e-3);
  EXPECT_LT(std::abs(f.altitude_error_m), 1.0);
  EXPECT_LT(std::abs(f.longitude_error_deg), 1e-5);
  EXPECT_LT(std::abs(f.azimuth_error_deg), 1e-5);
  EXPECT_LT(std::abs(f.flight_path_angle_error_deg), 1e-5);
}

// The auxiliary-engine feasible plan with its TEI-1 burn 10 ms longer than the targeter's
// answer: its continuous flight misses the entry by kilometres. Re-targeted after the last
// burn (TEI-3) from the state that flight reaches, the plan re-flies on the uncached ephemeris
// within the issue's 10 m and 1e-3 deg (and the targeter's 1 m, 1e-5 deg); the points before
// TEI-3 are kept as they were.
TEST(TeiRetarget, AfterTheLastBurnClosesTheReflight) {
  const auto& c = aux_chain();
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  TeiStage st = c.stages.back();
  int first_burn = -1;
  for (std::size_t i = 0; i < st.solved.points.size() && first_burn < 0; ++i) {
    if (st.solved.points[i].burn) first_burn = static_cast<int>(i);
  }
  ASSERT_GE(first_burn, 0);
  st.solved.points[static_cast<std::size_t>(first_burn)].burn->duration += 0.01;
  const auto [off, tr] = retarget_perturbed(c, st);
  ASSERT_TRUE(tr.record.attempted);
  EXPECT_EQ(tr.record.from_point, "TEI-3");
  ASSERT_TRUE(tr.stage.has_value()) << tr.record.message;
  EXPECT_EQ(tr.record.status, SolveStatus::Converged);
  EXPECT_GE(tr.record.iterations, 1);
  const TeiStage& re = *tr.stage;
  const auto flown = re.flown_points();
  ASSERT_EQ(flown.size(), st.solved.points.size());
  ASSERT_EQ(re.solved.ends.size(), st.solved.ends.size());
  std::size_t cut = 0;
  while (flown[cut].name != "TEI-3") ++cut;
  for (std::size_t i = 0; i < cut; ++i) EXPECT_EQ(flown[i].r, st.solved.points[i].r);
  EXPECT_EQ(flown[cut].free_epoch, st.solved.points[cut].free_epoch);
  // The records are the whole plan's: its propellant, the stage's budget.
  bool propellant_row = false;
  for (const auto& rec : re.solved.result.constraints) {
    if (rec.name != "propellant_kg") continue;
    propellant_row = true;
    EXPECT_DOUBLE_EQ(rec.achieved, PropellantBudget::used(flown));
    EXPECT_NEAR(rec.target, c.pb.mission.propellant_budget_kg, 1e-2);
  }
  EXPECT_TRUE(propellant_row);
  const TeiReflight f = reflight_tei(c.pb, re, c.pb.source_ephemeris);
  expect_reflight_closed(off, f, tr.record);
  // The budget row of the tail holds what the flight to the cut left.
  EXPECT_LT(PropellantBudget::used(flown), c.pb.mission.propellant_budget_kg);
}

// The impulsive feasible plan with TEI-1's outgoing velocity 1 mm/s faster: its continuous
// flight misses the entry by kilometres. The cut is the coast point before TEI-3 (an impulse
// changes the velocity at its own point); from the state the flight on the uncached ephemeris
// reaches there, the re-targeted tail re-flies within the issue's limits, TEI-3's ΔV
// absorbing the error, and the points before the cut are kept as they were.
TEST(TeiRetarget, BeforeTheLastImpulseClosesTheReflight) {
  const auto& c = impulsive_chain();
  ASSERT_EQ(c.stages.back().solved.result.status, SolveStatus::Converged);
  TeiStage st = c.stages.back();
  auto& pts = st.solved.points;
  std::size_t tei1 = 0, tei3 = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (pts[i].name == "TEI-1") tei1 = i;
    if (pts[i].name == "TEI-3") tei3 = i;
  }
  ASSERT_TRUE(pts[tei1].maneuver && pts[tei3].maneuver);
  ASSERT_EQ(retarget_cut(pts), static_cast<int>(tei3) - 1);
  pts[tei1].v_plus += 1e-3 * pts[tei1].v_plus.normalized();
  const auto [off, tr] = retarget_perturbed(c, st);
  ASSERT_TRUE(tr.record.attempted);
  EXPECT_EQ(tr.record.from_point, pts[tei3 - 1].name);
  ASSERT_TRUE(tr.stage.has_value()) << tr.record.message;
  EXPECT_EQ(tr.record.status, SolveStatus::Converged);
  const auto flown = tr.stage->flown_points();
  ASSERT_EQ(flown.size(), pts.size());
  for (std::size_t i = 0; i + 1 < tei3; ++i) EXPECT_EQ(flown[i].r, pts[i].r);
  EXPECT_GT((delta_v(flown[tei3]) - delta_v(pts[tei3])).norm(), 1e-4);
  // The mass at the cut is the plan's (TEI-1 and TEI-2 spent), not the initial mass that a
  // flight without burns carries.
  EXPECT_EQ(flown[tei3 - 1].mass, pts[tei3 - 1].mass);
  EXPECT_LT(pts[tei3 - 1].mass, pts.front().mass - 1000.0);
  EXPECT_NEAR(flown.back().mass, pts.back().mass, 10.0);
  const TeiReflight f = reflight_tei(c.pb, *tr.stage, c.pb.source_ephemeris);
  expect_reflight_closed(off, f, tr.record);
}

// A plan whose last impulse follows another impulse has no coast point to cut at.
TEST(TeiRetarget, NoCutBetweenTwoImpulses) {
  std::vector<PatchPoint> pts(4);
  pts[1].maneuver = true;
  pts[2].maneuver = true;
  EXPECT_EQ(retarget_cut(pts), -1);
  pts[1].maneuver = false;
  EXPECT_EQ(retarget_cut(pts), 1);
  pts[2].maneuver = false;
  EXPECT_EQ(retarget_cut(pts), -1);
}

}  // namespace

namespace {

// A run of two whole-arc thrust arcs on a low lunar orbit (two-body Moon, 4448 N on 20 t,
// prograde): P0 held, P1 -> P2 and P2 -> P3 thrust arcs, P3 -> P4 coast. P2 is the junction
// inside the run: with fix_thrust_junction_epochs its epoch is held (one variable fewer), the
// run's start P1 and the coast point P3 keep theirs (P3 is held by fix_coast_epochs alone), and
// with_start_flags gives P2 its free epoch back.
TEST(TrajectoryOptimization, ThrustJunctionEpochsAreHeldOnlyInsideAThrustRun) {
  constexpr double kGm = constants::kGmMoon;
  propagation::IntegratorOptions io;
  io.rel_tol = 1e-12;
  io.abs_tol = 1e-9;
  auto prop = std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(dynamics::TwoBody(kGm), io,
                                                                      "two-body Moon");
  const double rc = constants::kMoonMeanRadius + 100e3;
  Vec6 x;
  x << rc, 0.0, 0.0, 0.0, std::sqrt(kGm / rc), 0.0;
  const double times[5] = {0.0, 600.0, 1200.0, 1800.0, 3000.0};
  std::vector<PatchPoint> pts(5);
  double mass = 20000.0;
  for (int i = 0; i < 5; ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    p.name = "P" + std::to_string(i);
    p.t = times[i];
    p.r = x.head<3>();
    p.v_plus = p.v_minus = x.tail<3>();
    p.mass = p.mass_minus = mass;
    if (i == 4) break;
    if (i == 1 || i == 2) {
      Burn b;
      b.engine = "auxiliary";
      b.engine_parameters = dynamics::EngineParameters::from_si(4448.0, 309.0, 9.81);
      b.axes.axes = dynamics::ThrustAxes::Vnb;
      // York & Howell's throttle and angles: three independent controls on a thrust arc (a
      // normalized direction has only two).
      b.controls = BurnControls::ThrottleAngles;
      b.angles = Vec3(1.2, 0.0, 0.0);  // 87 % throttle along V
      b.whole_arc = true;
      b.duration = times[i + 1] - times[i];
      p.burn = b;
      const ArcEnd e = prop->propagate_burn(p.t, x, mass, b, times[i + 1], false);
      x = e.x;
      mass = e.mass;
    } else {
      x = prop->propagate(p.t, x, times[i + 1], false).x;
    }
  }
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  TargeterOptions to;
  to.level1.position_tolerance = 1e-4;
  const TwoLevelTargeter targeter(prop, to);
  TrajectoryOptimizationOptions base;
  base.objective = OptimizationObjective::Propellant;
  base.level1_position_tolerance = 1e-4;
  TrajectoryOptimizationOptions junction = base;
  junction.fix_thrust_junction_epochs = true;
  TrajectoryOptimizationOptions both = junction;
  both.fix_coast_epochs = true;
  const TargeterNlp free_nlp(targeter, pts, base);
  const TargeterNlp junction_nlp(targeter, pts, junction);
  const TargeterNlp both_nlp(targeter, pts, both);
  EXPECT_EQ(junction_nlp.variables(), free_nlp.variables() - 1);  // P2's epoch
  EXPECT_EQ(both_nlp.variables(), free_nlp.variables() - 2);      // and P3's (a coast point)
  const auto& e = junction_nlp.evaluate(junction_nlp.start());
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_FALSE(e.points[2].free_epoch);
  EXPECT_TRUE(e.points[1].free_epoch);
  EXPECT_TRUE(e.points[3].free_epoch);
  const auto restored = junction_nlp.with_start_flags(e.points);
  EXPECT_TRUE(restored[2].free_epoch);
}

}  // namespace

// The dense quasi-Newton Hessian (DampedBfgs, docs/methods-optimization.md "Dense quasi-Newton
// Hessian"). On a convex pair the update is plain BFGS: symmetric, positive definite and
// B s = y with y = σ Δ∇f + ΔJᵀ λ (the constraints' curvature enters through λ).
TEST(DampedBfgs, MeetsTheSecantConditionOfTheLagrangian) {
  Mat3 a;
  a << 4.0, 1.0, 0.5, 1.0, 3.0, -0.2, 0.5, -0.2, 2.0;  // objective Hessian
  Mat3 c;
  c << 2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5;  // Hessian of the one constraint row
  const double sigma = 0.5;
  VecX lambda(1);
  lambda << 2.0;
  auto at = [&](const Vec3& x, DampedBfgs& q) {
    const VecX grad = a * x;
    const MatX jac = (c * x).transpose();
    q.update(x, sigma, grad, jac, lambda, 10.0);
  };
  DampedBfgs q;
  const Vec3 x0(0.3, -1.0, 2.0);
  at(x0, q);
  ASSERT_EQ(q.b.rows(), 3);
  EXPECT_TRUE(q.b.isApprox(10.0 * MatX::Identity(3, 3)));
  at(x0, q);  // the same point again: nothing to learn
  EXPECT_TRUE(q.b.isApprox(10.0 * MatX::Identity(3, 3)));
  const Vec3 x1(0.5, -0.4, 1.1);
  at(x1, q);
  const Vec3 s = x1 - x0;
  const Vec3 y = (sigma * a + lambda[0] * c) * s;
  EXPECT_LT((q.b * s - y).norm(), 1e-12 * y.norm());
  EXPECT_LT((q.b - q.b.transpose()).norm(), 1e-12 * q.b.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatX>(q.b).eigenvalues().minCoeff(), 0.0);
}

// Negative curvature along the step (sᵀy < 0.2 sᵀBs): Powell's damping takes
// r = θ y + (1 − θ) B s, θ = 0.8 sᵀBs / (sᵀBs − sᵀy), so that B s = r and B stays positive
// definite (an undamped update would make it indefinite here).
TEST(DampedBfgs, DampsNegativeCurvatureAndStaysPositiveDefinite) {
  Mat3 a;
  a << -3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0;  // indefinite
  DampedBfgs q;
  const Vec3 x0(0.0, 0.0, 0.0);
  const Vec3 x1(1.0, 0.2, 0.0);
  const VecX none(0);
  q.update(x0, 1.0, a * x0, MatX(0, 3), none, 1.0);
  q.update(x1, 1.0, a * x1, MatX(0, 3), none, 1.0);
  const Vec3 s = x1 - x0;
  const Vec3 y = a * s;
  const double sbs = s.squaredNorm();  // B = I before
  ASSERT_LT(s.dot(y), 0.2 * sbs);
  const double theta = 0.8 * sbs / (sbs - s.dot(y));
  const Vec3 r = theta * y + (1.0 - theta) * s;
  EXPECT_LT((q.b * s - r).norm(), 1e-12 * r.norm());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<MatX>(q.b).eigenvalues().minCoeff(), 0.0);
}

// Least-squares multipliers (least_squares_stationarity). With ∇f = −Jᵀλ* + r, r orthogonal
// (in the weights' metric) to every row, the best multipliers are λ* and the dual
// infeasibility is ‖W r‖∞. An active inequality whose best multiplier has the wrong sign is no
// multiplier at all: dropped, the others solved again.
TEST(LeastSquaresStationarity, RecoversTheMultipliersAndTheResidualOutsideTheRows) {
  MatX jac(3, 4);
  jac << 1.0, 2.0, 0.0, -1.0,  //
      0.0, 1.0, 3.0, 0.5,      //
      2.0, -1.0, 1.0, 0.0;
  VecX w(4);
  w << 1.0, 2.0, 0.5, 1.0;
  // W r in the kernel of (W Jᵀ)ᵀ: no multipliers reach it.
  const MatX wjt = w.asDiagonal() * jac.transpose();  // 4 x 3
  const Eigen::FullPivLU<MatX> lu(wjt.transpose());
  ASSERT_EQ(lu.kernel().cols(), 1);
  const VecX wr = 1e-3 * lu.kernel().col(0).normalized();  // W r
  const VecX r = wr.cwiseQuotient(w);
  VecX lambda_star(3);
  lambda_star << 0.7, -1.3, 2.1;
  const VecX grad = -jac.transpose() * lambda_star + r;
  const std::vector<int> sense = {0, 0, 1};
  const auto c = least_squares_stationarity(grad, jac, {0, 1, 2}, sense, w);
  EXPECT_EQ(c.dropped_rows, 0);
  EXPECT_LT((c.multipliers - lambda_star).norm(), 1e-12);
  EXPECT_NEAR(c.dual_infeasibility, wr.lpNorm<Eigen::Infinity>(), 1e-15);
  // The inequality row (sense +1) with a negative best multiplier: dropped.
  lambda_star[2] = -2.1;
  const VecX grad2 = -jac.transpose() * lambda_star + r;
  const auto d = least_squares_stationarity(grad2, jac, {0, 1, 2}, sense, w);
  EXPECT_EQ(d.dropped_rows, 1);
  EXPECT_EQ(d.multipliers[2], 0.0);
  // The rest is the least-squares fit on rows 0 and 1 alone.
  MatX a = wjt.leftCols(2);
  const VecX l2 = a.colPivHouseholderQr().solve(-w.cwiseProduct(grad2));
  EXPECT_LT((d.multipliers.head(2) - l2).norm(), 1e-12);
  EXPECT_NEAR(d.dual_infeasibility, (w.cwiseProduct(grad2) + a * l2).lpNorm<Eigen::Infinity>(),
              1e-14);
  EXPECT_GT(d.dual_infeasibility, 0.1);  // far from stationary without that row
  // A listed subset: rows not listed carry no multiplier.
  const auto e = least_squares_stationarity(grad, jac, {0, 1}, sense, w);
  EXPECT_EQ(e.multipliers[2], 0.0);
  EXPECT_GT(e.dual_infeasibility, 0.1);
}
