// Low-thrust arcs of the two-level targeter in the CR3BP (York & Howell, TLT-LT): throttle-angle
// controls T = T_max sin²γ [cos α cos β, sin α cos β, sin β] constant in the rotating or the
// inertial frame, thrust arcs (the whole arc thrusts) and split arcs, and Level I with v^+ in
// the design (eq. 8). Checked: the arc STM and control partials block by block against central
// differences, Level I, the Level II DF = U V through thrust and split arcs against differences
// through Level I (mass terms and the γ dependence of the propellant included), and a solve
// whose answer re-flies.
#include <gtest/gtest.h>

#include <cmath>

#include "derivative_check.hpp"
#include "design_vector.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/finite_thrust.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;
using targetkit::test_support::check_jacobian;
using targetkit::test_support::DerivativeCheckOptions;

using Cr3bpArcs = ModelArcPropagator<dynamics::Cr3bp>;

std::shared_ptr<Cr3bpArcs> cr3bp_propagator() {
  propagation::IntegratorOptions o;
  o.rel_tol = 1e-13;
  o.abs_tol = 1e-13;
  o.stm_error_control = false;
  return std::make_shared<Cr3bpArcs>(dynamics::Cr3bp(dynamics::earth_moon()), o, "CR3BP");
}

// York & Howell's engine: 1000 kg, Isp 2000 s, T_max 200 mN (thrust acceleration 0.075 in
// Earth-Moon units: a 0.25 (1.1 d) arc moves the trajectory by ~900 km).
Burn low_thrust(dynamics::ThrustAxes axes, bool whole_arc, bool velocity_design) {
  Burn b;
  b.engine = "electric";
  b.engine_parameters = dynamics::cr3bp_engine(dynamics::earth_moon(), 0.2, 2000.0, 1000.0);
  b.controls = BurnControls::ThrottleAngles;
  b.axes.axes = axes;
  b.axes.reference_time = 0.3;
  b.angles = Vec3(0.45 * M_PI, 0.7, -0.2);
  b.duration = 0.25;
  b.whole_arc = whole_arc;
  b.velocity_design = velocity_design;
  return b;
}

// A state near the Earth-Moon L1 point, moving along the y axis (a planar Lyapunov-like arc).
Vec6 l1_state() {
  Vec6 x;
  x << 0.82, 0.0, 0.01, 0.0, 0.13, 0.0;
  return x;
}

class LowThrustArc : public ::testing::TestWithParam<std::tuple<dynamics::ThrustAxes, bool>> {};

TEST_P(LowThrustArc, ThrottleAnglePartialsMatchFiniteDifferencesBlockByBlock) {
  // Not a structured binding: the lambda below captures `whole` (clang 14 cannot).
  const dynamics::ThrustAxes axes = std::get<0>(GetParam());
  const bool whole = std::get<1>(GetParam());
  const auto prop = cr3bp_propagator();
  const Burn b0 = low_thrust(axes, whole, false);
  const double t0 = 0.1;
  const double t1 = whole ? t0 + b0.duration : t0 + 0.6;
  const Vec6 x0 = l1_state();
  const double m0 = 1.0;
  const ArcEnd end = prop->propagate_burn(t0, x0, m0, b0, t1, true);
  ASSERT_TRUE(end.burn);
  EXPECT_NEAR(end.mass, m0 - b0.propellant(), 1e-13);  // dm/dt = -T_max sin²γ / c
  EXPECT_LT(b0.propellant(), 1e-2);
  auto fun = [&](const VecX& y) {
    Burn b = b0;
    b.angles = y.segment<3>(7);
    b.duration = y[10];
    const double t_start = y[11];
    const double t_end = whole ? t_start + b.duration : t1;
    const ArcEnd e = prop->propagate_burn(t_start, y.head<6>(), y[6], b, t_end, false);
    VecX s(7);
    s << e.x, e.mass;
    return s;
  };
  VecX y(12);
  y << x0, m0, b0.angles, b0.duration, t0;
  // Analytic columns: stm7 for (r, v, m), the control and duration partials, and for t0 with
  // the burn moving along at fixed t1: -stm7 f0 + d/dduration. For a thrust arc t1 moves with
  // the burn end: the duration column gains the end derivative of the thrusting state, and the
  // t0 column is -stm7 f0 + d/dduration with t1 = t0 + duration (duration fixed).
  MatX analytic(7, 12);
  analytic.leftCols(7) = end.stm7;
  analytic.middleCols(7, 4) = end.burn_partials;
  analytic.col(11) = -end.stm7 * end.start_derivative + end.burn_partials.col(3);
  if (whole) {
    // s(t0 + Δt): d/dΔt = ∂/∂Δt at fixed t1 + f_coast(t1) (moving t1 on the coast that would
    // follow) = f_thrust(t1); d/dt0 = -stm7 f0 + that end derivative.
    const Vec7 f_end = [&] {
      Vec7 f;
      f.head<6>() = prop->derivative(t1, end.x);
      f[6] = 0.0;
      return f;
    }();
    analytic.col(10) += f_end;
    analytic.col(11) += f_end;
  }
  level2_fd::expect_column_blocks(fun, y, analytic,
                                  {{"position", 0, 3},
                                   {"velocity", 3, 3},
                                   {"mass", 6, 1},
                                   {"gamma alpha beta", 7, 3},
                                   {"duration", 10, 1},
                                   {"start epoch", 11, 1}},
                                  VecX::Constant(12, 1e-6), 1e-6, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(AxesAndArcType, LowThrustArc,
                         ::testing::Combine(::testing::Values(dynamics::ThrustAxes::Model,
                                                              dynamics::ThrustAxes::Inertial),
                                            ::testing::Bool()));

// P0 (position held) thrust arc with v^+ designed, P1 coast, P2 split arc with v^+ designed,
// P3 thrust arc with v^+ = v^-, P4 end. Reference: fly the arcs once and place the points on
// that trajectory, then perturb the guess.
struct LowThrustProblem {
  std::shared_ptr<Cr3bpArcs> prop = cr3bp_propagator();
  std::vector<PatchPoint> pts;
  explicit LowThrustProblem(dynamics::ThrustAxes axes) {
    const double times[5] = {0.0, 0.3, 0.6, 1.0, 1.3};
    pts.resize(5);
    for (int i = 0; i < 5; ++i) {
      pts[static_cast<std::size_t>(i)].name = "P" + std::to_string(i);
      pts[static_cast<std::size_t>(i)].t = times[i];
    }
    pts[0].burn = low_thrust(axes, true, true);
    pts[2].burn = low_thrust(axes, false, true);
    pts[2].burn->angles = Vec3(0.4 * M_PI, -1.0, 0.1);
    pts[2].burn->duration = 0.2;
    pts[3].burn = low_thrust(axes, true, false);
    pts[3].burn->angles = Vec3(0.3 * M_PI, 2.0, 0.0);
    Vec6 x = l1_state();
    double m = 1.0;
    pts[0].mass = 1.0;
    pts[0].free_position = {false, false, false};
    pts[0].free_epoch = false;
    for (std::size_t k = 0; k < 5; ++k) {
      auto& p = pts[k];
      p.r = x.head<3>();
      p.v_minus = p.v_plus = x.tail<3>();
      if (k == 4) break;
      const double t1 = pts[k + 1].t;
      if (p.burn) {
        if (p.burn->whole_arc) p.burn->duration = t1 - p.t;
        const ArcEnd e = prop->propagate_burn(p.t, x, m, *p.burn, t1, false);
        x = e.x;
        m = e.mass;
      } else {
        x = prop->propagate(p.t, x, t1, false).x;
      }
    }
    // Perturb: other throttles and angles, moved interior positions (~100-300 km; the thrust
    // arc P3 -> P4 without a velocity design reaches only ~0.003 (1,300 km) around its ballistic
    // end).
    pts[0].burn->angles += Vec3(0.02, 0.05, -0.03);
    pts[2].burn->angles += Vec3(-0.03, 0.04, 0.02);
    pts[2].burn->duration = 0.22;
    pts[3].burn->angles += Vec3(0.02, -0.05, 0.01);
    for (int i = 1; i < 5; ++i) pts[static_cast<std::size_t>(i)].r += Vec3(2e-4 * i, -4e-4, 2e-4);
  }
};

TEST(LowThrustLevelOne, ConvergesOnVelocityAndThrustDesignAndFeedsTheMassForward) {
  LowThrustProblem pb(dynamics::ThrustAxes::Model);
  TargeterOptions o;
  o.level1.position_tolerance = 1e-11;
  o.level1.max_iterations = 40;
  TwoLevelTargeter tlt(pb.prop, o);
  auto pts = pb.pts;
  const auto l1 = tlt.level1(pts);
  ASSERT_TRUE(l1.converged) << l1.message;
  // Thrust arcs last their whole arc; P3 starts with v^+ = v^-; P2 keeps a designed v^+.
  EXPECT_DOUBLE_EQ(pts[0].burn->duration, pts[1].t - pts[0].t);
  EXPECT_DOUBLE_EQ(pts[3].burn->duration, pts[4].t - pts[3].t);
  EXPECT_EQ((pts[3].v_plus - pts[3].v_minus).norm(), 0.0);
  EXPECT_GT((pts[2].v_plus - pts[2].v_minus).norm(), 1e-6);
  // Independent re-flight of each arc from its own start; the mass chain by the rocket flows.
  double m = 1.0;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto& p = pts[k];
    EXPECT_NEAR(p.mass, m, 1e-14) << k;
    Vec6 x;
    x << p.r, p.v_plus;
    Vec3 r1;
    if (p.burn) {
      r1 = pb.prop->propagate_burn(p.t, x, p.mass, *p.burn, pts[k + 1].t, false).x.head<3>();
      m -= p.burn->propellant();
    } else {
      r1 = pb.prop->propagate(p.t, x, pts[k + 1].t, false).x.head<3>();
    }
    EXPECT_LT((r1 - pts[k + 1].r).norm(), 1e-10) << "arc " << k;
  }
  EXPECT_NEAR(pts[4].mass_minus, m, 1e-14);
}

class LowThrustLevelTwo : public ::testing::TestWithParam<dynamics::ThrustAxes> {};

TEST_P(LowThrustLevelTwo, JacobianUVMatchesFiniteDifferencesThroughLevelOne) {
  LowThrustProblem pb(GetParam());
  TargeterOptions o;
  o.level1.position_tolerance = 1e-13;
  o.level1.max_iterations = 60;
  TwoLevelTargeter tlt(pb.prop, o);
  // ΔV sum and propellant: their rows depend on γ through the mass flow and on the durations.
  tlt.add_constraint(std::make_shared<DeltaVSumLimit>(0.5, 1e-9));
  tlt.add_constraint(std::make_shared<PropellantBudget>(0.5, 1e-9));
  auto base = pb.pts;
  const auto l1 = tlt.level1(base);
  ASSERT_TRUE(l1.converged) << l1.message;
  const VecX slacks = tlt.initial_slacks(base);
  const Level2System sys = tlt.level2_system(base, l1.ends, slacks);
  const auto& lay = sys.layout;
  ASSERT_TRUE(lay.has_burn(0));
  ASSERT_TRUE(lay.has_burn(2));
  ASSERT_TRUE(lay.has_burn(3));
  // Continuity rows at P1 (coast) and P2 (designed v^+), none at P3 (v^+ = v^-); ΔV; budget.
  EXPECT_EQ(sys.f.size(), 3 + 3 + 1 + 1);
  const VecX x = level2_fd::design_vector(lay, base, slacks, 1.0);
  const auto fun = level2_fd::errors_through_level1(tlt, base, slacks, lay, 1.0);
  DerivativeCheckOptions co;
  co.rel_tol = 1e-4;
  co.abs_tol = 1e-7;
  co.steps = VecX::Constant(x.size(), 1e-6);
  const auto rep = check_jacobian(fun, x, sys.df, co);
  EXPECT_TRUE(rep.ok) << rep.text;
}

INSTANTIATE_TEST_SUITE_P(Axes, LowThrustLevelTwo,
                         ::testing::Values(dynamics::ThrustAxes::Model,
                                           dynamics::ThrustAxes::Inertial));

TEST(LowThrustTargeter, RestoresContinuityFromThePerturbedGuessAndTheAnswerReflies) {
  // York & Howell's default design: v^+ with the thrust parameters on every thrust arc (a thrust
  // arc with v^+ = v^- can reach only ~0.003 around its ballistic end, and Level II, which does
  // not see that reach, drives its throttle to the limit).
  LowThrustProblem pb(dynamics::ThrustAxes::Model);
  pb.pts[3].burn->velocity_design = true;
  TargeterOptions o;
  o.level1.position_tolerance = 1e-10;
  o.velocity_tolerance = 1e-9;
  o.weighting = Level2Weighting::MinimumNorm;
  o.position_scale = 1.0;  // nondimensional positions and times weigh alike
  o.time_scale = 1.0;
  TwoLevelTargeter tlt(pb.prop, o);
  const auto res = tlt.solve(pb.pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  EXPECT_LE(res.result.iterations, 10);
  // One continuous propagation from P0 through every arc meets every patch point.
  const auto& q = res.points;
  const auto fly = fly_continuously(*pb.prop, q);
  for (std::size_t k = 1; k < q.size(); ++k) {
    EXPECT_LT((fly.states[k].head<3>() - q[k].r).norm(), 1e-8) << "point " << k;
  }
  EXPECT_NEAR(fly.masses.back(), q.back().mass_minus, 1e-12);
}

}  // namespace
