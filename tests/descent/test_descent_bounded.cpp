// Bounded thrust acceleration (Rea & Bishop section IX) against the Ipopt reference, the
// guidance law, and the allocation-free guidance call.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>

#include "descent_cases.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/descent/bounded.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/descent/reference/ipopt_descent.hpp"

using namespace targetkit;
using namespace targetkit::descent;
using namespace targetkit::descent::reference;

// Counting global operator new: the guidance call must not allocate.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

using descent_cases::kDeg;
using descent_cases::table1;

void expect_bounded_matches_ipopt(const DescentProblem& p, const char* what) {
  const DescentSolution b = solve_bounded_acceleration(p);
  ASSERT_TRUE(b.ok()) << what;
  const DescentSolution c = solve_constant_acceleration(p);
  ASSERT_TRUE(c.ok()) << what;
  EXPECT_LE(b.performance_index, c.performance_index + 1e-9) << what;
  IpoptDescentOptions o;
  o.constant_accel = false;
  o.segments = 80;
  const IpoptDescentResult r = solve_ipopt(p, o);
  ASSERT_TRUE(r.converged) << what << " Ipopt status " << r.ipopt_status;
  EXPECT_NEAR(b.time_of_flight, r.tau, 0.05) << what;
  EXPECT_NEAR(b.performance_index, r.performance_index, 1e-3 * r.performance_index) << what;
  EXPECT_LT(b.position_miss, 1e-3) << what;
}

}  // namespace

TEST(DescentBounded, Table1MaxMinMaxMatchesIpopt) {
  // Table 1 state, a_T in [1.0, 5.5] m/s^2: the optimum is max-min-max.
  const DescentProblem p = table1(-21120.0, 1.0);
  expect_bounded_matches_ipopt(p, "Table 1, bounds [1, 5.5]");
  const DescentSolution b = solve_bounded_acceleration(p);
  EXPECT_EQ(b.structure, ThrustStructure::MaxMinMax);
  EXPECT_EQ(b.phase_count, 3);
  EXPECT_DOUBLE_EQ(b.phases[1].accel, 1.0);
}

TEST(DescentBounded, EastVariantMatchesIpopt) {
  expect_bounded_matches_ipopt(table1(-11120.0, 1.0), "east -11120 m, bounds [1, 5.5]");
}

TEST(DescentBounded, SeededRandomStatesMatchIpoptAndNeverExceedConstant) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> un(-1.0, 1.0);
  for (int i = 0; i < 3; ++i) {
    const double north = 3100.0 + 2000.0 * un(rng), east = -16000.0 + 5000.0 * un(rng);
    const Vec6 x =
        topocentric_state(north, east, 6000.0 + 500.0 * un(rng), 350.0 + 10.0 * un(rng),
                          (-18.65 + 2.0 * un(rng)) * kDeg, (104.0 + 5.0 * un(rng)) * kDeg);
    DescentProblem p = table1(-21120.0, 1.5);
    p.position = x.head<3>();
    p.velocity = x.tail<3>();
    expect_bounded_matches_ipopt(p, ("random bounded " + std::to_string(i)).c_str());
  }
}

TEST(DescentBounded, EqualBoundsReduceToConstant) {
  const DescentProblem p = table1(-21120.0, 5.5);
  const DescentSolution b = solve_bounded_acceleration(p);
  const DescentSolution c = solve_constant_acceleration(p);
  ASSERT_TRUE(b.ok());
  EXPECT_DOUBLE_EQ(b.time_of_flight, c.time_of_flight);
}

TEST(DescentBounded, PhasesFromPrimerFollowSwitchingCondition) {
  // eq 17-18: SS = |C_V + C_R tau| ; with C_V = (1.2, 0, 0), C_R = (-0.02, 0, 0), SS dips
  // below 1 for tau in (10, 110): on a 150 s arc the structure is max-min-max.
  std::array<ThrustPhase, 3> ph{};
  ThrustStructure st{};
  const int n = phases_from_primer(Vec3(1.2, 0, 0), Vec3(-0.02, 0.0, 0.0), 150.0, 0.5, 5.0, ph, st);
  ASSERT_EQ(n, 3);
  EXPECT_EQ(st, ThrustStructure::MaxMinMax);
  EXPECT_NEAR(ph[0].tgo_end, 110.0, 1e-9);
  EXPECT_NEAR(ph[1].tgo_end, 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(ph[1].accel, 0.5);
}

TEST(DescentBounded, PerComponentSwitchesAreRejectedByTheBoundedSolver) {
  DescentProblem p = table1(-21120.0, 1.0);
  p.sigma.position = {true, false, true};
  try {
    (void)solve_bounded_acceleration(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              "sigma (eq 6 switches): the bounded-thrust solver supports all position and all "
              "velocity on, or all position off and all velocity on (per-component switches: "
              "constant thrust acceleration only); received position 101 velocity 111");
  }
}

TEST(DescentBounded, InvalidBoundsThrow) {
  DescentProblem p = table1(-21120.0, 6.0);  // a_min > a_max
  try {
    (void)solve_bounded_acceleration(p);
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "accel.min must be <= accel.max = 5.5 m/s^2; received 6");
  }
  p.accel.min = -1.0;
  EXPECT_THROW((void)solve_bounded_acceleration(p), InputError);
}

TEST(DescentGuidance, CommandAndTimeToGoFromTheSolution) {
  const DescentProblem p = table1(-21120.0, 0.0);
  const DescentSolution s = descent_guidance(
      p.position, p.velocity, {p.target_position, p.target_velocity}, p.gravity, {0.0, 5.5});
  ASSERT_TRUE(s.ok());
  const GuidanceCommand c0 = guidance_command(s, 0.0);
  EXPECT_NEAR(c0.thrust_accel.norm(), 5.5, 1e-12);
  EXPECT_NEAR(c0.time_to_go, s.time_of_flight, 1e-12);
  const GuidanceCommand c10 = guidance_command(s, 10.0);
  EXPECT_NEAR(c10.time_to_go, s.time_of_flight - 10.0, 1e-12);
  // re-solving from the state 10 s later gives the same remaining arc (principle of
  // optimality for the uniform-gravity problem)
  const DescentSample x10 = s.state_at(10.0);
  const DescentSolution s2 = descent_guidance(
      x10.position, x10.velocity, {p.target_position, p.target_velocity}, p.gravity, {0.0, 5.5});
  ASSERT_TRUE(s2.ok());
  EXPECT_NEAR(s2.time_of_flight, s.time_of_flight - 10.0, 1e-6);
  EXPECT_LT((guidance_command(s2, 0.0).thrust_accel - c10.thrust_accel).norm(), 1e-6);
}

TEST(DescentGuidance, NanStateThrowsAndUnreachableGivesZeroCommand) {
  EXPECT_THROW((void)descent_guidance(Vec3(0, 0, std::nan("")), Vec3::Zero(), {}, Vec3(0, 0, -1.6),
                                      {0.0, 5.5}),
               InputError);
  const DescentSolution s =
      descent_guidance(Vec3(0, 0, 1000), Vec3(50, 0, 0), {Vec3(1000, 0, 100), Vec3::Zero()},
                       Vec3(0, 0, -1.635), {0.0, 1.0});
  const GuidanceCommand c = guidance_command(s, 0.0);
  EXPECT_EQ(c.status, DescentStatus::Infeasible);
  EXPECT_TRUE(c.thrust_accel.allFinite());
  EXPECT_EQ(c.thrust_accel, Vec3::Zero());
}

TEST(DescentGuidance, GuidanceCallDoesNotAllocate) {
  const DescentProblem p = table1(-21120.0, 0.0);
  const GuidanceTarget tgt{p.target_position, p.target_velocity};
  (void)descent_guidance(p.position, p.velocity, tgt, p.gravity, {0.0, 5.5});  // warm-up
  const long before = g_allocations.load();
  const DescentSolution s = descent_guidance(p.position, p.velocity, tgt, p.gravity, {0.0, 5.5});
  const GuidanceCommand c = guidance_command(s, 3.0);
  const long after = g_allocations.load();
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(c.thrust_accel.allFinite());
  EXPECT_EQ(after - before, 0);
}

// The bounded solve (section IX, a_min <= a_T <= a_max) runs inside the bounded guidance law of
// the landing simulation, so it is held to the same rule: no heap allocation.
TEST(DescentGuidance, BoundedSolveDoesNotAllocate) {
  const DescentProblem p = table1(-11120.0, 1.0);
  (void)solve_bounded_acceleration(p);  // warm-up
  const long before = g_allocations.load();
  const DescentSolution s = solve_bounded_acceleration(p);
  const long after = g_allocations.load();
  EXPECT_TRUE(s.ok());
  EXPECT_EQ(after - before, 0);
}
