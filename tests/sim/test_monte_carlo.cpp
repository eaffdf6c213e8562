// Dispersed closed-loop landings (Rea & Bishop section XII, Table 5): dispersion bounds and
// reproducibility, thread-count independence, and a dispersed sample landing within the
// acceptance tolerances (the full 100-run sets are produced by scenarios/lunar-landing-mc*.yaml).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/sim/guidance.hpp"
#include "targetkit/sim/monte_carlo.hpp"

using namespace targetkit;
using namespace targetkit::sim;

TEST(Dispersions, UniformWithinTable5AndReproducible) {
  const ApproachState mean;  // Table 5 means
  const Dispersions d;       // Table 5 half-widths
  double sum_north = 0.0, sum_sq = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const ApproachState s = dispersed_state(mean, d, 42, static_cast<std::uint64_t>(i));
    EXPECT_LE(std::abs(s.range_north_m - 3100.0), 500.0);
    EXPECT_LE(std::abs(s.range_east_m + 21120.0), 500.0);
    EXPECT_LE(std::abs(s.altitude_m - 6000.0), 100.0);
    EXPECT_LE(std::abs(s.speed_mps - 350.0), 5.0);
    EXPECT_LE(std::abs(s.flight_path_deg + 18.65), 0.25);
    EXPECT_LE(std::abs(s.azimuth_deg - 104.0), 0.25);
    const double u = (s.range_north_m - 3100.0) / 500.0;
    sum_north += u;
    sum_sq += u * u;
  }
  // uniform on [-1, 1]: mean 0, variance 1/3 (4-sigma bands for n = 20000)
  EXPECT_NEAR(sum_north / n, 0.0, 4.0 * std::sqrt(1.0 / 3.0 / n));
  EXPECT_NEAR(sum_sq / n, 1.0 / 3.0, 4.0 * std::sqrt(4.0 / 45.0 / n));
  // same seed and index -> same state; another index or seed -> another state
  const auto a = dispersed_state(mean, d, 7, 3), b = dispersed_state(mean, d, 7, 3);
  EXPECT_EQ(a.range_north_m, b.range_north_m);
  EXPECT_EQ(a.azimuth_deg, b.azimuth_deg);
  EXPECT_NE(a.range_north_m, dispersed_state(mean, d, 7, 4).range_north_m);
  EXPECT_NE(a.range_north_m, dispersed_state(mean, d, 8, 3).range_north_m);
  Dispersions bad;
  bad.speed_mps = -1.0;
  EXPECT_THROW(bad.validate(), InputError);
}

TEST(MonteCarlo, ResultsIndependentOfThreadCount) {
  LandingConfig c;
  c.initial.range_east_m = -11120.0;
  MonteCarloOptions o;
  o.runs = 6;
  o.seed = 11;
  o.threads = 1;
  const auto r1 = run_monte_carlo(c, constant_acceleration_guidance(), o);
  o.threads = 2;
  std::size_t last_done = 0, reports = 0;
  o.progress = [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 6u);
    EXPECT_GE(done, last_done);
    last_done = done;
    ++reports;
  };
  const auto r2 = run_monte_carlo(c, constant_acceleration_guidance(), o);
  EXPECT_EQ(last_done, 6u);
  EXPECT_GE(reports, 1u);
  ASSERT_EQ(r1.runs.size(), r2.runs.size());
  for (std::size_t i = 0; i < r1.runs.size(); ++i) {
    EXPECT_EQ(r1.runs[i].index, i);
    EXPECT_EQ(r1.runs[i].initial.range_east_m, r2.runs[i].initial.range_east_m);
    EXPECT_EQ(r1.runs[i].outcome.time_of_flight_s, r2.runs[i].outcome.time_of_flight_s);
    EXPECT_EQ(r1.runs[i].outcome.final_topocentric, r2.runs[i].outcome.final_topocentric);
  }
  EXPECT_EQ(r1.summary.performance_index_mps.mean, r2.summary.performance_index_mps.mean);
}

TEST(MonteCarlo, SummaryIsMinMeanMaxOfCompletedRuns) {
  std::vector<MonteCarloRun> runs(3);
  const double tof[] = {70.0, 80.0, 90.0};
  for (int i = 0; i < 3; ++i) {
    runs[i].outcome.status = LandingStatus::Completed;
    runs[i].outcome.time_of_flight_s = tof[i];
    runs[i].outcome.performance_index_mps = 5.5 * tof[i];
    runs[i].outcome.final.position_error_m = 0.1 * (i + 1);
  }
  runs.emplace_back();  // a failed run: excluded from the statistics
  runs.back().outcome.status = LandingStatus::GuidanceFailed;
  runs.back().outcome.time_of_flight_s = 1000.0;
  MonteCarloOptions o;
  o.initial_mass_kg = 1000.0;
  o.isp_s = 300.0;
  const auto s = summarize(runs, o);
  EXPECT_EQ(s.runs, 4u);
  EXPECT_EQ(s.completed, 3u);
  EXPECT_EQ(s.within_tolerance, 3u);
  EXPECT_DOUBLE_EQ(s.time_of_flight_s.min, 70.0);
  EXPECT_DOUBLE_EQ(s.time_of_flight_s.mean, 80.0);
  EXPECT_DOUBLE_EQ(s.time_of_flight_s.max, 90.0);
  // rocket equation: m_p = m0 (1 - exp(-dV / (Isp g0)))
  EXPECT_NEAR(s.propellant_kg.max, 1000.0 * (1.0 - std::exp(-495.0 / (300.0 * 9.80665))), 1e-9);
}

TEST(MonteCarlo, DispersedRunsLandWithinTolerance) {
  // Rea & Bishop Table 6: every dispersed run reaches the target. A 16-run sample to the
  // primary and, with the same dispersed states (section XII.C), to the divert site.
  // Horizontal accuracy is asserted at the 1 m / 0.5 m/s acceptance; the vertical miss of the
  // open-loop phase (at most 20 s long, Table 3 vs Table 4 gravity) is bounded by
  // dg T^2 / 2 and dg T with dg = 1.635 - GM/(R + 100 m)^2 and T = 20 s.
  for (bool divert : {false, true}) {
    LandingConfig c;
    c.initial.range_east_m = -11120.0;
    if (divert) c.divert = rea_bishop_divert_target();
    MonteCarloOptions o;
    o.runs = 16;
    o.seed = 2026;
    const auto r = run_monte_carlo(c, constant_acceleration_guidance(), o);
    const double rr = c.planet.radius + 100.0;
    const double dg = 1.635 - c.planet.gm / (rr * rr);
    const double T = c.open_loop_tgo_s + c.guidance_period_s;
    EXPECT_EQ(r.summary.completed, o.runs) << "divert " << divert;
    EXPECT_EQ(r.summary.guidance_failures, 0u) << "divert " << divert;
    for (const auto& run : r.runs) {
      const auto& e = run.outcome.final;
      EXPECT_LT(e.range_m, 1.0) << "run " << run.index << " divert " << divert;
      EXPECT_LT(e.horizontal_speed_mps, 0.5) << "run " << run.index;
      EXPECT_GT(e.altitude_m, 100.0);
      EXPECT_LT(e.altitude_m - 100.0, 0.5 * dg * T * T * 1.05) << "run " << run.index;
      EXPECT_LT(e.altitude_rate_mps + 5.0, dg * T * 1.05) << "run " << run.index;
      if (divert) EXPECT_TRUE(run.outcome.redesignated);
    }
    // consistent gravity: the same dispersed runs meet 1 m and 0.5 m/s in full
    c.guidance_gravity_mps2 = c.planet.surface_gravity();
    const auto rc = run_monte_carlo(c, constant_acceleration_guidance(), o);
    EXPECT_EQ(rc.summary.within_tolerance, o.runs) << "divert " << divert;
  }
}

TEST(MonteCarlo, ModelGravityHundredDispersedRunsPrimaryAndDivertWithinTolerance) {
  // Rea & Bishop section XII acceptance (issue 6): 100 dispersed runs (Table 5, seed 1) to the
  // primary and, with the same dispersed states, to the divert site all land within 1 m and
  // 0.5 m/s, both east ranges of Table 1 (ERRATA), in the guidance frame of the scenario files,
  // when the guidance's g_o of eq 109 is the simulated GM/R^2 (guidance.gravity: model).
  for (const double east : {-21120.0, -11120.0}) {
    for (const bool divert : {false, true}) {
      LandingConfig c;
      c.initial.range_east_m = east;
      c.guidance_frame = GuidanceFrame::VehicleCurvilinear;
      c.guidance_gravity_mps2 = c.planet.surface_gravity();
      if (divert) c.divert = rea_bishop_divert_target();
      MonteCarloOptions o;
      o.runs = 100;
      o.seed = 1;
      const auto r = run_monte_carlo(c, constant_acceleration_guidance(), o);
      EXPECT_EQ(r.summary.completed, 100u) << east << " divert " << divert;
      EXPECT_EQ(r.summary.guidance_failures, 0u) << east << " divert " << divert;
      EXPECT_EQ(r.summary.within_tolerance, 100u) << east << " divert " << divert;
      for (const auto& run : r.runs) {
        EXPECT_LT(run.outcome.final.position_error_m, 1.0) << east << " run " << run.index;
        EXPECT_LT(run.outcome.final.velocity_error_mps, 0.5) << east << " run " << run.index;
        if (divert) EXPECT_TRUE(run.outcome.redesignated) << east << " run " << run.index;
      }
    }
  }
}

TEST(MonteCarlo, BadOptionsRejected) {
  LandingConfig c;
  MonteCarloOptions o;
  o.runs = 0;
  EXPECT_THROW(run_monte_carlo(c, constant_acceleration_guidance(), o), InputError);
  o.runs = 2;
  c.initial.altitude_m = std::nan("");
  EXPECT_THROW(run_monte_carlo(c, constant_acceleration_guidance(), o), InputError);
}

namespace {

/// N ranks in one process, one thread each: all_gather and max wait for every rank (a barrier),
/// as MPI's collectives do.
class ThreadRanks {
 public:
  explicit ThreadRanks(int n) : n_(n), parts_(static_cast<std::size_t>(n)) {}
  class Rank final : public ProcessGroup {
   public:
    Rank(ThreadRanks& all, int rank) : all_(all), rank_(rank) {}
    [[nodiscard]] int rank() const override { return rank_; }
    [[nodiscard]] int size() const override { return all_.n_; }
    [[nodiscard]] int local_size() const override { return all_.n_; }
    [[nodiscard]] std::vector<std::string> all_gather(const std::string& local) const override {
      return all_.exchange(rank_, local);
    }
    [[nodiscard]] int max(int value) const override {
      int m = value;
      for (const auto& s : all_.exchange(rank_, std::to_string(value)))
        m = std::max(m, std::stoi(s));
      return m;
    }

   private:
    ThreadRanks& all_;
    int rank_;
  };

 private:
  std::vector<std::string> exchange(int rank, const std::string& local) {
    std::unique_lock<std::mutex> lock(m_);
    const int gen = generation_;
    parts_[static_cast<std::size_t>(rank)] = local;
    if (++arrived_ == n_) {
      result_ = parts_;
      arrived_ = 0;
      ++generation_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return generation_ != gen; });
    }
    return result_;
  }
  int n_;
  std::vector<std::string> parts_, result_;
  int arrived_ = 0, generation_ = 0;
  std::mutex m_;
  std::condition_variable cv_;
};

}  // namespace

// Run i belongs to rank i mod N; the shares of 3 ranks over 10 runs are disjoint and cover all.
TEST(ProcessGroup, OwnedIndicesPartitionTheRuns) {
  ThreadRanks ranks(3);
  std::vector<int> owner(10, -1);
  for (int r = 0; r < 3; ++r) {
    const ThreadRanks::Rank g(ranks, r);
    for (std::size_t i : g.owned(10)) {
      EXPECT_EQ(owner[i], -1) << i;
      EXPECT_EQ(static_cast<int>(i % 3), r);
      EXPECT_TRUE(g.owns(i));
      owner[i] = r;
    }
  }
  for (std::size_t i = 0; i < owner.size(); ++i) EXPECT_NE(owner[i], -1) << i;
  EXPECT_EQ(single_process().owned(4), (std::vector<std::size_t>{0, 1, 2, 3}));
}

// Every field of a run survives pack_runs / unpack_runs bit for bit; a cut record is an error.
TEST(MonteCarlo, PackedRunsRoundTrip) {
  MonteCarloRun r;
  r.index = 123456789012ULL;
  r.initial = {1.5, -2.25, 3.125, 4.0625, -5.5, 6.75};
  LandingOutcome& o = r.outcome;
  o.status = LandingStatus::Completed;
  o.failure_reason = descent::InfeasibleReason::None;
  o.time_of_flight_s = 101.25;
  o.performance_index_mps = 560.125;
  o.final = {0.1, 0.2, 0.3, 100.4, -5.5, 0.06, 0.7, 0.08};
  o.final_topocentric << 1.0, 2.0, 3.0, 4.0, 5.0, 6.0;
  o.final_latitude_deg = 58.9;
  o.final_longitude_deg = 146.73;
  o.redesignated = true;
  o.redesignation_time_s = 12.5;
  o.guidance_calls = 11;
  o.guidance_failures = 2;
  o.predicted_below_surface = true;
  o.first_time_to_go_s = 99.0;
  o.steps = 2143;
  MonteCarloRun other = r;
  other.index = 7;
  other.outcome.status = LandingStatus::GuidanceFailed;
  const std::string bytes = pack_runs({r, other});
  const auto back = unpack_runs(bytes);
  ASSERT_EQ(back.size(), 2u);
  const auto& b = back[0];
  EXPECT_EQ(b.index, r.index);
  EXPECT_EQ(b.initial.range_north_m, 1.5);
  EXPECT_EQ(b.initial.range_east_m, -2.25);
  EXPECT_EQ(b.initial.altitude_m, 3.125);
  EXPECT_EQ(b.initial.speed_mps, 4.0625);
  EXPECT_EQ(b.initial.flight_path_deg, -5.5);
  EXPECT_EQ(b.initial.azimuth_deg, 6.75);
  EXPECT_EQ(b.outcome.status, LandingStatus::Completed);
  EXPECT_EQ(b.outcome.time_of_flight_s, 101.25);
  EXPECT_EQ(b.outcome.performance_index_mps, 560.125);
  EXPECT_EQ(b.outcome.final.range_m, 0.1);
  EXPECT_EQ(b.outcome.final.north_m, 0.2);
  EXPECT_EQ(b.outcome.final.east_m, 0.3);
  EXPECT_EQ(b.outcome.final.altitude_m, 100.4);
  EXPECT_EQ(b.outcome.final.altitude_rate_mps, -5.5);
  EXPECT_EQ(b.outcome.final.horizontal_speed_mps, 0.06);
  EXPECT_EQ(b.outcome.final.position_error_m, 0.7);
  EXPECT_EQ(b.outcome.final.velocity_error_mps, 0.08);
  EXPECT_EQ(b.outcome.final_topocentric, o.final_topocentric);
  EXPECT_EQ(b.outcome.final_latitude_deg, 58.9);
  EXPECT_EQ(b.outcome.final_longitude_deg, 146.73);
  EXPECT_TRUE(b.outcome.redesignated);
  EXPECT_EQ(b.outcome.redesignation_time_s, 12.5);
  EXPECT_EQ(b.outcome.guidance_calls, 11);
  EXPECT_EQ(b.outcome.guidance_failures, 2);
  EXPECT_TRUE(b.outcome.predicted_below_surface);
  EXPECT_EQ(b.outcome.first_time_to_go_s, 99.0);
  EXPECT_EQ(b.outcome.steps, 2143);
  EXPECT_EQ(back[1].index, 7u);
  EXPECT_EQ(back[1].outcome.status, LandingStatus::GuidanceFailed);
  EXPECT_THROW((void)unpack_runs(bytes.substr(0, bytes.size() - 1)), Error);
}

// Split over 3 ranks (threads standing in for MPI processes), every rank returns the one
// process's runs and summary, bit for bit.
TEST(MonteCarlo, ResultsIndependentOfRankCount) {
  LandingConfig c;
  c.initial.range_east_m = -11120.0;
  MonteCarloOptions o;
  o.runs = 8;
  o.seed = 5;
  o.threads = 1;
  const auto alone = run_monte_carlo(c, constant_acceleration_guidance(), o);
  ThreadRanks ranks(3);
  std::vector<MonteCarloResult> results(3);
  std::vector<std::thread> threads;
  threads.reserve(3);
  for (int r = 0; r < 3; ++r) {
    threads.emplace_back([&, r] {
      const ThreadRanks::Rank g(ranks, r);
      MonteCarloOptions mine = o;
      mine.processes = &g;
      results[static_cast<std::size_t>(r)] =
          run_monte_carlo(c, constant_acceleration_guidance(), mine);
    });
  }
  for (auto& t : threads) t.join();
  for (const auto& res : results) {
    EXPECT_EQ(res.ranks, 3);
    ASSERT_EQ(res.runs.size(), alone.runs.size());
    EXPECT_EQ(pack_runs(res.runs), pack_runs(alone.runs));
    EXPECT_EQ(res.summary.performance_index_mps.mean, alone.summary.performance_index_mps.mean);
    EXPECT_EQ(res.summary.position_error_m.max, alone.summary.position_error_m.max);
    EXPECT_EQ(res.summary.within_tolerance, alone.summary.within_tolerance);
  }
}
