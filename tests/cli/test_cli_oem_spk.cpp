// trajectory.oem from every orbit kind (checked by the independent keyword checker and read
// back), and the spk: ephemeris through the command: the Orion TEI and a propagation flown on
// a kernel fitted to the analytic ephemeris, and the errors for a bad kernel (issue 16).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>  // environ (declared with _GNU_SOURCE, which g++ and clang++ define)

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../io/oem_checker.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/spk.hpp"
#include "targetkit/ephemeris/spk_writer.hpp"
#include "targetkit/io/oem.hpp"

namespace {

namespace fs = std::filesystem;
using namespace targetkit;

struct CliRun {
  int code = -1;
  std::string err;  // stderr
};

/// Runs the command with an argument vector; stderr is kept.
CliRun targetkit_cli(std::vector<std::string> args, const fs::path& dir) {
  args.insert(args.begin(), TK_CLI_PATH);
  std::vector<char*> argv;
  argv.reserve(args.size() + 1);
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const std::string err = (dir / "stderr.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  CliRun r;
  if (posix_spawn(&pid, TK_CLI_PATH, &fa, nullptr, argv.data(), environ) == 0) {
    int status = 0;
    waitpid(pid, &status, 0);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  posix_spawn_file_actions_destroy(&fa);
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

class OemSpkCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("targetkit_oem_spk_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  CliRun run(const std::string& scenario, const fs::path& out,
             std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"run", std::string(TK_SOURCE_DIR) + "/scenarios/" + scenario,
                                  "--out", out.string(), "--quiet"};
    a.insert(a.end(), extra.begin(), extra.end());
    return targetkit_cli(a, dir_);
  }
  static nlohmann::json result(const fs::path& out) {
    std::ifstream in(out / "result.json");
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
};

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct OemCase {
  const char* scenario;
  const char* center;
  std::size_t min_segments;  // one more than the maneuvers that split the arc
};

class OemEveryKind : public OemSpkCli, public ::testing::WithParamInterface<OemCase> {};

TEST_P(OemEveryKind, WritesAValidOemThatReadsBack) {
  const OemCase& c = GetParam();
  const auto out = dir_ / "out";
  const CliRun r = run(c.scenario, out);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "trajectory.oem")) << r.err;
  const std::string text = text_of(out / "trajectory.oem");
  const auto problems = oem_check::check(text);
  EXPECT_TRUE(problems.empty()) << c.scenario << ": " << problems.front();
  const StateHistory h = io::read_oem((out / "trajectory.oem").string());
  ASSERT_GE(h.segments.size(), c.min_segments);
  std::size_t samples = 0;
  for (const auto& s : h.segments) {
    EXPECT_EQ(s.center_name, c.center);
    EXPECT_EQ(s.ref_frame, "ICRF");
    EXPECT_EQ(s.time_scale, TimeScale::TDB);
    samples += s.samples.size();
  }
  // Every trajectory.csv row is in the OEM (rows at a split appear in both segments).
  std::ifstream csv(out / "trajectory.csv");
  std::size_t rows = 0;
  for (std::string l; std::getline(csv, l);) ++rows;
  EXPECT_GE(samples + 2 * h.segments.size(), rows - 1) << c.scenario;
  // The first OEM epoch is the scenario epoch plus the first t_s (or the given epoch).
  const auto doc = result(out);
  const Epoch epoch = parse_epoch(doc["scenario"]["epoch"].get<std::string>());
  EXPECT_GE(h.segments.front().samples.front().epoch - epoch, -1e-3) << c.scenario;
  // The maneuvers appear in the header comments.
  for (const auto& m : doc["maneuvers"])
    EXPECT_NE(text.find("COMMENT MANEUVER " + m["name"].get<std::string>() + ":"),
              std::string::npos)
        << c.scenario;
}

INSTANTIATE_TEST_SUITE_P(Kinds, OemEveryKind,
                         ::testing::Values(OemCase{"lunar-orbit-propagate.yaml", "MOON", 1},
                                           OemCase{"earth-moon-l2-halo.yaml", "EARTH", 1},
                                           OemCase{"orion-tei-impulsive.yaml", "EARTH", 4},
                                           OemCase{"shuttle-aoa.yaml", "EARTH", 3},
                                           OemCase{"leo-geo-two-burn-j2.yaml", "EARTH", 3}),
                         [](const auto& info) {
                           std::string n = info.param.scenario;
                           n = n.substr(0, n.find('.'));
                           for (auto& ch : n)
                             if (ch == '-') ch = '_';
                           return n;
                         });

// The Orion CR3BP-free case above is Earth-centred ICRF; the propagate kind's Moon-centred OEM
// states equal trajectory.csv's to the written digits.
TEST_F(OemSpkCli, OemStatesEqualTheCsvToTheWrittenDigits) {
  const auto out = dir_ / "out";
  ASSERT_EQ(run("lunar-orbit-propagate.yaml", out, {"--set", "samples=20"}).code, 0);
  const StateHistory h = io::read_oem((out / "trajectory.oem").string());
  ASSERT_EQ(h.segments.size(), 1u);
  std::ifstream csv(out / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::size_t i = 0;
  while (std::getline(csv, line)) {
    std::stringstream ss(line);
    std::vector<double> v;
    for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
    ASSERT_LT(i, h.segments[0].samples.size());
    const auto& s = h.segments[0].samples[i++];
    for (int c = 0; c < 6; ++c)
      EXPECT_NEAR(s.state[c], v[static_cast<std::size_t>(c) + 1],
                  1e-15 * std::abs(v[static_cast<std::size_t>(c) + 1]) * 10 + 1e-9);
  }
  EXPECT_EQ(i, h.segments[0].samples.size());
}

// The landing kinds write a Moon-centred ICRF trajectory.oem when the scenario has an epoch
// (here from the command line) and, without one, say why there is none.
TEST_F(OemSpkCli, LandingWritesAMoonCentredOemOnlyWithAnEpoch) {
  const auto out = dir_ / "out";
  const CliRun r = run("lunar-landing.yaml", out, {"--set", "epoch=2026-12-17T12:00:00 UTC"});
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "trajectory.oem")) << r.err;
  const std::string text = text_of(out / "trajectory.oem");
  const auto problems = oem_check::check(text);
  EXPECT_TRUE(problems.empty()) << problems.front();
  EXPECT_NE(text.find("IAU Moon body-fixed frame"), std::string::npos);
  const StateHistory h = io::read_oem((out / "trajectory.oem").string());
  ASSERT_EQ(h.segments.size(), 1u);
  EXPECT_EQ(h.segments[0].center_name, "MOON");
  EXPECT_EQ(h.segments[0].ref_frame, "ICRF");
  EXPECT_NEAR(h.segments[0].samples.front().epoch - parse_epoch("2026-12-17T12:00:00 UTC"), 0.0,
              1e-6);
  const auto none = dir_ / "none";
  const CliRun n = run("lunar-landing.yaml", none);
  ASSERT_EQ(n.code, 0) << n.err;
  EXPECT_FALSE(fs::exists(none / "trajectory.oem"));
  EXPECT_NE(n.err.find("warning: trajectory.oem not written: landing_simulation has no epoch"),
            std::string::npos)
      << n.err;
}

/// A kernel fitted to the analytic ephemeris around the Orion epoch (DE layout).
std::string orion_kernel(const fs::path& dir, double start, double end) {
  std::string path = (dir / "orion.bsp").string();
  write_spk_from_ephemeris(path, AnalyticEphemeris(), start, end);
  return path;
}

TEST_F(OemSpkCli, OrionTeiFliesOnAGeneratedKernelAsOnTheAnalyticEphemeris) {
  const double t0 = parse_epoch("2024-04-04T15:30:00 TDT").tdb_seconds();
  const std::string kernel = orion_kernel(dir_, t0 - 3 * 86400.0, t0 + 17 * 86400.0);
  const auto a = dir_ / "analytic", s = dir_ / "spk";
  ASSERT_EQ(run("orion-tei-impulsive.yaml", a).code, 0);
  const CliRun r = run("orion-tei-impulsive.yaml", s, {"--set", "model.ephemeris=spk:" + kernel});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ja = result(a), js = result(s);
  EXPECT_NE(js["two_level_targeter"]["model"].get<std::string>().find("JPL SPK"), std::string::npos)
      << js["two_level_targeter"]["model"];
  // The kernel reproduces the analytic Moon to < 1 mm and the Sun to < 5 cm (tests/ephemeris):
  // the plan is the same to far below the targeter's tolerances.
  EXPECT_NEAR(js["total_dv_mps"].get<double>(), ja["total_dv_mps"].get<double>(), 1e-3);
  ASSERT_EQ(js["maneuvers"].size(), ja["maneuvers"].size());
  for (std::size_t i = 0; i < ja["maneuvers"].size(); ++i)
    EXPECT_NEAR(js["maneuvers"][i]["dv_mps"].get<double>(),
                ja["maneuvers"][i]["dv_mps"].get<double>(), 1e-3);
}

TEST_F(OemSpkCli, PropagationOnAKernelMatchesTheAnalyticOne) {
  const double t0 = parse_epoch("2024-04-04T15:30:00 TDT").tdb_seconds();
  (void)orion_kernel(dir_, t0 - 86400.0, t0 + 3 * 86400.0);  // dir_/orion.bsp
  // The same scenario with `ephemeris: spk:orion.bsp`, a path relative to the scenario file.
  std::string text = text_of(fs::path(TK_SOURCE_DIR) / "scenarios/lunar-orbit-propagate.yaml");
  const auto at = text.find("  type: ephemeris\n");
  ASSERT_NE(at, std::string::npos);
  text.insert(at, "  ephemeris: spk:orion.bsp\n");
  const fs::path scenario = dir_ / "lunar-spk.yaml";
  std::ofstream(scenario) << text;
  const auto a = dir_ / "analytic", s = dir_ / "spk";
  ASSERT_EQ(run("lunar-orbit-propagate.yaml", a, {"--set", "stm=false"}).code, 0);
  const CliRun r = targetkit_cli(
      {"run", scenario.string(), "--out", s.string(), "--quiet", "--set", "stm=false"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(result(s)["propagate"]["ephemeris"].get<std::string>().find("JPL SPK"),
            std::string::npos);
  // The kernel gives the accelerations of the analytic ephemeris to round-off (2.5e-16 m/s^2 of
  // 1.46 m/s^2 along this orbit, measured); after a day (12 revolutions) the runs differ by the
  // propagation's own round-off growth, measured at 2 mm (0.9 mm without the 720 restarts).
  const auto final_a = result(a)["propagate"]["final_state"]["position_m"];
  const auto final_s = result(s)["propagate"]["final_state"]["position_m"];
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(final_s[c].get<double>(), final_a[c].get<double>(), 1e-2);
}

TEST_F(OemSpkCli, BadKernelsAreBadInputNamedWithTheKey) {
  const auto out = dir_ / "out";
  CliRun r =
      run("orion-tei-impulsive.yaml", out, {"--set", "model.ephemeris=spk:/nonexistent.bsp"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--set model.ephemeris: spk '/nonexistent.bsp': cannot be opened: No such "
                       "file or directory"),
            std::string::npos)
      << r.err;
  const std::string junk = (dir_ / "junk.bsp").string();
  std::ofstream(junk) << std::string(2048, 'x');
  r = run("orion-tei-impulsive.yaml", out, {"--set", "model.ephemeris=spk:" + junk});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a JPL SPK kernel"), std::string::npos) << r.err;
  // A kernel that ends before the return flight.
  const double t0 = parse_epoch("2024-04-04T15:30:00 TDT").tdb_seconds();
  const std::string short_kernel = orion_kernel(dir_, t0 - 86400.0, t0 + 86400.0);
  r = run("orion-tei-impulsive.yaml", out, {"--set", "model.ephemeris=spk:" + short_kernel});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("is outside the kernel's coverage of"), std::string::npos) << r.err;
  r = run("orion-tei-impulsive.yaml", out, {"--set", "model.ephemeris=de440"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("'de440' is not known: expected 'analytic' or 'spk:PATH'"),
            std::string::npos)
      << r.err;
}

}  // namespace
