// Finite-burn arcs of the two-level targeter (Scarritt, Marchand & Weeks sec. III): the burn
// arc's augmented STM and burn partials block by block against central differences, Level I on
// a burn arc, the Level II chain DF = U V through burn arcs and the mass coupling against
// differences through Level I, the burn seed, and the constraint row-count check.
#include <gtest/gtest.h>

#include <cmath>

#include "derivative_check.hpp"
#include "design_vector.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/targeting/burn_seed.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;
using targetkit::test_support::check_jacobian;
using targetkit::test_support::DerivativeCheckOptions;

constexpr double kGm = constants::kGmMoon;

Vec6 state(const Vec3& r, const Vec3& v) {
  Vec6 x;
  x << r, v;
  return x;
}

std::shared_ptr<ModelArcPropagator<dynamics::TwoBody>> moon_propagator() {
  propagation::IntegratorOptions o;
  o.rel_tol = 1e-13;
  o.abs_tol = 1e-9;
  o.stm_error_control = false;
  return std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(dynamics::TwoBody(kGm), o,
                                                                 "two-body Moon");
}

// The Orion initial lunar-orbit state of Scarritt, Marchand & Weeks sec. IV.
Vec6 lunar_state() {
  return state(Vec3(-1236.7970783385588e3, 1268.1142350088496e3, 468.38317094160635e3),
               Vec3(0.0329108058365355e3, 0.589269803607714e3, -1.528058717568413e3));
}

Burn main_engine(dynamics::ThrustAxes axes = dynamics::ThrustAxes::Model) {
  Burn b;
  b.engine = "main";
  b.engine_parameters = dynamics::EngineParameters::from_si(33361.6621, 326.0, 9.81);
  b.axes.axes = axes;
  b.direction = Vec3(0.3, 0.9, -0.2).normalized();
  b.duration = 300.0;
  return b;
}

// Output s(t1) = [r; v; m] of a burn arc as a function of (r0, v0, m0, u, duration, t0).
VecX arc_output(const ArcPropagator& prop, const VecX& y, double t1) {
  Burn b = main_engine(dynamics::ThrustAxes::Model);
  b.direction = y.segment<3>(7);
  b.duration = y[10];
  const ArcEnd e = prop.propagate_burn(y[11], y.head<6>(), y[6], b, t1, false);
  VecX s(7);
  s << e.x, e.mass;
  return s;
}

class BurnArc : public ::testing::TestWithParam<dynamics::ThrustAxes> {};

TEST_P(BurnArc, AugmentedStmAndBurnPartialsMatchFiniteDifferencesBlockByBlock) {
  const auto prop = moon_propagator();
  const Burn b0 = main_engine(GetParam());
  const double t0 = 1000.0, t1 = t0 + 3600.0;
  const Vec6 x0 = lunar_state();
  const double m0 = 20339.9;
  const ArcEnd end = prop->propagate_burn(t0, x0, m0, b0, t1, true);
  ASSERT_TRUE(end.burn);
  EXPECT_NEAR(end.mass, m0 - b0.propellant(), 1e-9 * m0);  // dm/dt = -T/c exactly
  auto fun = [&](const VecX& y) {
    Burn b = b0;
    b.direction = y.segment<3>(7);
    b.duration = y[10];
    const ArcEnd e = prop->propagate_burn(y[11], y.head<6>(), y[6], b, t1, false);
    VecX s(7);
    s << e.x, e.mass;
    return s;
  };
  VecX y(12);
  y << x0, m0, b0.direction, b0.duration, t0;
  // Steps: 1 m, 1 mm/s, 1 kg, 1e-5 in u, 1e-2 s, 1e-2 s.
  VecX steps(12);
  steps << 1, 1, 1, 1e-3, 1e-3, 1e-3, 1.0, 1e-5, 1e-5, 1e-5, 1e-2, 1e-2;
  // Analytic columns: stm7 for (r, v, m), burn partials for (u, duration), and for t0 with
  // the burn moving along: -stm7 f0 + d/dduration.
  MatX analytic(7, 12);
  analytic.leftCols(7) = end.stm7;
  analytic.middleCols(7, 4) = end.burn_partials;
  analytic.col(11) = -end.stm7 * end.start_derivative + end.burn_partials.col(3);
  // The mass row does not depend on u: its differences are rounding of m ~ 2e4 kg over a 1e-5
  // step, ~2e-7 kg (absolute tolerance 1e-6).
  level2_fd::expect_column_blocks(fun, y, analytic,
                                  {{"position", 0, 3},
                                   {"velocity", 3, 3},
                                   {"mass", 6, 1},
                                   {"direction", 7, 3},
                                   {"duration", 10, 1},
                                   {"ignition epoch", 11, 1}},
                                  steps, 2e-6, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(Axes, BurnArc,
                         ::testing::Values(dynamics::ThrustAxes::Model, dynamics::ThrustAxes::Vnb));

// ModelArcPropagator::sample flies one propagation through the dense output: its samples
// are the closed-form Kepler states at the requested times (the base class's restart at
// every sample gives the same to the integrator's tolerance), the first x0 and the last t1.
TEST(ArcSampling, DenseOutputSamplesAreTheKeplerStates) {
  const auto prop = moon_propagator();
  const Vec6 x0 = lunar_state();
  const double t0 = 1000.0, t1 = t0 + 9000.0;  // more than one lunar orbit
  const auto s = prop->sample(t0, x0, t1, 24);
  const auto restarted = prop->ArcPropagator::sample(t0, x0, t1, 24);
  ASSERT_EQ(s.size(), 24U);
  ASSERT_EQ(restarted.size(), 24U);
  EXPECT_EQ(s.front().first, t0);
  EXPECT_EQ(s.front().second, x0);
  EXPECT_EQ(s.back().first, t1);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const double t = t0 + (t1 - t0) * static_cast<double>(i) / 23.0;
    EXPECT_NEAR(s[i].first, t, 1e-9 * t1);
    const Vec6 exact = propagation::kepler_propagate(kGm, x0, s[i].first - t0);
    EXPECT_LT((s[i].second.head<3>() - exact.head<3>()).norm(), 1e-3) << "sample " << i;
    EXPECT_LT((s[i].second.tail<3>() - exact.tail<3>()).norm(), 1e-6) << "sample " << i;
    EXPECT_LT((s[i].second - restarted[i].second).head<3>().norm(), 1e-3) << "sample " << i;
  }
  EXPECT_THROW((void)prop->sample(t0, x0, t1, 1), InputError);
  const auto still = prop->sample(t0, x0, t0, 3);
  ASSERT_EQ(still.size(), 3U);
  EXPECT_EQ(still.back().second, x0);
}

// ModelArcPropagator::sample_arc flies the burn and the coast after it once each through the
// dense output; the base class flies piece by piece. Same times, flags and masses, and states
// to the integrator's tolerance, in inertial and VNB axes.
TEST(ArcSampling, SplitArcSamplesMatchThePieceByPieceFlight) {
  const auto prop = moon_propagator();
  const Vec6 x0 = lunar_state();
  const double t0 = 2000.0, t1 = t0 + 5000.0;
  for (const auto axes : {dynamics::ThrustAxes::Model, dynamics::ThrustAxes::Vnb}) {
    const Burn b = main_engine(axes);
    for (const Burn* burn : {&b, static_cast<const Burn*>(nullptr)}) {
      const auto dense = prop->sample_arc(t0, x0, 20000.0, burn, t1, 24);
      const auto pieces = prop->ArcPropagator::sample_arc(t0, x0, 20000.0, burn, t1, 24);
      ASSERT_EQ(dense.size(), pieces.size());
      ASSERT_EQ(dense.size(), burn ? 24U + 20U : 24U);
      int thrusting = 0;
      for (std::size_t i = 0; i < dense.size(); ++i) {
        EXPECT_EQ(dense[i].t, pieces[i].t);
        EXPECT_EQ(dense[i].thrusting, pieces[i].thrusting) << "sample " << i;
        EXPECT_NEAR(dense[i].mass, pieces[i].mass, 1e-9) << "sample " << i;
        EXPECT_LT((dense[i].x - pieces[i].x).head<3>().norm(), 1e-3) << "sample " << i;
        EXPECT_LT((dense[i].x - pieces[i].x).tail<3>().norm(), 1e-6) << "sample " << i;
        thrusting += dense[i].thrusting ? 1 : 0;
      }
      // 19 inside the burn, its end and the one equally spaced sample (217 s) inside it.
      EXPECT_EQ(thrusting, burn ? 21 : 0);
      if (burn) EXPECT_LT(dense.back().mass, 20000.0 - 1000.0);
    }
  }
}

TEST(BurnArc, RejectsABurnThatDoesNotFitAndAPropagatorWithoutBurns) {
  const auto prop = moon_propagator();
  Burn b = main_engine();
  b.duration = 4000.0;
  EXPECT_THROW(
      {
        try {
          (void)prop->propagate_burn(0.0, lunar_state(), 20000.0, b, 3600.0, true);
        } catch (const InputError& e) {
          EXPECT_NE(std::string(e.what()).find("end by the next patch point"), std::string::npos)
              << e.what();
          throw;
        }
      },
      InputError);
}

// A braking burn held in VNB axes at a slow apoapsis (150 m/s, 20,000 km from the Moon; the
// main engine's 300 s give ~500 m/s against the velocity) reaches zero speed, where the VNB axes
// are undefined: the error says so instead of only reporting the integrator's failure. The same
// burn in inertial axes flies through.
TEST(BurnArc, BrakingThroughZeroSpeedInVnbAxesIsNamed) {
  const auto prop = moon_propagator();
  const Vec6 x0 = state(Vec3(20000e3, 0.0, 0.0), Vec3(0.0, 150.0, 0.0));
  Burn b = main_engine(dynamics::ThrustAxes::Vnb);
  b.direction = Vec3(-1.0, 0.0, 0.0);
  EXPECT_THROW(
      {
        try {
          (void)prop->propagate_burn(0.0, x0, 20339.9, b, 3600.0, false);
        } catch (const NumericalError& e) {
          const std::string what = e.what();
          EXPECT_NE(what.find("held in VNB axes"), std::string::npos) << what;
          EXPECT_NE(what.find("times the speed at ignition"), std::string::npos) << what;
          throw;
        }
      },
      NumericalError);
  b.axes.axes = dynamics::ThrustAxes::Model;
  b.direction = Vec3(0.0, -1.0, 0.0);
  const ArcEnd end = prop->propagate_burn(0.0, x0, 20339.9, b, 3600.0, false);
  EXPECT_LT(end.x[4], -300.0);  // flown through: the velocity reversed
}

// A burn problem on a lunar orbit: P0 held, a burn at P1 raising the orbit, coasts after.
struct BurnProblem {
  std::shared_ptr<ModelArcPropagator<dynamics::TwoBody>> prop = moon_propagator();
  std::vector<PatchPoint> pts;
  BurnProblem() {
    const Vec6 x0 = lunar_state();
    const double t0 = 0.0;
    const double times[5] = {0.0, 1200.0, 4000.0, 8000.0, 12000.0};
    // Reference: fly the burn once, then place the patch points on that trajectory.
    Burn b = main_engine();
    const Vec6 x1 = propagation::kepler_propagate(kGm, x0, times[1] - t0);
    b.direction = x1.tail<3>().normalized();
    b.duration = 150.0;
    for (int i = 0; i < 5; ++i) {
      PatchPoint p;
      p.name = "P" + std::to_string(i);
      p.t = times[i];
      pts.push_back(p);
    }
    pts[0].r = x0.head<3>();
    pts[0].v_plus = pts[0].v_minus = x0.tail<3>();
    pts[0].mass = 20339.9;
    pts[0].free_position = {false, false, false};
    pts[0].free_epoch = false;
    pts[1].r = x1.head<3>();
    pts[1].v_plus = pts[1].v_minus = x1.tail<3>();
    pts[1].burn = b;
    ArcEnd e = prop->propagate_burn(times[1], x1, 20339.9, b, times[2], false);
    Vec6 x = e.x;
    for (int i = 2; i < 5; ++i) {
      if (i > 2) x = prop->propagate(times[i - 1], x, times[i], false).x;
      pts[static_cast<std::size_t>(i)].r = x.head<3>();
      pts[static_cast<std::size_t>(i)].v_plus = pts[static_cast<std::size_t>(i)].v_minus =
          x.tail<3>();
    }
    // Perturb the guess: a longer burn in another direction, moved interior positions.
    pts[1].burn->duration = 170.0;
    pts[1].burn->direction = (b.direction + Vec3(0.05, -0.03, 0.02)).normalized();
    for (int i = 2; i < 5; ++i) pts[static_cast<std::size_t>(i)].r += Vec3(2e3 * i, -1e3, 5e2);
  }
};

TEST(BurnLevelOne, ConvergesOnTheBurnDirectionAndDuration) {
  BurnProblem pb;
  TargeterOptions o;
  o.level1.position_tolerance = 1e-6;
  TwoLevelTargeter tlt(pb.prop, o);
  auto pts = pb.pts;
  const auto l1 = tlt.level1(pts);
  ASSERT_TRUE(l1.converged) << l1.message;
  // Independent check: re-fly P0 -> P2 continuously and compare with P2's position.
  const auto& p1 = pts[1];
  EXPECT_NEAR((p1.v_plus - p1.v_minus).norm(), 0.0, 0.0);  // v^+ overwritten by v^-
  const Vec6 a = pb.prop->propagate(pts[0].t, state(pts[0].r, pts[0].v_plus), p1.t, false).x;
  const ArcEnd e = pb.prop->propagate_burn(p1.t, a, pts[0].mass, *p1.burn, pts[2].t, false);
  EXPECT_LT((e.x.head<3>() - pts[2].r).norm(), 1e-5);
  EXPECT_NEAR(pts[2].mass_minus, pts[0].mass - p1.burn->propellant(), 1e-9);
}

TEST(BurnLevelTwo, JacobianUVMatchesFiniteDifferencesThroughLevelOne) {
  // Two burns (mass coupling of the second on the first, eqs. 46-49), continuity, ΔV sum,
  // propellant budget.
  BurnProblem pb;
  auto pts = pb.pts;
  Burn b2 = main_engine();
  b2.duration = 60.0;
  b2.direction = pts[3].v_plus.normalized();
  pts[3].burn = b2;
  TargeterOptions o;
  o.level1.position_tolerance = 1e-7;
  o.level1.max_iterations = 60;
  TwoLevelTargeter tlt(pb.prop, o);
  tlt.add_constraint(std::make_shared<DeltaVSumLimit>(900.0, 1e-3));
  tlt.add_constraint(std::make_shared<PropellantBudget>(5000.0, 1e-3));
  auto base = pts;
  const auto l1 = tlt.level1(base);
  ASSERT_TRUE(l1.converged) << l1.message;
  const VecX slacks = tlt.initial_slacks(base);
  const Level2System sys = tlt.level2_system(base, l1.ends, slacks);
  const auto& lay = sys.layout;
  ASSERT_TRUE(lay.has_burn(1));
  ASSERT_TRUE(lay.has_burn(3));
  ASSERT_FALSE(lay.has_burn(2));
  // Positions in km.
  const VecX x = level2_fd::design_vector(lay, base, slacks, 1e3);
  VecX scale = VecX::Ones(lay.design_size());
  for (int i = 0; i < lay.point_count(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (lay.design_r(i, c) >= 0) scale[lay.design_r(i, c)] = 1e3;
    }
  }
  const auto fun = level2_fd::errors_through_level1(tlt, base, slacks, lay, 1e3);
  DerivativeCheckOptions co;
  co.rel_tol = 1e-4;
  co.abs_tol = 1e-6;
  VecX steps = VecX::Constant(x.size(), 1e-2);  // 10 m, 0.01 s
  co.steps = steps;
  const auto rep = check_jacobian(fun, x, sys.df * scale.asDiagonal(), co);
  EXPECT_TRUE(rep.ok) << rep.text;
  // Rows: continuity at P2 and P4... P4 is the last point: continuity at P2 only (P1, P3 burn).
  EXPECT_EQ(sys.f.size(), 3 + 1 + 1);
}

TEST(BurnTargeter, SolvesTheTwoBurnProblemAndTheAnswerReflies) {
  BurnProblem pb;
  auto pts = pb.pts;
  TargeterOptions o;
  o.level1.position_tolerance = 1e-4;
  o.velocity_tolerance = 1e-4;
  TwoLevelTargeter tlt(pb.prop, o);
  tlt.add_constraint(std::make_shared<FixedVelocity>(0, pts[0].v_plus, true, 1e-6));
  const auto res = tlt.solve(pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  // Re-fly from P0 continuously and compare with every patch point.
  const auto& q = res.points;
  const auto fly = fly_continuously(*pb.prop, q);
  for (std::size_t k = 1; k < q.size(); ++k) {
    EXPECT_LT((fly.states[k].head<3>() - q[k].r).norm(), 1e-2) << "point " << k;
  }
}

TEST(BurnSeed, DurationFromTheRocketEquationAndDirectionAlongTheImpulse) {
  const auto prop = moon_propagator();
  std::vector<PatchPoint> pts(4);
  const Vec6 x0 = lunar_state();
  for (int i = 0; i < 4; ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    p.name = "P" + std::to_string(i);
    p.t = 3000.0 * i;
    const Vec6 x = propagation::kepler_propagate(kGm, x0, p.t);
    p.r = x.head<3>();
    p.v_minus = p.v_plus = x.tail<3>();
  }
  pts[0].mass = 20000.0;
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  pts[1].maneuver = true;
  const Vec3 dv(100.0, -200.0, 50.0);
  pts[1].v_plus += dv;
  BurnSeedRequest rq{1, main_engine()};
  const BurnSeed seed = seed_finite_burns(*prop, pts, {rq});
  ASSERT_EQ(seed.burn_points.size(), 1u);
  const PatchPoint& b = seed.points[static_cast<std::size_t>(seed.burn_points[0])];
  ASSERT_TRUE(b.burn);
  // Rocket equation by hand: m (1 - exp(-|dv| / c)) / mdot, c = 326 * 9.81.
  const double c = 326.0 * 9.81;
  const double mdot = 33361.6621 / c;
  const double expected = 20000.0 * (1.0 - std::exp(-dv.norm() / c)) / mdot;
  EXPECT_NEAR(b.burn->duration, expected, 1e-9 * expected);
  EXPECT_NEAR(b.burn->delta_v(20000.0), dv.norm(), 1e-9 * dv.norm());
  EXPECT_LT((b.burn->direction - dv.normalized()).norm(), 1e-12);
  EXPECT_NEAR(b.t, 3000.0 - 0.5 * expected, 1e-9);  // centred on the impulse
  EXPECT_FALSE(b.maneuver);
  // The pre-burn state is the coast state at the ignition epoch.
  const Vec6 xi = propagation::kepler_propagate(kGm, x0, b.t);
  EXPECT_LT((b.r - xi.head<3>()).norm(), 1e-3);
}

TEST(BurnSeed, RefusesABurnThatOverrunsTheLastPatchPoint) {
  const auto prop = moon_propagator();
  std::vector<PatchPoint> pts(3);
  for (int i = 0; i < 3; ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    p.name = "P" + std::to_string(i);
    p.t = 600.0 * i;
    const Vec6 x = propagation::kepler_propagate(kGm, lunar_state(), p.t);
    p.r = x.head<3>();
    p.v_plus = p.v_minus = x.tail<3>();
  }
  pts[0].mass = 20000.0;
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  pts[1].maneuver = true;
  pts[1].v_plus += Vec3(0.0, 0.0, 5000.0);  // 5 km/s: a 1515 s burn, the points are 600 s apart
  try {
    (void)seed_finite_burns(*prop, pts, {{1, main_engine()}});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "burn seed: patch point 2 (P2) lies inside a seeded burn and cannot be removed "
              "(held, first, last or a maneuver)");
  }
}

// A constraint that declares two rows and writes one.
class ShortConstraint final : public Constraint {
 public:
  [[nodiscard]] std::string name() const override { return "short"; }
  [[nodiscard]] int rows() const override { return 2; }
  void validate(const std::vector<PatchPoint>&) const override {}
  void evaluate(const ConstraintContext&, Eigen::Ref<VecX> f, Eigen::Ref<MatX>) const override {
    f[0] = 0.0;
  }
  [[nodiscard]] VecX tolerances() const override { return VecX::Ones(2); }
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext&) const override {
    return {};
  }
};

TEST(LevelTwo, ConstraintThatWritesFewerRowsThanItDeclaresIsAnError) {
  BurnProblem pb;
  TwoLevelTargeter tlt(pb.prop);
  tlt.add_constraint(std::make_shared<ShortConstraint>());
  auto pts = pb.pts;
  const auto l1 = tlt.level1(pts);
  ASSERT_TRUE(l1.converged) << l1.message;
  try {
    (void)tlt.level2_system(pts, l1.ends, VecX());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "Level II: constraint 'short' declares 2 rows but did not write row 1");
  }
}

}  // namespace
