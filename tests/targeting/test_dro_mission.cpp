// The EM-1-like DRO mission (York & Howell, "Translunar Finite Burn Mission" and "Thrust
// Parameter Continuation"): the generated impulsive reference, the finite-burn mission from it,
// and the pieces of the continuation.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/body.hpp"
#include "targetkit/targeting/dro_mission.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"

namespace tk = targetkit;
using namespace targetkit::targeting;

namespace {

struct Mission {
  DroMissionOptions o;
  DroImpulsiveReference ref;
  CustomSolution impulsive;
  CustomProblemSpec finite;
  CustomSolution solved;
};

const Mission& mission() {
  static const Mission kMission = [] {
    Mission x;
    x.ref = build_dro_reference(x.o);
    x.impulsive = solve_custom_problem(x.ref.spec);
    x.finite = dro_finite_burn_problem(x.o, x.ref.spec, x.impulsive.solved.points, x.ref.events);
    x.solved = solve_custom_problem(x.finite);
    return x;
  }();
  return kMission;
}

double moon_distance_km(const DroMissionOptions& o, const tk::Vec3& r) {
  return (r - tk::Vec3(1.0 - o.system.mu, 0.0, 0.0)).norm() * o.system.length_m / 1000.0;
}

}  // namespace

TEST(DroMission, ImpulsiveReferenceMeetsTheMissionByConstruction) {
  const auto& m = mission();
  const auto& o = m.o;
  ASSERT_EQ(m.impulsive.solved.result.status, tk::SolveStatus::Converged)
      << m.impulsive.solved.result.message;
  const auto& pts = m.impulsive.solved.points;
  const auto& ev = m.ref.events;
  const double moon_r_km = tk::body_data(tk::Body::Moon).radius / 1000.0;
  for (const int k : {ev.opf, ev.rpf}) {
    const auto& p = pts[static_cast<std::size_t>(k)];
    // 100 km above the Moon and at an apse (velocity normal to the Moon-relative position).
    EXPECT_NEAR(moon_distance_km(o, p.r) - moon_r_km, o.flyby_altitude_km, 1e-3) << p.name;
    const tk::Vec3 rho = p.r - tk::Vec3(1.0 - o.system.mu, 0.0, 0.0);
    EXPECT_LT(std::abs(rho.normalized().dot(p.v_plus.normalized())),
              std::sin(o.apse_tolerance_deg * M_PI / 180.0))
        << p.name;
  }
  // The DRI and DRD points lie on the DRO (and in it after DRI, before DRD).
  const auto& dri = pts[static_cast<std::size_t>(ev.dri)];
  EXPECT_NEAR(tk::dynamics::Cr3bp(o.system.mu).jacobi_constant(make_state(dri.r, dri.v_plus)),
              m.ref.dro.jacobi, 1e-9);
  // The return leg mirrors the outbound one: equal impulses in pairs (CR3BP symmetry).
  const double v = o.system.velocity_mps();
  const double opf = delta_v(pts[static_cast<std::size_t>(ev.opf)]).norm() * v;
  const double rpf = delta_v(pts[static_cast<std::size_t>(ev.rpf)]).norm() * v;
  const double dri_dv = delta_v(dri).norm() * v;
  const double drd = delta_v(pts[static_cast<std::size_t>(ev.drd)]).norm() * v;
  EXPECT_NEAR(opf, rpf, 1e-3);
  EXPECT_NEAR(dri_dv, drd, 1e-3);
  // Lunar flyby impulses of an EM-1-like mission: a few hundred m/s at most.
  EXPECT_GT(opf, 10.0);
  EXPECT_LT(opf + dri_dv, 1000.0);
  // The departure is near the Earth and the arrival its mirror image.
  const tk::Vec3 earth(-o.system.mu, 0.0, 0.0);
  EXPECT_LT((pts.front().r - earth).norm() * o.system.length_m / 1000.0, 150000.0);
  EXPECT_NEAR(pts.back().r.y(), -pts.front().r.y(), 1e-9);
}

TEST(DroMission, FiniteBurnGuessFollowsEquation42) {
  const auto& m = mission();
  const auto& o = m.o;
  const double c = o.isp_s * o.g0_mps2 / o.system.velocity_mps();  // nondimensional
  int burns = 0;
  for (std::size_t k = 0; k < m.finite.points.size(); ++k) {
    const auto& p = m.finite.points[k];
    if (!p.burn) continue;
    ++burns;
    const auto& imp = m.impulsive.solved.points[k];
    ASSERT_TRUE(imp.maneuver) << p.name;
    const double dv = delta_v(imp).norm();
    const double thrust = p.burn->engine_parameters.thrust * std::pow(std::sin(0.45 * M_PI), 2);
    // Eq. 42 with m⁺ = 1, written out independently.
    EXPECT_NEAR(p.burn->duration, c / thrust * (1.0 - std::exp(-dv / c)), 1e-12) << p.name;
    EXPECT_DOUBLE_EQ(p.burn->angles[0], 0.45 * M_PI);
    const tk::Vec3 dir(std::cos(p.burn->angles[1]) * std::cos(p.burn->angles[2]),
                       std::sin(p.burn->angles[1]) * std::cos(p.burn->angles[2]),
                       std::sin(p.burn->angles[2]));
    EXPECT_NEAR(dir.dot(delta_v(imp).normalized()), 1.0, 1e-12) << p.name;
    EXPECT_EQ(p.v_plus, imp.v_minus) << p.name;  // v⁺ replaced by v⁻
    EXPECT_FALSE(p.maneuver);
  }
  EXPECT_EQ(burns, 4);
}

TEST(DroMission, FiniteBurnMissionConvergesWithEveryConstraint) {
  const auto& m = mission();
  const auto& r = m.solved.solved.result;
  ASSERT_EQ(r.status, tk::SolveStatus::Converged) << r.message;
  EXPECT_LE(r.iterations, 15);
  int apse = 0, altitude = 0;
  for (const auto& c : r.constraints) {
    EXPECT_TRUE(c.satisfied) << c.name;
    if (c.name.rfind("apse", 0) == 0) ++apse;
    if (c.name.rfind("altitude", 0) == 0) ++altitude;
  }
  EXPECT_EQ(apse, 2);
  EXPECT_EQ(altitude, 2);
  // Independent checks on the answer: the flyby burns start 100 km up (within 1 m) and the
  // final mass is the rocket equation over the four burns' ΔV.
  const auto& pts = m.solved.solved.points;
  const double moon_r_km = tk::body_data(tk::Body::Moon).radius / 1000.0;
  double mass = 1.0;
  for (const auto& p : pts) {
    if (!p.burn) continue;
    if (p.name == "OPF" || p.name == "RPF")
      EXPECT_GE(moon_distance_km(m.o, p.r) - moon_r_km, m.o.flyby_altitude_km - 1e-3);
    const double c = p.burn->engine_parameters.exhaust_velocity;
    EXPECT_NEAR(p.mass, mass, 1e-12) << p.name;
    mass *= std::exp(-p.burn->delta_v(p.mass) / c);
  }
  EXPECT_NEAR(pts.back().mass_minus, mass, 1e-12);
  // Each arc closes to the position tolerance when flown from its patch point.
  const auto d = patch_point_discontinuity(*m.solved.propagator, pts);
  EXPECT_LT(d.position, 1e-7);
}

TEST(DroMission, PolishedMissionRefliesWithinTheTolerances) {
  // Issue 13's acceptance: a re-flight (one continuous propagation from the departure through
  // the four burns) closes every patch point within 1e-8 and 1e-6. The answer at the paper's
  // tolerances misses by 3.3e-5 l* (12.7 km); the polish closes it (measured 3.7e-9 l*).
  const auto& m = mission();
  ASSERT_EQ(m.solved.solved.result.status, tk::SolveStatus::Converged);
  EXPECT_GT(m.solved.reflight.max_position_gap, 1e-6);
  const auto& pl = m.solved.polish;
  ASSERT_TRUE(pl.attempted);
  ASSERT_TRUE(pl.closes) << pl.steps.back().message;
  // Re-flown here, step by step, on the polish's integrator.
  const tk::targeting::ModelArcPropagator<tk::dynamics::Cr3bp> prop(
      tk::dynamics::Cr3bp(m.o.system.mu), m.o.polish.integrator, "polish");
  const auto& pts = pl.solved.points;
  tk::Vec6 x = make_state(pts.front().r, pts.front().v_plus);
  double mass = pts.front().mass;
  double gap_r = 0.0, gap_v = 0.0;
  for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
    const auto& p = pts[k];
    const auto& q = pts[k + 1];
    ASSERT_FALSE(p.maneuver);
    if (p.burn) {
      const auto e = prop.propagate_burn(p.t, x, mass, *p.burn, q.t, false);
      x = e.x;
      mass = e.mass;
    } else {
      x = prop.propagate(p.t, x, q.t, false).x;
    }
    gap_r = std::max(gap_r, (x.head<3>() - q.r).norm());
    gap_v = std::max(gap_v, (x.tail<3>() - (k + 2 == pts.size() ? q.v_minus : q.v_plus)).norm());
  }
  EXPECT_LE(gap_r, 1e-8);
  EXPECT_LE(gap_v, 1e-6);
  // Every constraint of the mission still holds, and the burns are the same to a gram.
  for (const auto& c : pl.solved.result.constraints) EXPECT_TRUE(c.satisfied) << c.name;
  EXPECT_NEAR(pts.back().mass_minus * m.o.mass_kg,
              m.solved.solved.points.back().mass_minus * m.o.mass_kg, 1e-3);
}

TEST(DroMission, ContinuationStepsIspAndThrustDown) {
  const auto& m = mission();
  ASSERT_EQ(m.solved.solved.result.status, tk::SolveStatus::Converged);
  DroContinuationOptions co;
  co.isp_s = {1000, 3000};
  co.thrust_milestone_n = 5000.0;
  co.thrust_floor_n = 5000.0;
  const auto c = continue_dro_mission(m.o, m.finite, m.solved.solved.points, co);
  ASSERT_TRUE(c.reached_milestone) << c.stop_reason;
  ASSERT_GE(c.members.size(), 4u);
  EXPECT_DOUBLE_EQ(c.members.back().thrust_n, 5000.0);
  EXPECT_DOUBLE_EQ(c.members.back().isp_s, 3000.0);
  // A higher Isp retains more mass at the same thrust.
  const auto at_isp = [&](double isp) {
    const DroFamilyMember* found = nullptr;
    for (const auto& mem : c.members)
      if (mem.isp_s == isp && mem.thrust_n == m.o.thrust_n) found = &mem;
    return found;
  };
  ASSERT_NE(at_isp(1000.0), nullptr);
  ASSERT_NE(at_isp(3000.0), nullptr);
  EXPECT_GT(at_isp(3000.0)->retained_fraction, at_isp(1000.0)->retained_fraction);
  EXPECT_GT(at_isp(1000.0)->retained_fraction, c.members.front().retained_fraction);
  // Lower thrust costs more propellant (gravity losses), and no member passes through a body.
  EXPECT_GT(c.members.back().propellant_kg, at_isp(3000.0)->propellant_kg);
  for (const auto& mem : c.members) {
    EXPECT_GT(mem.min_moon_altitude_km, 0.0) << mem.thrust_n;
    EXPECT_GT(mem.min_earth_altitude_km, 0.0) << mem.thrust_n;
  }
  for (const auto& mem : c.members) EXPECT_LE(mem.iterations, co.max_iterations);
  // The continuation's problem keeps the minimum altitudes, and the apse rows unless told not
  // to.
  const auto apse_rows = [](const CustomProblemSpec& p) {
    int n = 0;
    for (const auto& k : p.constraints) n += k.type == CustomConstraintSpec::Type::Apse;
    return n;
  };
  EXPECT_EQ(apse_rows(c.problem), 2);
  EXPECT_EQ(apse_rows(dro_continuation_problem(m.finite, false)), 0);
  EXPECT_EQ(dro_continuation_problem(m.finite, false).constraints.size(),
            m.finite.constraints.size() - 2);
}

// The secant predictor (the last two members extrapolated in ln T_max) is the better guess: down
// to 250 N (step control as usual) the continuation needs fewer solves (members and failed
// attempts) than with the impulse-keeping predictor alone (29 against 34 when measured).
TEST(DroMission, SecantPredictorNeedsFewerSolves) {
  const auto& m = mission();
  ASSERT_EQ(m.solved.solved.result.status, tk::SolveStatus::Converged);
  DroContinuationOptions co;
  co.isp_s = {500, 1000, 1500, 2000, 2500, 3000};
  co.thrust_milestone_n = 250.0;
  co.thrust_floor_n = 250.0;
  const auto solves = [&](bool secant) {
    DroContinuationOptions c = co;
    c.secant_predictor = secant;
    const auto f = continue_dro_mission(m.o, m.finite, m.solved.solved.points, c);
    EXPECT_TRUE(f.reached_milestone) << f.stop_reason;
    int n = 0;
    for (const auto& mem : f.members) n += 1 + mem.failed_attempts;
    return n;
  };
  EXPECT_LT(solves(true), solves(false));
}

TEST(DroMission, InvalidOptionsAreNamed) {
  DroMissionOptions o;
  o.dro_x_km = 100.0;  // inside the Moon
  EXPECT_THROW(
      {
        try {
          validate(o);
        } catch (const tk::InputError& e) {
          EXPECT_NE(std::string(e.what()).find("dro_x_km"), std::string::npos) << e.what();
          throw;
        }
      },
      tk::InputError);
  DroMissionOptions p;
  p.thrust_n = 0.01;  // eq. 42's burns no longer fit their arcs
  const auto ref = build_dro_reference(p);
  const auto imp = solve_custom_problem(ref.spec);
  EXPECT_THROW((void)dro_finite_burn_problem(p, ref.spec, imp.solved.points, ref.events),
               tk::InputError);
}
