// The EM-1-like DRO mission optimized on its own discretization (issue #14): the NLP's
// derivatives on the mission (shared derivative checker) and the optimization end to end.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "derivative_check.hpp"
#include "dro_optimization_spec.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/targeting/optimization/dro_optimization.hpp"

namespace tk = targetkit;
using namespace targetkit::targeting;

namespace {

const DroMissionCase& mission() {
  static const DroMissionCase kCase = solve_dro_mission_case(DroMissionOptions{}, std::nullopt, 2);
  return kCase;
}

}  // namespace

// The objective (propellant, units of m0) and the scaled Level II rows against central
// differences at the targeter's answer, with the DRO coast held as the optimization holds it.
TEST(DroOptimization, ObjectiveAndConstraintGradientsMatchFiniteDifferences) {
  const auto& c = mission();
  ASSERT_EQ(c.finite.solved.result.status, tk::SolveStatus::Converged);
  CustomProblemSpec problem = c.finite_problem;
  problem.points = c.finite.solved.points;
  EXPECT_GT(hold_dro_coast(problem.points), 0);
  const TwoLevelTargeter targeter = make_custom_targeter(problem);
  const DroOptimizationSpec spec = test::dro_optimization_spec();
  DroOptimizationSpec tight = spec;
  // Level I closed to 0.1 mm: its residuals then move the rows far less than the differences.
  tight.options.level1_position_tolerance = 1e-4;
  const auto nd = dro_nondimensional_options(DroMissionOptions{}, tight.options);
  const TargeterNlp nlp(targeter, problem.points, nd);
  const auto e = nlp.evaluate(nlp.start());  // a copy: the checker moves the cache
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_GT(e.gradient.norm(), 0.0);
  // The objective in kg (the NLP's is in units of the 25 t initial mass), so that the absolute
  // tolerance means 0.01 kg per variable unit.
  const double kg = DroMissionOptions{}.mass_kg;
  tk::MatX analytic(1 + nlp.constraints(), nlp.variables());
  analytic.row(0) = kg * e.gradient.transpose();
  analytic.bottomRows(nlp.constraints()) = e.jacobian;
  auto fg = [&nlp, kg](const tk::VecX& x) {
    const auto& ev = nlp.evaluate(x);
    if (!ev.ok) throw tk::NumericalError(ev.message);
    tk::VecX out(1 + ev.g.size());
    out << kg * ev.objective, ev.g;
    return out;
  };
  targetkit::test_support::DerivativeCheckOptions o;
  // Steps of 1e-3 variable units: 100 m of position, 3.6 s of epoch.
  o.steps = tk::VecX::Constant(nlp.variables(), 1e-3);
  o.rel_tol = 1e-4;
  o.abs_tol = 1e-2;
  const auto rep = targetkit::test_support::check_jacobian(fg, nlp.start(), analytic, o);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// The scenario's optimization end to end: Ipopt succeeds, the optimum uses no more propellant
// than the targeter's answer it starts from, every constraint record is met and the optimum,
// polished, re-flies within York & Howell's 1e-8 / 1e-6.
TEST(DroOptimization, OptimumUsesNoMorePropellantMeetsTheMissionAndReflies) {
  const auto& c = mission();
  ASSERT_EQ(c.finite.solved.result.status, tk::SolveStatus::Converged);
  DroOptimizationSpec spec = test::dro_optimization_spec();
  const DroOptimization d = optimize_dro_mission(DroMissionOptions{}, c, spec, 2);
  EXPECT_EQ(d.optimization.ipopt_status, "Solve_Succeeded")
      << d.optimization.message << " feasible " << d.feasible_propellant_kg << " kg";
  EXPECT_EQ(d.report.status, tk::SolveStatus::Converged) << d.report.message;
  EXPECT_GT(d.held_dro_points, 0);
  // The start is the targeter's answer, its propellant the mission's.
  const double feasible =
      (1.0 - c.finite.solved.points.back().mass_minus) * DroMissionOptions{}.mass_kg;
  EXPECT_DOUBLE_EQ(d.feasible_propellant_kg, feasible);
  EXPECT_LE(d.optimal_propellant_kg, feasible);
  EXPECT_NEAR(d.optimization.objective, d.optimal_propellant_kg, 1e-9 * feasible);
  ASSERT_FALSE(d.report.constraints.empty());
  for (const auto& r : d.report.constraints) EXPECT_TRUE(r.satisfied) << r.name;
  ASSERT_TRUE(d.optimal.polish.attempted);
  EXPECT_TRUE(d.optimal.polish.closes);
  EXPECT_TRUE(reflight_closes(d.optimal.polish.reflight, DroMissionOptions{}.polish.criterion));
  // The polish moves the optimum within its tolerances only.
  EXPECT_NEAR(d.polished_propellant_kg, d.optimal_propellant_kg, 1e-3);
  // Held: the DRO coast's positions and epochs, and the DRO arrival and departure epochs.
  const auto& pts = d.optimal.solved.points;
  ASSERT_EQ(pts.size(), c.finite.solved.points.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto& f = c.finite.solved.points[k];
    if (f.name.rfind("dro-", 0) == 0) {
      EXPECT_EQ((pts[k].r - f.r).norm(), 0.0) << f.name;
    }
    if (f.name.rfind("dro-", 0) == 0 || f.name == "DRI" || f.name == "DRD") {
      EXPECT_EQ(pts[k].t, f.t) << f.name;
    }
  }
}

TEST(DroOptimization, RejectsOptionsTheMissionHasNoUseFor) {
  TrajectoryOptimizationOptions si;
  si.smoothing = {1.0};
  EXPECT_THROW((void)dro_nondimensional_options(DroMissionOptions{}, si), tk::InputError);
}

// hold_arrival_epoch: the last point's epoch is no longer a variable, and the answer arrives
// when the start does (one Ipopt iteration each, enough to see the NLP).
TEST(DroOptimization, HoldArrivalEpochTakesTheArrivalEpochAway) {
  const auto& c = mission();
  ASSERT_EQ(c.finite.solved.result.status, tk::SolveStatus::Converged);
  DroOptimizationSpec spec = test::dro_optimization_spec();
  spec.options.max_iterations = 1;
  const DroOptimization free_end = optimize_dro_mission(DroMissionOptions{}, c, spec, 2);
  spec.hold_arrival_epoch = true;
  const DroOptimization held = optimize_dro_mission(DroMissionOptions{}, c, spec, 2);
  EXPECT_EQ(held.optimization.variables, free_end.optimization.variables - 1);
  ASSERT_FALSE(held.optimization.solved.points.empty());
  EXPECT_EQ(held.optimization.solved.points.back().t, c.finite.solved.points.back().t);
}

// The fixed-time optimum's arrival sensitivity (the envelope theorem, optimize_dro_mission)
// against central differences of fixed-time optima solved at arrivals moved by ±30 min
// (arrival_epoch_shift_s: the start re-converged there, then optimized).
TEST(DroOptimization, ArrivalSensitivityIsTheSlopeOfTheFixedTimeOptima) {
  const auto& c = mission();
  ASSERT_EQ(c.finite.solved.result.status, tk::SolveStatus::Converged);
  DroOptimizationSpec spec = test::dro_optimization_spec();
  spec.hold_arrival_epoch = true;
  auto at = [&](double shift_s) {
    spec.arrival_epoch_shift_s = shift_s;
    return optimize_dro_mission(DroMissionOptions{}, c, spec, 2);
  };
  const double h = 1800.0;
  const DroOptimization mid = at(0.0), later = at(h), earlier = at(-h);
  for (const auto* d : {&mid, &later, &earlier}) {
    ASSERT_EQ(d->optimization.status, tk::SolveStatus::Converged) << d->optimization.message;
  }
  ASSERT_TRUE(mid.arrival_sensitivity_kg_per_h.has_value());
  // The shifted starts arrive where asked and re-converged from the mission.
  EXPECT_NEAR(
      (later.optimization.solved.points.back().t - mid.optimization.solved.points.back().t) *
          DroMissionOptions{}.system.time_s,
      h, 1e-6);
  EXPECT_GT(later.shift_iterations, 0);
  EXPECT_DOUBLE_EQ(later.unshifted_propellant_kg, mid.feasible_propellant_kg);
  const double slope =
      (later.optimal_propellant_kg - earlier.optimal_propellant_kg) / (2.0 * h / 3600.0);
  std::printf(
      "  arrival sensitivity %.6f kg/h, central difference of the optima %.6f kg/h "
      "(%.4f / %.4f / %.4f kg; later %.6f, earlier %.6f kg/h)\n",
      *mid.arrival_sensitivity_kg_per_h, slope, earlier.optimal_propellant_kg,
      mid.optimal_propellant_kg, later.optimal_propellant_kg,
      later.arrival_sensitivity_kg_per_h.value_or(0.0),
      earlier.arrival_sensitivity_kg_per_h.value_or(0.0));
  EXPECT_NEAR(*mid.arrival_sensitivity_kg_per_h, slope, 0.01 * std::abs(slope));
}

// A shift that would put the arrival before the point it is spread from (DRD, whose epoch the
// held DRO fixes), or one without the arrival held, is refused with the reason.
TEST(DroOptimization, ArrivalShiftOutOfReachIsRefused) {
  const auto& c = mission();
  ASSERT_EQ(c.finite.solved.result.status, tk::SolveStatus::Converged);
  DroOptimizationSpec spec = test::dro_optimization_spec();
  spec.hold_arrival_epoch = true;
  spec.arrival_epoch_shift_s = -1e8;  // three years earlier
  try {
    (void)optimize_dro_mission(DroMissionOptions{}, c, spec, 2);
    FAIL() << "no throw";
  } catch (const tk::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("moves the arrival before DRD"), std::string::npos)
        << e.what();
  }
  spec.hold_arrival_epoch = false;
  spec.arrival_epoch_shift_s = 3600.0;
  EXPECT_THROW((void)optimize_dro_mission(DroMissionOptions{}, c, spec, 2), tk::InputError);
}
