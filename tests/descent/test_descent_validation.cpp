// A 20-state smoke runs with the suite. Validation run (disabled by default; run with
//   ./build/tests/test_descent --gtest_also_run_disabled_tests --gtest_filter=*Thousand*
// ): 1000 seeded random states, Table 5 dispersions widened three times around both east
// ranges of Table 1 (ERRATA), analytic constant-acceleration solution (Rea & Bishop section X,
// certified minimum time) against the Ipopt reference. Acceptance of issue 6: tau within
// 0.05 s and performance index within 0.1 %. Progress line on stderr. Ipopt's MUMPS is not
// thread-safe (a second thread aborts in DMUMPS), so the run is split over processes instead:
// TK_VALIDATION_SHARD=k/N solves the states i with i % N == k (all states are drawn first, so
// a state does not depend on the split), e.g. two shells with 0/2 and 1/2. Ipopt gets 2 s of
// CPU per attempt (two attempts); states where it does not converge are counted, not compared.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/reference/ipopt_descent.hpp"

using namespace targetkit;
using namespace targetkit::descent;

namespace {

struct StateResult {
  bool ipopt_converged = false, analytic_ok = false, certified = false;
  double tau = 0.0, j = 0.0, tau_ipopt = 0.0, j_ipopt = 0.0;
};

/// The first `n` states of the seeded draw, analytic against Ipopt; `n` = 1000 is the
/// validation run, 20 the smoke that runs with the suite. At least the fraction `min_compared` of
/// this shard's states must reach the comparison (Ipopt converged), so that a run comparing
/// nothing fails.
void validate_seeded_states(int n, double min_compared) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  std::mt19937 rng(20260101);
  std::uniform_real_distribution<double> un(-1.0, 1.0);
  std::vector<DescentProblem> problems(n);
  for (int i = 0; i < n; ++i) {
    const double east0 = i % 2 == 0 ? -21120.0 : -11120.0;
    const double north = 3100.0 + 1500.0 * un(rng), east = east0 + 1500.0 * un(rng);
    const double alt = 6000.0 + 300.0 * un(rng), speed = 350.0 + 15.0 * un(rng);
    const double fpa = (-18.65 + 0.75 * un(rng)) * kDeg, az = (104.0 + 0.75 * un(rng)) * kDeg;
    const Vec6 x = topocentric_state(north, east, alt, speed, fpa, az);
    DescentProblem& p = problems[i];
    p.position = x.head<3>();
    p.velocity = x.tail<3>();
    p.target_position = Vec3(0, 0, 100);
    p.target_velocity = Vec3(0, 0, -5);
    p.accel = {0.0, 5.5};
  }
  std::vector<StateResult> res(n);
  int shard = 0, shards = 1;
  if (const char* e = std::getenv("TK_VALIDATION_SHARD")) {
    ASSERT_EQ(std::sscanf(e, "%d/%d", &shard, &shards), 2) << "TK_VALIDATION_SHARD=k/N, got " << e;
    ASSERT_TRUE(shards >= 1 && shard >= 0 && shard < shards) << e;
  }
  std::vector<int> mine;
  for (int i = shard; i < n; i += shards) mine.push_back(i);
  const int m = static_cast<int>(mine.size());
  std::atomic<int> done{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&]() {
    for (const int i : mine) {
      const DescentSolution s = solve_constant_acceleration(problems[i]);
      reference::IpoptDescentOptions io;
      io.max_cpu_time_s = 2.0;  // some states take Ipopt 400+ iterations and tens of seconds
      const reference::IpoptDescentResult r = reference::solve_ipopt(problems[i], io);
      StateResult& o = res[i];
      o.ipopt_converged = r.converged;
      o.analytic_ok = s.ok();
      o.certified = s.certified_minimum;
      o.tau = s.time_of_flight;
      o.j = s.performance_index;
      o.tau_ipopt = r.tau;
      o.j_ipopt = r.performance_index;
      ++done;
    }
  };
  std::thread solver(worker);  // one solving thread; this one reports progress
  int last = -1;
  while (done.load() < m) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const int d = done.load();
    if (d != last && (d - last >= 10 || d == m)) {
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::fprintf(stderr,
                   "validation shard %d/%d: %d/%d states (%.1f%%), %.0f s elapsed, ~%.0f s left\n",
                   shard, shards, d, m, 100.0 * d / m, el, d > 0 ? el * (m - d) / d : 0.0);
      last = d;
    }
  }
  solver.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int agree = 0, disagree = 0, ipopt_failed = 0, analytic_infeasible = 0, certified = 0;
  int analytic_shorter = 0;
  double worst_dtau = 0.0, worst_dj = 0.0;
  int worst_i = -1;
  for (const int i : mine) {
    const StateResult& o = res[i];
    if (o.analytic_ok && o.certified) ++certified;
    if (!o.ipopt_converged) {
      ++ipopt_failed;
      continue;
    }
    if (!o.analytic_ok) {
      ++analytic_infeasible;
      std::printf("state %d: analytic infeasible, Ipopt tau %.4f\n", i, o.tau_ipopt);
      continue;
    }
    const double dtau = std::abs(o.tau - o.tau_ipopt);
    const double dj = std::abs(o.j - o.j_ipopt) / o.j_ipopt;
    if (o.tau < o.tau_ipopt) ++analytic_shorter;
    if (dtau <= 0.05 && dj <= 1e-3) {
      ++agree;
      if (dtau > worst_dtau) worst_i = i;
      worst_dtau = std::max(worst_dtau, dtau);
      worst_dj = std::max(worst_dj, dj);
    } else {
      ++disagree;
      std::printf("state %d: analytic tau %.4f J %.4f (certified %d), Ipopt tau %.4f J %.4f\n", i,
                  o.tau, o.j, o.certified, o.tau_ipopt, o.j_ipopt);
    }
  }
  std::printf(
      "validation: %d states, agree %d, disagree %d, Ipopt not converged %d, analytic "
      "infeasible %d, analytic certified %d, analytic tau below Ipopt's %d; worst |dtau| %.3e s "
      "(state %d), worst |dJ|/J %.3e (over agreeing states); shard %d/%d, %.0f s wall\n",
      m, agree, disagree, ipopt_failed, analytic_infeasible, certified, analytic_shorter,
      worst_dtau, worst_i, worst_dj, shard, shards, wall);
  EXPECT_EQ(disagree, 0);
  EXPECT_EQ(analytic_infeasible, 0);
  EXPECT_GE(agree + disagree, min_compared * m);
}

}  // namespace

// The smoke, with the suite: the first 20 states (even states near the -21 120 m east range, odd
// near -11 120 m), each compared, in a few seconds.
TEST(DescentValidation, TwentySeededStatesAnalyticVersusIpopt) { validate_seeded_states(20, 0.9); }

TEST(DescentValidation, DISABLED_ThousandSeededStatesAnalyticVersusIpopt) {
  validate_seeded_states(1000, 0.9);
}
