// Campaigns over MPI ranks and parameter sweeps through the command (issue 16, part 3): a Monte
// Carlo campaign gives the same files on 1, 2 and 3 ranks as in one process; a sweep writes one
// row per point, records failures without stopping, and gives the same table on 2 ranks.
// mpirun is started with an argument vector (posix_spawn), never through a shell.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "spawn.hpp"
#include "temp_dir_test.hpp"

namespace fs = std::filesystem;

namespace {

/// `targetkit ARGS...` alone (ranks = 0) or under `mpirun -n RANKS`.
Proc targetkit(int ranks, std::vector<std::string> args, const fs::path& log) {
  std::vector<std::string> argv;
  if (ranks > 0) {
#ifdef TK_MPIEXEC
    argv = {TK_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-n", std::to_string(ranks)};
#endif
  }
  argv.emplace_back(TK_CLI_PATH);
  argv.insert(argv.end(), args.begin(), args.end());
  return spawn(argv, log);
}

/// result.json without what records the execution rather than the result: wall times, runs per
/// second, thread and rank counts, and the message that quotes them (docs/results.md).
nlohmann::json without_execution_record(nlohmann::json j) {
  j.erase("wall_time_s");
  j.erase("message");
  // The --set arguments of the run (they differ in monte_carlo.threads).
  EXPECT_TRUE(j.at("scenario").contains("overrides"));
  j.at("scenario").erase("overrides");
  auto& mc = j.at("landing_monte_carlo").at("monte_carlo");
  for (const char* k : {"wall_time_s", "runs_per_s", "threads", "ranks"}) {
    EXPECT_TRUE(mc.contains(k)) << k;
    mc.erase(k);
  }
  return j;
}

/// sweep.csv with its wall_time_s column blanked.
std::string without_wall_times(const std::string& csv) {
  std::stringstream in(csv);
  std::string line, out;
  int col = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    if (col < 0) {
      for (std::size_t i = 0; i < f.size(); ++i) {
        if (f[i] == "wall_time_s") col = static_cast<int>(i);
      }
    } else if (col < static_cast<int>(f.size())) {
      f[col] = "-";
    }
    for (std::size_t i = 0; i < f.size(); ++i) out += (i ? "," : "") + f[i];
    out += "\n";
  }
  return out;
}

class Campaigns : public TempDirTest {};

const std::string kMc = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing-mc.yaml";

std::vector<std::string> mc_args(const fs::path& out, int threads) {
  return {"run",   kMc,
          "--out", out.string(),
          "--set", "monte_carlo.runs=37",
          "--set", "monte_carlo.plot_runs=4",
          "--set", "monte_carlo.threads=" + std::to_string(threads)};
}

}  // namespace

#ifdef TK_MPIEXEC

// Each run's random stream depends on the seed and the run index only, and rank 0 gathers the
// runs in index order: runs.csv, trajectory.csv and the figures are the same bytes on 1, 2 and 3
// ranks as in one process on one thread (37 runs: the ranks' shares differ in size), and
// result.json is the same apart from the execution record.
TEST_F(Campaigns, MonteCarloIsTheSameOnOneTwoAndThreeRanks) {
  const fs::path ref = dir_ / "alone";
  const Proc alone = targetkit(0, mc_args(ref, 1), dir_ / "alone.log");
  ASSERT_EQ(alone.code, 1) << alone.out;  // Table 3 gravity: not every run within 1 m / 0.5 m/s
  const std::string ref_runs = slurp(ref / "runs.csv");
  ASSERT_EQ(std::count(ref_runs.begin(), ref_runs.end(), '\n'), 38);  // header + 37 runs
  const auto ref_json = nlohmann::json::parse(slurp(ref / "result.json"));
  for (int ranks : {1, 2, 3}) {
    const fs::path out = dir_ / ("ranks" + std::to_string(ranks));
    const Proc r = targetkit(ranks, mc_args(out, 2), dir_ / "mpi.log");
    EXPECT_EQ(r.code, alone.code) << r.out;
    EXPECT_EQ(slurp(out / "runs.csv"), ref_runs) << ranks << " ranks";
    EXPECT_EQ(slurp(out / "trajectory.csv"), slurp(ref / "trajectory.csv")) << ranks << " ranks";
    const auto j = nlohmann::json::parse(slurp(out / "result.json"));
    EXPECT_EQ(j.at("landing_monte_carlo").at("monte_carlo").at("ranks"), ranks);
    EXPECT_EQ(without_execution_record(j), without_execution_record(ref_json)) << ranks;
    // Rank 0 alone prints: one summary line, one progress line at the end.
    std::size_t summaries = 0;
    for (auto p = r.out.find("lunar-landing-mc (landing_monte_carlo):"); p != std::string::npos;
         p = r.out.find("lunar-landing-mc (landing_monte_carlo):", p + 1)) {
      ++summaries;
    }
    EXPECT_EQ(summaries, 1u) << r.out;
    if (ranks > 1) {
      EXPECT_NE(r.out.find(std::to_string(ranks) + " ranks x 2 threads"), std::string::npos)
          << r.out;
    }
  }
  // The figures of the 2-rank result are the single process's, byte for byte.
  const fs::path two = dir_ / "ranks2";
  ASSERT_EQ(targetkit(0, {"plot", ref.string()}, dir_ / "plot1.log").code, 0);
  const Proc p2 = targetkit(2, {"plot", two.string()}, dir_ / "plot2.log");
  ASSERT_EQ(p2.code, 0) << p2.out;
  std::size_t pngs = 0;
  for (const auto& e : fs::directory_iterator(ref)) {
    if (e.path().extension() != ".png") continue;
    ++pngs;
    EXPECT_TRUE(slurp(two / e.path().filename()) == slurp(e.path())) << e.path().filename();
  }
  EXPECT_GE(pngs, 2u);
}

// Bad input under mpirun: every rank stops before the campaign, rank 0 alone says why, exit 2.
TEST_F(Campaigns, BadInputUnderMpiIsReportedOnceAndExitsTwo) {
  auto args = mc_args(dir_ / "bad", 1);
  args.back() = "monte_carlo.runs=0";
  const Proc r = targetkit(2, args, dir_ / "bad.log");
  EXPECT_EQ(r.code, 2) << r.out;
  const std::string msg = "monte_carlo.runs";
  const auto first = r.out.find("error: ");
  ASSERT_NE(first, std::string::npos) << r.out;
  EXPECT_NE(r.out.find(msg, first), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("error: ", first + 1), std::string::npos) << r.out;  // not once per rank
}

// An error on one rank after the ranks agreed ends the whole job with the rank's exit code
// (MPI_Abort) instead of leaving the others waiting in a collective: the probe's rank 1 aborts
// with 3 while rank 0 waits for it. coreutils' timeout turns a hang into 124: with abort()
// ending its rank normally (MPI_Finalize, exit) instead, rank 0 waits and the test fails so.
TEST_F(Campaigns, AbortOnOneRankEndsTheJob) {
  const Proc r = spawn({"timeout", "60", TK_MPIEXEC, "--oversubscribe", "--allow-run-as-root", "-n",
                        "2", TK_MPI_ABORT_PROBE},
                       dir_ / "abort.log");
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_EQ(r.out.find("rank 0 left the collective"), std::string::npos) << r.out;
}

#endif  // TK_MPIEXEC

namespace {

// A two-body orbit from 7000 km, with a grid over duration and sample count; the negative
// duration is bad input, recorded as its point's row.
constexpr const char* kLeoSweep =
    "name: leo-sweep\n"
    "problem: propagate\n"
    "model: {type: two_body, central_body: earth}\n"
    "initial_state: {position_km: [7000, 0, 0], velocity_kmps: [0, 7.6, 0.5]}\n"
    "duration_s: 600\n"
    "samples: 50\n"
    "sweep:\n"
    "  grid:\n"
    "    duration_s: [1000, -5, 2000]\n"
    "    samples: [11, 21]\n"
    "  columns: [iterations, propagate.missing_value, scenario.name]\n";

}  // namespace

// One row per point in grid order (last key fastest); the bad point is recorded with exit 2 and
// its message and the sweep goes on; each solved point's files are those of `targetkit run` with
// the same --set values; the sweep exits 1 (not every point solved).
TEST_F(Campaigns, SweepWritesOneRowPerPointAndRecordsFailures) {
  const fs::path scen = dir_ / "leo-sweep.yaml", base = dir_ / "leo.yaml";
  std::ofstream(scen) << kLeoSweep;
  const std::string text = kLeoSweep;
  std::ofstream(base) << text.substr(0, text.find("sweep:"));
  const fs::path out = dir_ / "sweep";
  const Proc r = targetkit(0, {"run", scen.string(), "--out", out.string()}, dir_ / "s.log");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("sweep: 6/6 points"), std::string::npos) << r.out;  // progress line
  std::stringstream csv(slurp(out / "sweep.csv"));
  std::vector<std::string> lines;
  for (std::string l; std::getline(csv, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 7u) << slurp(out / "sweep.csv");
  EXPECT_EQ(lines[0],
            "point,duration_s,samples,status,exit_code,iterations,total_dv_mps,wall_time_s,"
            "iterations,propagate.missing_value,scenario.name,message");
  const std::vector<std::pair<std::string, std::string>> grid = {
      {"1000", "11"}, {"1000", "21"}, {"-5", "11"}, {"-5", "21"}, {"2000", "11"}, {"2000", "21"}};
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const std::string prefix = std::to_string(i) + "," + grid[i].first + "," + grid[i].second + ",";
    EXPECT_EQ(lines[i + 1].rfind(prefix, 0), 0u) << lines[i + 1];
    const bool bad = grid[i].first == "-5";
    EXPECT_NE(lines[i + 1].find(bad ? ",bad_input,2," : ",converged,0,"), std::string::npos)
        << lines[i + 1];
    if (bad) {
      EXPECT_NE(lines[i + 1].find("duration_s"), std::string::npos) << lines[i + 1];
      EXPECT_FALSE(fs::exists(out / "points" / ("00" + std::to_string(i))));
      continue;
    }
    // An absent column is empty, a string column as it is.
    EXPECT_NE(lines[i + 1].find(",,leo-sweep,"), std::string::npos) << lines[i + 1];
    // The point's files are those of `targetkit run` of the scenario with the same --set values.
    const fs::path pd = out / "points" / ("00" + std::to_string(i));
    const fs::path single = dir_ / ("single" + std::to_string(i));
    const Proc one =
        targetkit(0,
                  {"run", base.string(), "--out", single.string(), "--set",
                   "duration_s=" + grid[i].first, "--set", "samples=" + grid[i].second},
                  dir_ / "one.log");
    ASSERT_EQ(one.code, 0) << one.out;
    EXPECT_EQ(slurp(pd / "trajectory.csv"), slurp(single / "trajectory.csv"));
    auto a = nlohmann::json::parse(slurp(pd / "result.json"));
    auto b = nlohmann::json::parse(slurp(single / "result.json"));
    for (auto* j : {&a, &b}) {
      j->erase("wall_time_s");
      j->at("scenario").erase("path");
      j->at("scenario").erase("sha256");  // the sweep file has a sweep block, the single one not
    }
    EXPECT_EQ(a, b);
  }
  const auto j = nlohmann::json::parse(slurp(out / "result.json"));
  EXPECT_EQ(j.at("problem"), "sweep");
  EXPECT_EQ(j.at("sweep").at("points"), 6);
  EXPECT_EQ(j.at("sweep").at("solved"), 4);
}

// The same sweep on 2 ranks: the same table (wall times aside) and the same point files, written
// by rank 0; rank 0 alone prints the summary.
TEST_F(Campaigns, SweepOnTwoRanksGivesTheSameTable) {
#ifndef TK_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path scen = dir_ / "leo-sweep.yaml";
  std::ofstream(scen) << kLeoSweep;
  const fs::path one = dir_ / "one", two = dir_ / "two";
  const Proc a = targetkit(0, {"run", scen.string(), "--out", one.string()}, dir_ / "a.log");
  const Proc b = targetkit(2, {"run", scen.string(), "--out", two.string()}, dir_ / "b.log");
  EXPECT_EQ(a.code, 1) << a.out;
  EXPECT_EQ(b.code, 1) << b.out;
  const std::string csv = slurp(two / "sweep.csv");
  ASSERT_FALSE(csv.empty()) << b.out;
  EXPECT_EQ(without_wall_times(csv), without_wall_times(slurp(one / "sweep.csv")));
  for (const char* p : {"000", "001", "004", "005"}) {
    EXPECT_EQ(slurp(two / "points" / p / "trajectory.csv"),
              slurp(one / "points" / p / "trajectory.csv"))
        << p;
  }
  EXPECT_NE(b.out.find("points of rank 0 (6 points on 2 ranks)"), std::string::npos) << b.out;
  const auto first = b.out.find("leo-sweep (sweep of propagate)");
  ASSERT_NE(first, std::string::npos) << b.out;
  EXPECT_EQ(b.out.find("leo-sweep (sweep of propagate)", first + 1), std::string::npos) << b.out;
#endif
}

// The shipped sweep scenario is valid; its one point whose burn estimates need more propellant
// than the vehicle has (200 kN, two burns) is named as a warning (run records it as bad_input).
TEST_F(Campaigns, ShippedSweepScenarioChecks) {
  const Proc r =
      targetkit(0, {"check", std::string(TK_SOURCE_DIR) + "/scenarios/geo-transfer-sweep.yaml"},
                dir_ / "c.log");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("valid sweep of 8 multiburn_optimization points"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(1 of them bad input, to be recorded as bad_input)"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("warning: sweep point 6 [vehicle.thrust_N=200000 burn_plan=two_burn]"),
            std::string::npos)
      << r.out;
}

// A bad sweep block is bad input naming its key; a misspelled axis is named by each point.
TEST_F(Campaigns, BadSweepBlockIsBadInput) {
  std::string text = kLeoSweep;
  const fs::path scen = dir_ / "bad.yaml";
  std::ofstream(scen) << text.replace(text.find("  grid:"), 7, "  gird:");
  Proc r = targetkit(0, {"run", scen.string(), "--out", (dir_ / "o").string()}, dir_ / "b.log");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.yaml:8: sweep.gird: unknown key 'gird': did you mean 'grid'?"),
            std::string::npos)
      << r.out;
  text = kLeoSweep;
  std::ofstream(scen) << text.replace(text.find("    samples: [11"), 12, "    sampels:");
  r = targetkit(0, {"check", scen.string()}, dir_ / "c.log");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("error: sweep point 0 [duration_s=1000 sampels=11]: "), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("--set sampels: unknown key 'sampels': did you mean 'samples'?"),
            std::string::npos)
      << r.out;
}
