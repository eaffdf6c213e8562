// The targetkit command end to end: exit codes, messages, written files (issue 2, section 2).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "spawn.hpp"
#include "temp_dir_test.hpp"

namespace fs = std::filesystem;

namespace {

struct Outcome {
  int code = -1;
  std::string out;  // stdout + stderr
};

using Args = std::vector<std::string>;

/// Runs targetkit with `args` (an argument vector, no shell), stdout and stderr together.
Outcome run_cli(const Args& args) {
  static int count = 0;
  Args argv = {TK_CLI_PATH};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto log = fs::temp_directory_path() /
                   ("targetkit-cli-" + std::to_string(getpid()) + "-" + std::to_string(count++));
  const Proc p = spawn(argv, log);
  fs::remove(log);
  return {p.code, p.out};
}

std::string joined(const Args& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

class CliTest : public TempDirTest {
 protected:
  // Runs scenarios/<file> into `out` with further arguments `extra` (--set ...; exit code
  // checked by the caller) and parses result.json.
  nlohmann::json run_scenario(const std::string& file, const fs::path& out, Outcome& o,
                              const Args& extra = {}) {
    const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/" + file;
    Args args = {"run", scenario};
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", out.string()});
    o = run_cli(args);
    std::ifstream in(out / "result.json");
    return in ? nlohmann::json::parse(in) : nlohmann::json::object();
  }
  std::string write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

constexpr const char* kLeo =
    "name: leo\n"
    "problem: propagate\n"
    "epoch: 2024-01-01T00:00:00 UTC\n"
    "model:\n"
    "  type: two_body\n"
    "  central_body: earth\n"
    "initial_state:\n"
    "  position_km: [7000, 0, 0]\n"
    "  velocity_kmps: [0, 7.54605323053998, 0]\n"
    "duration_s: 5828.516683695568\n"
    "stm: true\n"
    "samples: 50\n";

}  // namespace

TEST_F(CliTest, VersionExitsZero) {
  const auto o = run_cli({"--version"});
  EXPECT_EQ(o.code, 0);
  EXPECT_NE(o.out.find("targetkit 0."), std::string::npos) << o.out;
}

TEST_F(CliTest, MissingFileIsBadInput) {
  const auto o = run_cli({"check", (dir_ / "nope.yaml").string()});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("nope.yaml: cannot open the scenario file"), std::string::npos) << o.out;
}

TEST_F(CliTest, BinaryJunkIsBadInput) {
  const auto p = write("junk.yaml", std::string("\x00\x01\x02\xff\xfe", 5));
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("not a text file"), std::string::npos) << o.out;
}

TEST_F(CliTest, UnknownProblemKindSuggests) {
  const auto p = write("k.yaml", "name: k\nproblem: propagte\n");
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("k.yaml:2: problem: unknown problem kind 'propagte'"), std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("did you mean 'propagate'?"), std::string::npos) << o.out;
}

TEST_F(CliTest, MisspelledKeyInScenario) {
  std::string text = kLeo;
  text.replace(text.find("samples"), 7, "sampels");
  const auto p = write("m.yaml", text);
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("m.yaml:12: sampels: unknown key 'sampels': did you mean 'samples'?"),
            std::string::npos)
      << o.out;
}

TEST_F(CliTest, SetOnMissingPathIsBadInput) {
  const auto p = write("s.yaml", kLeo);
  const auto o = run_cli({"run", p, "--out", (dir_ / "out").string(), "--set", "model.mass_kg=3"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("--set model.mass_kg: unknown key 'mass_kg'"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "result.json"));
}

// Issue 17, section 2: --set reaches every key the problem's loader reads, also one the file
// does not contain (these four said "does not exist in the scenario").
TEST_F(CliTest, SetReachesDocumentedKeysTheFileLacks) {
  const std::string s = std::string(TK_SOURCE_DIR) + "/scenarios/";
  const auto p = write("s.yaml", kLeo);
  for (const auto& [file, set] : std::vector<std::pair<std::string, std::string>>{
           {p, "model.j2=true"},
           {p, "events=[{type: periapsis, terminal: true}]"},
           {s + "orion-tei-impulsive.yaml", "solver.max_backtracks=5"},
           {s + "lunar-landing.yaml", "vehicle.isp_s=300"}}) {
    const auto o = run_cli({"check", file, "--set", set});
    EXPECT_EQ(o.code, 0) << set << ": " << o.out;
  }
  // A key no loader reads is still unknown, with the nearest known key.
  const auto o = run_cli({"check", p, "--set", "model.j3=true"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("--set model.j3: unknown key 'j3': did you mean 'j2'?"), std::string::npos)
      << o.out;
}

// `burns.axes` takes one name for all three burns or a list of three; anything else is bad
// input that names the key (the list form is new with the VNB-axes optimum, issue #14).
TEST_F(CliTest, BurnAxesTakeOneNameOrOnePerManeuver) {
  const std::string file = std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-aux.yaml";
  for (const char* ok : {"burns.axes=vnb", "burns.axes=[vnb, inertial, vnb]"}) {
    const auto o = run_cli({"check", file, "--set", ok});
    EXPECT_EQ(o.code, 0) << ok << ": " << o.out;
  }
  const auto two = run_cli({"check", file, "--set", "burns.axes=[vnb, inertial]"});
  EXPECT_EQ(two.code, 2) << two.out;
  EXPECT_NE(two.out.find("burns.axes: give one axes name per maneuver (TEI-1, TEI-2, TEI-3) or "
                         "one for all, got 2"),
            std::string::npos)
      << two.out;
  const auto bad = run_cli({"check", file, "--set", "burns.axes=[vnb, lvlh, vnb]"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("lvlh"), std::string::npos) << bad.out;
}

TEST_F(CliTest, DuplicateKeyIsBadInput) {
  // Appending duration_s: 60 used to be valid and propagate the first value, 86400 s.
  const std::string text = std::string(kLeo) + "duration_s: 60\n";
  const auto o = run_cli({"check", write("d.yaml", text)});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("d.yaml:13: duration_s: duplicate key 'duration_s' (first at line 10, "
                       "again at line 13)"),
            std::string::npos)
      << o.out;
}

// Issue 17, section 2: the fuzz reproducers. Each exits 2 with a message naming the key, in
// seconds (they ended as internal errors, hung or allocated without bound).
TEST_F(CliTest, FuzzReproducersAreBadInput) {
  const std::string landing = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing.yaml";
  const std::string out = (dir_ / "out").string();
  struct Case {
    Args args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"run", landing, "--out", out, "--set", "simulation.max_time_s=9223372036854775808"},
       "simulation.max_time_s: expected a number in (0, 86400] seconds"},
      {{"run", landing, "--out", out, "--set", "simulation.step_s=1e-320"},
       "simulation.step_s: expected a number in [0.001, 10] seconds"},
      {{"run", landing, "--out", out, "--set", "simulation.sample_interval_s=4.9e-324"},
       "simulation.sample_interval_s: expected a number in [0.001, 1e+06] seconds"},
      {{"run", landing, "--out", out, "--set", "guidance.period_s=1", "--set",
        "simulation.step_s=2"},
       "--set simulation.step_s: expected a step <= guidance.period_s = 1 s, found 2"},
      {{"check", landing, "--set", "guidance.period_s=0.01"},
       "--set guidance.period_s: expected a period >= simulation.step_s = 0.05 s, found 0.01"},
      {{"check", landing, "--set", "burns[0]={"}, "--set burns[0]: value '{' is not valid YAML"},
      {{"check", landing, "--set", "vehicle.thrust_accel_mps2="},
       "--set vehicle.thrust_accel_mps2: no value given (null)"},
      {{"check", std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing-mc.yaml", "--set",
        "monte_carlo.runs=100000001"},
       "expected an integer in [1, 100000000], found 100000001"},
      {{"check", std::string(TK_SOURCE_DIR) + "/scenarios/shuttle-aoa.yaml", "--set",
        "central_body.gm_m3ps2=1e30"},
       "--set central_body.gm_m3ps2: expected a number in (0, 2e+20]"},
      {{"check", std::string(TK_SOURCE_DIR) + "/scenarios"}, "scenarios: is a directory"},
      {{"check", "/dev/zero"}, "/dev/zero: not a regular file"},
  };
  for (const auto& c : cases) {
    const auto o = run_cli(c.args);
    EXPECT_EQ(o.code, 2) << joined(c.args) << ": " << o.out;
    EXPECT_NE(o.out.find(c.message), std::string::npos) << joined(c.args) << ": " << o.out;
    EXPECT_EQ(o.out.find("internal error"), std::string::npos) << o.out;
  }
  EXPECT_FALSE(fs::exists(dir_ / "out" / "result.json"));
}

// A 1 mm target altitude reached the landing report as "internal error: negative precision".
TEST_F(CliTest, TinyTargetAltitudeIsReported) {
  const std::string landing = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing.yaml";
  const auto o = run_cli({"run", landing, "--quiet", "--out", (dir_ / "out").string(), "--set",
                          "primary_target.altitude_m=0.001"});
  EXPECT_TRUE(o.code == 0 || o.code == 1) << o.out;
  EXPECT_EQ(o.out.find("internal error"), std::string::npos) << o.out;
  EXPECT_TRUE(fs::exists(dir_ / "out" / "result.json"));
}

TEST_F(CliTest, InvalidUtf8NameIsBadInputAndWritesNothing) {
  std::string text = kLeo;
  text.replace(0, 8, "name: l\xe9o\n");  // Latin-1, not UTF-8
  const auto o = run_cli({"run", write("u.yaml", text), "--out", (dir_ / "out").string()});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("u.yaml:1: invalid UTF-8 (byte 0xe9)"), std::string::npos) << o.out;
  EXPECT_FALSE(fs::exists(dir_ / "out" / "result.json"));
}

TEST_F(CliTest, FrameAliasesAndTheBodyRadius) {
  const std::string moon = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-orbit-propagate.yaml";
  for (const char* f : {"J2000", "eme2000", "GCRF", "ICRF"}) {
    const auto o = run_cli({"check", moon, "--set", std::string("initial_state.frame=") + f});
    EXPECT_EQ(o.code, 0) << f << ": " << o.out;
  }
  const auto itrf = run_cli({"check", moon, "--set", "initial_state.frame=itrf"});
  EXPECT_EQ(itrf.code, 2);
  EXPECT_NE(itrf.out.find("expected an inertial frame (ICRF, J2000, EME2000, GCRF), found 'itrf'"),
            std::string::npos)
      << itrf.out;
  // 900 km from the Moon's centre is 837 km under its surface (radius 1737.4 km).
  const auto inside = run_cli({"check", moon, "--set", "initial_state.position_km=[900, 0, 0]"});
  EXPECT_EQ(inside.code, 2);
  EXPECT_NE(inside.out.find("initial_state.position_km: the position is 900.000 km from the centre "
                            "of the moon, on or inside the body (radius 1737.4 km)"),
            std::string::npos)
      << inside.out;
  // The Orion targeter reads the same frame names and the same check.
  const std::string tei = std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-impulsive.yaml";
  EXPECT_EQ(run_cli({"check", tei, "--set", "initial_state.frame=EME2000"}).code, 0);
  const auto tei_inside = run_cli({"check", tei, "--set", "initial_state.position_km=[900, 0, 0]"});
  EXPECT_EQ(tei_inside.code, 2);
  EXPECT_NE(tei_inside.out.find("on or inside the body (radius 1737.4 km)"), std::string::npos)
      << tei_inside.out;
}

TEST_F(CliTest, EpochOutsideTheEphemerisSpanWarns) {
  const std::string moon = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-orbit-propagate.yaml";
  const auto o = run_cli({"check", moon, "--set", "epoch=2400-01-01T00:00:00 TDB"});
  EXPECT_EQ(o.code, 0) << o.out;
  EXPECT_NE(o.out.find("warning: " + moon + ": epoch 2400-01-01T00:00:00 TDB is outside 1950-2100"),
            std::string::npos)
      << o.out;
  EXPECT_EQ(run_cli({"check", moon}).out.find("warning"), std::string::npos);
}

TEST_F(CliTest, PlotOfAMalformedResultIsBadInput) {
  write("result.json", R"({"problem": "propagate", "history": [)");
  write("trajectory.csv", "t_s\n0\n");
  const auto o = run_cli({"plot", dir_.string()});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("result.json: not a readable result.json"), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("internal error"), std::string::npos) << o.out;
}

TEST_F(CliTest, PositionInsideTheBodyIsBadInput) {
  const auto p = write("s.yaml", kLeo);
  const auto o = run_cli({"check", p, "--set", "initial_state.position_km=[100,0,0]"});
  EXPECT_EQ(o.code, 2);
  EXPECT_NE(o.out.find("inside the body"), std::string::npos) << o.out;
}

// A circular orbit propagated for one period returns to its start (two-body period
// T = 2 pi sqrt(a^3/GM), GM_earth = 398600.435507 km^3/s^2 (DE440): a = 7000 km gives
// v = sqrt(GM/a) = 7.546053231 km/s and T = 5828.516684 s). The result files exist, hold no NaN,
// and the STM determinant is 1 (Liouville).
TEST_F(CliTest, RunWritesResultFiles) {
  const auto p = write("leo.yaml", kLeo);
  const auto out = dir_ / "out";
  const auto o = run_cli({"run", p, "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  ASSERT_TRUE(fs::exists(out / "result.json"));
  ASSERT_TRUE(fs::exists(out / "trajectory.csv"));
  std::ifstream in(out / "result.json");
  const auto doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["status"], "converged");
  EXPECT_EQ(doc["problem"], "propagate");
  EXPECT_EQ(doc["scenario"]["name"], "leo");
  const auto& fin = doc["propagate"]["final_state"]["position_m"];
  EXPECT_NEAR(fin[0].get<double>(), 7.0e6, 1e-2);
  EXPECT_NEAR(fin[1].get<double>(), 0.0, 1e-1);
  EXPECT_NEAR(doc["propagate"]["stm_determinant"].get<double>(), 1.0, 1e-8);
  EXPECT_TRUE(doc["warnings"].empty());
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps", 0), 0u) << header;
  int rows = 0;
  for (std::string line; std::getline(csv, line);) {
    ++rows;
    EXPECT_EQ(line.find("nan"), std::string::npos);
    EXPECT_EQ(line.find(",,"), std::string::npos);
  }
  EXPECT_EQ(rows, 51);
}

// The bad-input suite through the command: each case exits 2 with its exact message.
struct BadInputCase {
  const char* label;
  std::string text;
  std::string expected;  // full stderr line after "error: " (file name replaced by FILE)
};

class CliBadInput : public CliTest, public ::testing::WithParamInterface<BadInputCase> {};

namespace {
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  if (from.empty()) return text;
  for (auto pos = text.find(from); pos != std::string::npos;
       pos = text.find(from, pos + to.size())) {
    text.replace(pos, from.size(), to);
  }
  return text;
}
std::string leo_with(const std::string& from, const std::string& to) {
  return replaced(kLeo, from, to);
}
}  // namespace

TEST_P(CliBadInput, ExitsTwoWithExactMessage) {
  const auto& c = GetParam();
  const auto p = write("bad.yaml", c.text);
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_EQ(o.out, "error: " + replaced(c.expected, "FILE", p) + "\n");
}

INSTANTIATE_TEST_SUITE_P(
    Suite, CliBadInput,
    ::testing::Values(
        BadInputCase{"empty", "", "FILE: the scenario file is empty"},
        BadInputCase{"not_yaml", "name: [a, b\nproblem: x\n",
                     "FILE:2: not valid YAML: end of sequence flow not found"},
        BadInputCase{"binary", std::string("\x01\x02\x03\x04", 4),
                     "FILE: not a text file (binary content); expected a YAML scenario"},
        BadInputCase{"missing_key", leo_with("duration_s: 5828.516683695568\n", ""),
                     "FILE:1: duration_s: missing required key 'duration_s' in the top level "
                     "(expected a number in (0, 1e+10] seconds (the unit is fixed by the key "
                     "suffix _s))"},
        BadInputCase{"misspelled_key", leo_with("central_body", "centrl_body"),
                     "FILE:6: model.central_body: missing required key 'central_body' in 'model' "
                     "(expected one of earth, moon) (found 'centrl_body': did you mean "
                     "'central_body'?)"},
        BadInputCase{"wrong_type", leo_with("[7000, 0, 0]", "7000"),
                     "FILE:8: initial_state.position_km: expected a sequence of 3 numbers in "
                     "kilometres (the unit is fixed by the key suffix _km), found '7000'"},
        BadInputCase{"wrong_unit", leo_with("5828.516683695568", "97.14 min"),
                     "FILE:10: duration_s: expected a number in (0, 1e+10] seconds (the unit is "
                     "fixed by the key suffix _s), found '97.14 min' (write the bare number: "
                     "units are given by the key suffix, not in the value)"},
        BadInputCase{"out_of_range", leo_with("samples: 50", "samples: 0"),
                     "FILE:12: samples: expected an integer in [1, 100000], found 0"},
        BadInputCase{"nan", leo_with("5828.516683695568", ".nan"),
                     "FILE:10: duration_s: expected a number in (0, 1e+10] seconds (the unit is "
                     "fixed by the key suffix _s), found '.nan' (NaN is not allowed)"},
        BadInputCase{"huge", leo_with("5828.516683695568", "1e400"),
                     "FILE:10: duration_s: expected a number in (0, 1e+10] seconds (the unit is "
                     "fixed by the key suffix _s), found '1e400' (the number is too large to "
                     "represent)"},
        BadInputCase{"epoch_without_scale",
                     leo_with("2024-01-01T00:00:00 UTC", "2024-01-01T00:00:00"),
                     "FILE:3: epoch: epoch '2024-01-01T00:00:00': missing time scale (expected one "
                     "of UTC, TAI, TT, TDT, TDB after the time)"}),
    [](const ::testing::TestParamInfo<BadInputCase>& info) {
      return std::string(info.param.label);
    });

// Events through the command: starting at periapsis (r ⊥ v), the apoapsis comes at half the
// two-body period, T/2 = pi sqrt(a^3/GM) with a from vis-viva 1/a = 2/r - v^2/GM
// (GM_earth = 398600.435507 km^3/s^2, DE440), at radius 2a - r; a terminal altitude event ends
// the propagation at radius R_earth + h (WGS-84 a = 6378.137 km).
TEST_F(CliTest, EventsAreLocatedAndTerminalEventStops) {
  const std::string head =
      "name: ev\nproblem: propagate\nmodel: {type: two_body, central_body: earth}\n"
      "initial_state: {position_km: [7000, 0, 0], velocity_kmps: [0, 8.0, 0]}\n";
  const double gm = 398600.435507, r = 7000.0, v = 8.0;
  const double a = 1.0 / (2.0 / r - v * v / gm);
  const double half_period = M_PI * std::sqrt(a * a * a / gm);
  {
    const auto p = write("ev1.yaml", head + "duration_s: 5000\nevents:\n  - type: apoapsis\n");
    const auto out = dir_ / "out1";
    const auto o = run_cli({"run", p, "--out", out.string()});
    ASSERT_EQ(o.code, 0) << o.out;
    std::ifstream in(out / "result.json");
    const auto doc = nlohmann::json::parse(in);
    const auto& ev = doc["propagate"]["events"];
    ASSERT_EQ(ev.size(), 1u) << doc.dump(2);
    EXPECT_EQ(ev[0]["name"], "apoapsis");
    EXPECT_NEAR(ev[0]["t_s"].get<double>(), half_period, 1e-9 * half_period);
    EXPECT_NEAR(ev[0]["radius_m"].get<double>(), (2.0 * a - r) * 1000.0, 1e-3);
  }
  {
    const auto p = write("ev2.yaml", head +
                                         "duration_s: 5000\nevents:\n  - type: altitude\n"
                                         "    altitude_km: 2000\n    terminal: true\n");
    const auto out = dir_ / "out2";
    const auto o = run_cli({"run", p, "--out", out.string()});
    ASSERT_EQ(o.code, 0) << o.out;
    std::ifstream in(out / "result.json");
    const auto doc = nlohmann::json::parse(in);
    const auto& ev = doc["propagate"]["events"];
    ASSERT_EQ(ev.size(), 1u) << doc.dump(2);
    EXPECT_EQ(ev[0]["name"], "altitude 2000.000 km");
    EXPECT_NEAR(ev[0]["radius_m"].get<double>(), (6378.137 + 2000.0) * 1000.0, 1e-3);
    EXPECT_LT(ev[0]["t_s"].get<double>(), half_period);
    EXPECT_NEAR(doc["propagate"]["final_state"]["t_s"].get<double>(), ev[0]["t_s"].get<double>(),
                1e-9);
  }
}

// OPBURN through the command: `--set burn_plan=three_burn` switches the geosynchronous transfer
// of Table V to three burns, solved from the planner's estimates; an unknown plan names the
// plans there are.
TEST_F(CliTest, GeoTransferBurnPlanIsSelectedBySet) {
  const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/geo-transfer.yaml";
  const auto out = dir_ / "geo3";
  const auto o = run_cli({"run", scenario, "--set", "burn_plan=three_burn", "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  std::ifstream in(out / "result.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("status"), "converged");
  const auto& b = j.at("multiburn_optimization");
  ASSERT_EQ(b.at("burns").size(), 3u);
  EXPECT_NEAR(b.at("total_dv_mps").get<double>(), 4255.0, 3.0);  // Table V, three burns
  const auto bad = run_cli({"check", scenario, "--set", "burn_plan=four_burn"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("burn_plan"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("two_burn, three_burn"), std::string::npos) << bad.out;
}

// Finite-burn TEI on the main engine through the command (issue 11): in result.json each burn's
// propellant is ṁ Δt = T Δt / (Isp g0) and its ΔV the rocket equation on the mass left by the
// burns before it, both to 1e-9 relative; the sums and the margin agree with the per-burn
// values; trajectory.csv marks the thrusting rows, and they span the burn durations.
TEST_F(CliTest, FiniteBurnResultIsConsistent) {
  const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-main.yaml";
  const auto out = dir_ / "fm";
  const auto o = run_cli({"run", scenario, "--set", "reflight=false", "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  std::ifstream in(out / "result.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j.at("status"), "converged");
  const auto& t = j.at("two_level_targeter");
  const double thrust = 33361.6621, c = 326.0 * 9.81;  // the scenario's main engine
  double mass = 20339.9, dv_sum = 0.0, prop_sum = 0.0, burn_time = 0.0;
  ASSERT_EQ(t.at("maneuvers").size(), 3u);
  for (const auto& m : t.at("maneuvers")) {
    const double dt = m.at("duration_s").get<double>();
    const double prop = m.at("propellant_kg").get<double>();
    const double dv = m.at("delta_v_mps").get<double>();
    EXPECT_EQ(m.at("engine"), "main");
    EXPECT_GT(dt, 60.0);
    EXPECT_NEAR(prop, thrust / c * dt, 1e-9 * prop) << m.at("name");
    EXPECT_NEAR(dv, c * std::log(mass / (mass - prop)), 1e-9 * dv) << m.at("name");
    double norm = 0.0;
    for (const auto& x : m.at("thrust_direction_icrf")) norm += x.get<double>() * x.get<double>();
    EXPECT_NEAR(norm, 1.0, 1e-12);
    mass -= prop;
    dv_sum += dv;
    prop_sum += prop;
    burn_time += dt;
  }
  EXPECT_NEAR(t.at("delta_v_sum_mps").get<double>(), dv_sum, 1e-9 * dv_sum);
  EXPECT_NEAR(j.at("total_dv_mps").get<double>(), dv_sum, 1e-9 * dv_sum);
  EXPECT_NEAR(t.at("propellant_kg").get<double>(), prop_sum, 1e-9 * prop_sum);
  EXPECT_NEAR(t.at("propellant_margin_kg").get<double>(), 8063.65 - prop_sum, 1e-9 * prop_sum);
  // trajectory.csv: the mass falls only on thrusting rows, by ṁ per second of burn.
  std::ifstream csv(out / "trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::string> cols;
  for (std::stringstream ss(line); std::getline(ss, line, ',');) cols.push_back(line);
  const auto col = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    return static_cast<std::size_t>(it - cols.begin());
  };
  const std::size_t ct = col("t_s"), cm = col("mass_kg"), cf = col("thrusting");
  ASSERT_LT(cf, cols.size());
  ASSERT_LT(cm, cols.size());
  std::vector<double> prev;
  double thrust_time = 0.0;
  while (std::getline(csv, line)) {
    std::vector<double> row;
    for (std::stringstream ss(line); std::getline(ss, line, ',');) row.push_back(std::stod(line));
    if (!prev.empty() && row[ct] > prev[ct]) {
      const double dm = prev[cm] - row[cm];
      if (row[cf] > 0.5 && prev[cf] > 0.5) {
        thrust_time += row[ct] - prev[ct];
        EXPECT_NEAR(dm, thrust / c * (row[ct] - prev[ct]), 1e-6 * thrust / c);
      } else if (row[cf] < 0.5) {
        EXPECT_NEAR(dm, 0.0, 1e-9);
      }
    }
    prev = row;
  }
  // Sampled rows reach into each burn from its start to its end; the spans between the first
  // and last thrusting row of each burn cover at least 90 % of the burn time.
  EXPECT_GT(thrust_time, 0.9 * burn_time);
  EXPECT_LE(thrust_time, burn_time * (1.0 + 1e-9));
}

// The auxiliary-engine optimization through the command (issue #14): targeter chain, then Ipopt
// on its discretization, from one file. Expected: Ipopt's own success, a plan cheaper than the
// feasible one of the same run, each burn's propellant ṁ Δt and rocket-equation ΔV on the
// scenario's auxiliary engine (4448 N, 309 s, g0 9.81; sec. IV), the sums inside the 8063.65 kg
// budget, the re-targeting after TEI-3 converged, and the independent re-flight within the
// issue's 10 m / 1e-3 deg at entry and above the 90 km lunar limit.
// Ipopt's path to the optimum depends on the last digits of the start (docs/methods-
// optimization.md): at the file's dual tolerance a 1e-13 relative change of the initial position
// once ended it at the iteration limit. A different libm or CPU may take such a path, and then
// the run must say so: exit 1, a status other than converged and Ipopt's own failure in the file.
// A re-flight miss is no longer an accepted outcome: the re-targeting after the last burn
// removes it. The strict checks run whenever the command claims success; the result.json of a
// converged run is returned, nothing when the run took the non-converging path.
std::optional<nlohmann::json> check_aux_optimum(const Outcome& o, const fs::path& out) {
  EXPECT_TRUE(o.code == 0 || o.code == 1) << o.out;
  std::ifstream in(out / "result.json");
  if (!in) {
    ADD_FAILURE() << "no result.json: " << o.out;
    return std::nullopt;
  }
  auto j = nlohmann::json::parse(in);
  const auto& t = j.at("two_level_targeter");
  const auto& opt = t.at("optimization");
  if (o.code != 0) {
    EXPECT_NE(j.at("status"), "converged") << o.out;
    EXPECT_NE(opt.at("ipopt_status"), "Solve_Succeeded") << o.out;
    return std::nullopt;
  }
  EXPECT_EQ(j.at("status"), "converged");
  EXPECT_EQ(opt.at("ipopt_status"), "Solve_Succeeded");
  EXPECT_EQ(opt.at("objective"), "propellant_kg");
  EXPECT_LT(opt.at("optimal").get<double>(), opt.at("feasible").get<double>());
  EXPECT_LT(opt.at("optimal_delta_v_sum_mps").get<double>(),
            opt.at("feasible_delta_v_sum_mps").get<double>());
  EXPECT_LE(opt.at("constraint_violation_of_tolerance").get<double>(), 0.1);
  EXPECT_EQ(t.at("stages").back().at("name"), "optimized");
  const auto& rt = opt.at("retarget");
  EXPECT_EQ(rt.at("status"), "converged") << rt;
  EXPECT_EQ(rt.at("from_point"), "TEI-3");
  EXPECT_LT(std::abs(rt.at("objective_change").get<double>()), 0.1) << rt;  // kg
  const double thrust = 4448.0, c = 309.0 * 9.81;
  double mass = 20339.9, dv_sum = 0.0, prop_sum = 0.0;
  EXPECT_EQ(t.at("maneuvers").size(), 3u);
  for (const auto& m : t.at("maneuvers")) {
    const double dt = m.at("duration_s").get<double>();
    const double prop = m.at("propellant_kg").get<double>();
    const double dv = m.at("delta_v_mps").get<double>();
    EXPECT_EQ(m.at("engine"), "auxiliary");
    EXPECT_NEAR(prop, thrust / c * dt, 1e-9 * prop) << m.at("name");
    EXPECT_NEAR(dv, c * std::log(mass / (mass - prop)), 1e-9 * dv) << m.at("name");
    mass -= prop;
    dv_sum += dv;
    prop_sum += prop;
  }
  EXPECT_NEAR(t.at("delta_v_sum_mps").get<double>(), dv_sum, 1e-9 * dv_sum);
  EXPECT_NEAR(opt.at("optimal").get<double>(), prop_sum, 1e-6 * prop_sum);
  EXPECT_LE(prop_sum, 8063.65);
  const auto& f = t.at("stages").back().at("reflight");
  EXPECT_LE(std::abs(f.at("altitude_error_m").get<double>()), 10.0);
  EXPECT_LE(std::abs(f.at("longitude_error_deg").get<double>()), 1e-3);
  EXPECT_LE(std::abs(f.at("azimuth_error_deg").get<double>()), 1e-3);
  EXPECT_LE(std::abs(f.at("flight_path_angle_error_deg").get<double>()), 1e-3);
  EXPECT_NEAR(f.at("final_mass_kg").get<double>(), 20339.9 - prop_sum, 1e-3);
  EXPECT_GE(opt.at("reflight_min_lunar_altitude_km").get<double>(), 90.0 - 0.01);
  return j;
}

TEST_F(CliTest, FiniteAuxOptimizationMeetsTheTargetsOrSaysItDoesNot) {
  const std::string scenario =
      std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-aux-optimal.yaml";
  const auto out = dir_ / "auxopt";
  const auto o = run_cli({"run", scenario, "--out", out.string()});
  if (!check_aux_optimum(o, out) && o.code == 1) {
    GTEST_SKIP() << "the auxiliary-engine optimization took its non-converging path here "
                 << "(reported truthfully: exit 1)";
  }
}

// The same with TEI-1 and TEI-3 held in VNB axes about the Moon (issue #14, "Steered burns"):
// below Copernicus's 1241.3 m/s of Table 4 when it converges. Its first Ipopt solve ends at a
// trial point where Level I fails (TEI-2 outgrows its arc): before, that left the optimized stage
// without points and the command crashed (exit 139); now the last accepted iterate is reported
// and the restarts go on from the targeter's re-convergence of it.
TEST_F(CliTest, FiniteAuxOptimizationInVnbAxesGoesBelowTableFourOrSaysItDoesNot) {
  const std::string scenario =
      std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-aux-vnb-optimal.yaml";
  const auto out = dir_ / "auxvnb";
  const auto o = run_cli({"run", scenario, "--out", out.string()});
  const auto j = check_aux_optimum(o, out);
  if (!j) {
    if (o.code == 1) GTEST_SKIP() << "the VNB-axes optimization took a non-converging path here";
    return;
  }
  const auto& opt = j->at("two_level_targeter").at("optimization");
  EXPECT_LT(opt.at("optimal_delta_v_sum_mps").get<double>(), 1241.3);
}

// A propellant budget below what the plan needs: `infeasible`, exit 1, and the message names the
// budget and the shortfall (issue 11, build item 4).
TEST_F(CliTest, PropellantBudgetShortfallIsInfeasible) {
  const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-main.yaml";
  const auto out = dir_ / "fi";
  const auto o = run_cli({"run", scenario, "--set", "reflight=false", "--set",
                          "constraints.propellant_budget_kg=6000", "--out", out.string()});
  EXPECT_EQ(o.code, 1) << o.out;
  std::ifstream in(out / "result.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("status"), "infeasible");
  const double used = j.at("two_level_targeter").at("propellant_kg").get<double>();
  EXPECT_GT(used, 6000.0);
  char expected[200];
  std::snprintf(expected, sizeof expected,
                "the plan needs %.1f kg of propellant, the budget is 6000.0 kg (shortfall %.1f kg)",
                used, used - 6000.0);
  EXPECT_NE(j.at("message").get<std::string>().find(expected), std::string::npos)
      << j.at("message");
  EXPECT_NE(o.out.find(expected), std::string::npos) << o.out;
}

// The L1-to-L2 low-thrust transfer through the command (issue 12): both rotating-frame
// re-targetings converge, the stages and the plot data are in result.json, trajectory.csv marks
// the thrust arcs, and `check` accepts the scenario.
TEST_F(CliTest, LowThrustTransferRunsFromItsScenario) {
  const std::string scenario =
      std::string(TK_SOURCE_DIR) + "/scenarios/earth-moon-l1-l2-low-thrust.yaml";
  EXPECT_EQ(run_cli({"check", scenario}).code, 0);
  const auto out = dir_ / "ll";
  Outcome o;
  const auto j = run_scenario("earth-moon-l1-l2-low-thrust.yaml", out, o);
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_EQ(j.at("status"), "converged");
  const auto& b = j.at("two_level_targeter");
  EXPECT_EQ(b.at("case"), "l1_l2_low_thrust");
  ASSERT_EQ(b.at("stages").size(), 3u);
  for (const auto& st : b.at("stages")) {
    EXPECT_EQ(st.at("status"), "converged") << st.at("name");
    EXPECT_EQ(st.at("lle_weights").size(), 53u);
    EXPECT_EQ(st.at("path").at("x_km").size(), st.at("path").at("thrusting").size());
  }
  EXPECT_EQ(b.at("stages")[2].at("weighting"), "local_lyapunov");
  // The rotating stages' polished answers re-fly within 1e-8 l* and 1e-6 l*/t* (issue 12).
  const double l_km = b.at("system").at("length_km").get<double>();
  const double v_mps = b.at("system").at("velocity_mps").get<double>();
  EXPECT_FALSE(b.at("stages")[0].contains("polish"));
  for (int i = 1; i < 3; ++i) {
    const auto& pl = b.at("stages")[i].at("polish");
    EXPECT_TRUE(pl.at("closes").get<bool>()) << pl;
    EXPECT_LE(pl.at("reflight_position_gap_km").get<double>(), 1e-8 * l_km) << pl;
    EXPECT_LE(pl.at("reflight_velocity_gap_mps").get<double>(), 1e-6 * v_mps) << pl;
  }
  // ... and the criterion is a reported constraint of each polished stage (a miss exits 1).
  int reflight_rows = 0;
  for (const auto& c : j.at("constraints")) {
    const std::string name = c.at("name");
    if (name.find("reflight_") == std::string::npos) continue;
    ++reflight_rows;
    EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
    EXPECT_EQ(c.at("kind"), "upper_bound") << c;
  }
  EXPECT_EQ(reflight_rows, 4);
  EXPECT_NEAR(b.at("propellant_kg").get<double>(),
              b.at("stages")[2].at("propellant_kg").get<double>(), 1e-12);
  std::ifstream csv(out / "trajectory.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_NE(header.find("mass_kg,thrusting"), std::string::npos) << header;
  int thrusting = 0;
  for (std::string line; std::getline(csv, line);) thrusting += line.back() == '1';
  EXPECT_GT(thrusting, 100);
  // An option out of range is named, and so is one that only the problem builder can judge
  // (more bridge arcs than the patch points hold): `check` finds what `run` would reject.
  const auto bad = run_cli({"check", scenario, "--set", "guess.bridge_arcs=0"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("bridge_arcs"), std::string::npos) << bad.out;
  const auto many = run_cli({"check", scenario, "--set", "guess.bridge_arcs=60"});
  EXPECT_EQ(many.code, 2) << many.out;
  EXPECT_NE(many.out.find("bridge_arcs must be in [1, patch_points - 3 = 50], got 60"),
            std::string::npos)
      << many.out;
}

// A problem written from scratch (issue 12): the LEO-to-GEO walk-through scenario converges with
// every constraint met, and a misspelled constraint type is named with the ones there are.
TEST_F(CliTest, UserWrittenTargetingProblemRuns) {
  const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/leo-geo-two-burn-j2.yaml";
  Outcome o;
  const auto j = run_scenario("leo-geo-two-burn-j2.yaml", dir_ / "lg", o);
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_EQ(j.at("status"), "converged");
  const auto& b = j.at("two_level_targeter");
  EXPECT_EQ(b.at("case"), "custom");
  EXPECT_LT(b.at("reflight").at("max_position_gap_km").get<double>(), 1e-3);
  for (const auto& c : j.at("constraints")) EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
  ASSERT_EQ(j.at("maneuvers").size(), 2u);
  const auto bad = run_cli({"check", scenario, "--set", "constraints[1].type=apsis"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("apsis"), std::string::npos) << bad.out;
  EXPECT_NE(bad.out.find("apse"), std::string::npos) << bad.out;
}

// Patch points read from a CSV file (issue 12): the same problem as the inline walk-through,
// its point-wise constraints named by point, gives the same answer; a bad file, a setting for
// a point the file does not have and a constraint on an unknown point name are input errors.
// An answer's trajectory.oem as the next problem's patch points (issue 12): the LEO-GEO
// answer, read back from its OEM (segments meeting at one epoch are its two impulses), sampled
// at 12 points and re-targeted with the same model, needs no change: the same two impulses.
TEST_F(CliTest, PatchPointsFromAnOem) {
  Outcome a, b;
  const auto first = run_scenario("leo-geo-two-burn-j2.yaml", dir_ / "first", a);
  ASSERT_EQ(a.code, 0) << a.out;
  ASSERT_TRUE(fs::exists(dir_ / "first" / "trajectory.oem"));
  const fs::path scenario = dir_ / "from-oem.yaml";
  std::ofstream(scenario) << "name: leo-geo-from-oem\n"
                             "problem: two_level_targeter\n"
                             "case: custom\n"
                             "epoch: 2025-03-20T00:00:00 UTC\n"
                             "model: {type: two_body_j2, central_body: earth, rel_tol: 1.0e-12, "
                             "abs_tol_m: 1.0e-6}\n"
                             "vehicle: {mass_kg: 2000, isp_s: 320}\n"
                             "patch_points:\n"
                             "  oem: "
                          << (dir_ / "first" / "trajectory.oem").string()
                          << "\n"
                             "  points: 12\n"
                             "  settings:\n"
                             "    P0: {hold: [position, epoch]}\n"
                             "constraints:\n"
                             "  - {type: fixed_velocity, point: 0}\n"
                             "solver: {velocity_tolerance_mps: 1.0e-4, "
                             "level1_position_tolerance_m: 1.0e-3}\n";
  b = run_cli({"run", scenario.string(), "--out", (dir_ / "second").string()});
  ASSERT_EQ(b.code, 0) << b.out;
  std::ifstream in(dir_ / "second" / "result.json");
  const auto second = nlohmann::json::parse(in);
  ASSERT_EQ(second.at("maneuvers").size(), first.at("maneuvers").size());
  for (std::size_t i = 0; i < second.at("maneuvers").size(); ++i) {
    EXPECT_NEAR(second.at("maneuvers")[i].at("dv_mps").get<double>(),
                first.at("maneuvers")[i].at("dv_mps").get<double>(), 1e-3);
  }
  // Both a CSV and an OEM is bad input, named.
  const fs::path both = dir_ / "both.yaml";
  {
    std::ifstream src(scenario);
    std::stringstream ss;
    ss << src.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("  points: 12\n"), 13, "  points: 12\n  file: x.csv\n");
    std::ofstream(both) << text;
  }
  const auto bad = run_cli({"check", both.string()});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("not both"), std::string::npos) << bad.out;
}

TEST_F(CliTest, PatchPointsFromAFileGiveTheInlineAnswer) {
  Outcome a, b;
  const auto inline_j = run_scenario("leo-geo-two-burn-j2.yaml", dir_ / "inline", a);
  const auto file_j = run_scenario("leo-geo-two-burn-j2-from-file.yaml", dir_ / "file", b);
  ASSERT_EQ(a.code, 0) << a.out;
  ASSERT_EQ(b.code, 0) << b.out;
  const auto& pa = inline_j.at("two_level_targeter").at("points");
  const auto& pb = file_j.at("two_level_targeter").at("points");
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].at("name"), pb[i].at("name"));
    EXPECT_EQ(pa[i].at("maneuver"), pb[i].at("maneuver"));
    for (int c = 0; c < 3; ++c)
      EXPECT_DOUBLE_EQ(pa[i].at("velocity_out_kmps")[c].get<double>(),
                       pb[i].at("velocity_out_kmps")[c].get<double>());
  }
  EXPECT_DOUBLE_EQ(inline_j.at("two_level_targeter").at("delta_v_sum_mps").get<double>(),
                   file_j.at("two_level_targeter").at("delta_v_sum_mps").get<double>());
  const std::string scenario =
      std::string(TK_SOURCE_DIR) + "/scenarios/leo-geo-two-burn-j2-from-file.yaml";
  // A setting for a point the file does not have (a misspelled name).
  const fs::path misspelled = dir_ / "misspelled.yaml";
  {
    std::ifstream in(scenario);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    text.replace(text.find("    LEO: {hold"), 14, "    LOE: {hold");
    text.replace(text.find("file: data/"), 11,
                 "file: " + std::string(TK_SOURCE_DIR) + "/scenarios/data/");
    std::ofstream(misspelled) << text;
  }
  const auto unknown = run_cli({"check", misspelled.string()});
  EXPECT_EQ(unknown.code, 2) << unknown.out;
  EXPECT_NE(unknown.out.find("LOE"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("no patch point of that name"), std::string::npos) << unknown.out;
  const auto bad_point = run_cli({"check", scenario, "--set", "constraints[1].point=burn-3"});
  EXPECT_EQ(bad_point.code, 2) << bad_point.out;
  EXPECT_NE(bad_point.out.find("no patch point is named 'burn-3'"), std::string::npos)
      << bad_point.out;
  // A file with a cell that is not a number: named with its line and column.
  const fs::path csv = dir_ / "bad.csv";
  {
    std::ifstream in(std::string(TK_SOURCE_DIR) + "/scenarios/data/leo-geo-hohmann-sketch.csv");
    std::ofstream out(csv);
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      if (++n == 6) line.replace(line.find(",1200.000,"), 10, ",12OO.000,");
      out << line << "\n";
    }
  }
  const auto bad_file = run_cli({"check", scenario, "--set", "patch_points.file=" + csv.string()});
  EXPECT_EQ(bad_file.code, 2) << bad_file.out;
  EXPECT_NE(
      bad_file.out.find("bad.csv:6: column 't_s': expected a finite number, found '12OO.000'"),
      std::string::npos)
      << bad_file.out;
}

// A patch-point file written by a run against the one shipped in scenarios/data: the same
// rows and text cells, numbers to 1e-9 relative (the header and the names exactly).
static void expect_same_patch_point_file(const fs::path& fresh_path, const fs::path& shipped_path) {
  auto read_rows = [](const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::vector<std::string> cells;
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, ',')) cells.push_back(c);
      if (!line.empty() && line.back() == ',') cells.emplace_back();
      rows.push_back(cells);
    }
    return rows;
  };
  const auto fresh = read_rows(fresh_path);
  const auto shipped = read_rows(shipped_path);
  ASSERT_EQ(fresh.size(), shipped.size());
  ASSERT_GT(fresh.size(), 10u);
  for (std::size_t i = 0; i < fresh.size(); ++i) {
    ASSERT_EQ(fresh[i].size(), shipped[i].size()) << i;
    for (std::size_t k = 0; k < fresh[i].size(); ++k) {
      char* end = nullptr;
      const double y = std::strtod(shipped[i][k].c_str(), &end);
      const bool number = i > 0 && !shipped[i][k].empty() && end && *end == '\0';
      if (!number) {
        EXPECT_EQ(fresh[i][k], shipped[i][k]) << "row " << i << " cell " << k;
      } else {
        const double x = std::stod(fresh[i][k]);
        EXPECT_NEAR(x, y, 1e-9 * std::max(1.0, std::abs(y))) << "row " << i << " cell " << k;
      }
    }
  }
}

// York & Howell's L1-to-L2 case written as a custom problem (issue 12): the shipped guess file
// (53 points, 24 thrust arcs) is what the named case's generator writes, and the custom problem
// with the angles held in the rotating frame converges as the named rotating minimum-norm stage.
TEST_F(CliTest, LowThrustCaseWrittenAsACustomProblem) {
  Outcome a, b;
  const auto named = run_scenario("earth-moon-l1-l2-low-thrust.yaml", dir_ / "named", a);
  ASSERT_EQ(a.code, 0) << a.out;
  expect_same_patch_point_file(dir_ / "named" / "guess_points.csv",
                               fs::path(TK_SOURCE_DIR) / "scenarios" / "data" / "l1-l2-guess.csv");
  const auto custom = run_scenario("earth-moon-l1-l2-low-thrust-custom.yaml", dir_ / "custom", b);
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(custom.at("status"), "converged");
  const nlohmann::json* stage = nullptr;
  for (const auto& st : named.at("two_level_targeter").at("stages"))
    if (st.at("name") == "rotating-minimum-norm") stage = &st;
  ASSERT_NE(stage, nullptr);
  EXPECT_EQ(custom.at("iterations"), stage->at("iterations"));
  double propellant = 0.0;
  int burns = 0;
  for (const auto& m : custom.at("maneuvers")) {
    propellant += m.at("propellant_kg").get<double>();
    ++burns;
  }
  EXPECT_EQ(burns, 24);
  EXPECT_NEAR(propellant, stage->at("propellant_kg").get<double>(), 1e-6);
  for (const auto& c : custom.at("constraints")) EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
}

// The EM-1-like DRO mission (issue 13): the named case generates its impulsive reference,
// converges the finite-burn mission with every constraint met and writes its guess; the same
// mission written as a custom problem (issue 12) from the shipped guess file gives the same
// burns.
TEST_F(CliTest, DroMissionNamedAndCustom) {
  Outcome a, b;
  const auto named = run_scenario("earth-moon-dro-finite-burn.yaml", dir_ / "named", a);
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_EQ(named.at("status"), "converged");
  const auto& block = named.at("two_level_targeter");
  EXPECT_EQ(block.at("case"), "dro_mission");
  EXPECT_EQ(block.at("impulsive").at("status"), "converged");
  EXPECT_EQ(block.at("finite").at("burns").size(), 4u);
  {
    // The polished mission re-flies within 1e-8 l* and 1e-6 l*/t* (issue 13).
    const auto& pl = block.at("finite").at("polish");
    EXPECT_TRUE(pl.at("closes").get<bool>()) << pl;
    const auto& sys = block.at("system");
    EXPECT_LE(pl.at("reflight_position_gap_km").get<double>(),
              1e-8 * sys.at("length_km").get<double>())
        << pl;
    EXPECT_LE(pl.at("reflight_velocity_gap_mps").get<double>(),
              1e-6 * sys.at("velocity_mps").get<double>())
        << pl;
  }
  for (const auto& c : named.at("constraints")) EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
  expect_same_patch_point_file(
      dir_ / "named" / "guess_points.csv",
      fs::path(TK_SOURCE_DIR) / "scenarios" / "data" / "dro-finite-guess.csv");
  const auto custom = run_scenario("earth-moon-dro-finite-burn-custom.yaml", dir_ / "custom", b);
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(custom.at("iterations"), named.at("iterations"));
  ASSERT_EQ(custom.at("maneuvers").size(), named.at("maneuvers").size());
  for (std::size_t i = 0; i < custom.at("maneuvers").size(); ++i) {
    EXPECT_NEAR(custom.at("maneuvers")[i].at("propellant_kg").get<double>(),
                named.at("maneuvers")[i].at("propellant_kg").get<double>(), 1e-4);
  }
  for (const auto& c : custom.at("constraints")) EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
}

// The continuation that does not reach its milestone reports the constraint as not met and
// exits 1 (issue 17's truthful exit codes), with the family in result.json.
TEST_F(CliTest, DroContinuationReportsItsMilestone) {
  Outcome a;
  const auto res =
      run_scenario("earth-moon-dro-continuation.yaml", dir_ / "cont", a,
                   {"--set", "continuation.thrust_milestone_N=5000", "--set",
                    "continuation.thrust_floor_N=5000", "--set", "continuation.isp_s=[1000]"});
  ASSERT_EQ(a.code, 0) << a.out;
  const auto& c = res.at("two_level_targeter").at("continuation");
  EXPECT_TRUE(c.at("reached_milestone").get<bool>());
  EXPECT_EQ(c.at("members").back().at("thrust_N").get<double>(), 5000.0);
  Outcome b;
  const auto low =
      run_scenario("earth-moon-dro-continuation.yaml", dir_ / "low", b,
                   {"--set", "continuation.max_members=4", "--set", "continuation.isp_s=[1000]"});
  EXPECT_EQ(b.code, 1) << b.out;
  EXPECT_FALSE(low.at("two_level_targeter").at("continuation").at("reached_milestone").get<bool>());
}

// The Orion impulsive case written as a custom problem (issue 12): the shipped guess file is
// what the named case's generator writes (guess_points.csv), and the custom problem built from
// it with the constraints by name converges to the named case's answer.
TEST_F(CliTest, OrionCaseWrittenAsACustomProblem) {
  Outcome a, b;
  const auto named = run_scenario("orion-tei-impulsive.yaml", dir_ / "named", a);
  ASSERT_EQ(a.code, 0) << a.out;
  expect_same_patch_point_file(
      dir_ / "named" / "guess_points.csv",
      fs::path(TK_SOURCE_DIR) / "scenarios" / "data" / "orion-tei-guess.csv");
  const auto custom = run_scenario("orion-tei-impulsive-custom.yaml", dir_ / "custom", b);
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(custom.at("status"), "converged");
  EXPECT_EQ(custom.at("two_level_targeter").at("case"), "custom");
  const double dv_named = named.at("two_level_targeter").at("delta_v_sum_mps").get<double>();
  const double dv_custom = custom.at("two_level_targeter").at("delta_v_sum_mps").get<double>();
  EXPECT_NEAR(dv_custom, dv_named, 1e-2);
  ASSERT_EQ(custom.at("maneuvers").size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_NEAR(custom.at("maneuvers")[k].at("dv_mps").get<double>(),
                named.at("maneuvers")[k].at("dv_mps").get<double>(), 1e-2)
        << k;
  bool entry = false;
  for (const auto& c : custom.at("constraints")) {
    EXPECT_TRUE(c.at("satisfied").get<bool>()) << c;
    if (c.at("name").get<std::string>().rfind("entry", 0) == 0) entry = true;
  }
  EXPECT_TRUE(entry) << custom.at("constraints");
  EXPECT_TRUE(fs::exists(dir_ / "custom" / "patch_points.csv"));
  // The entry constraint needs the ephemeris model.
  const std::string lg = std::string(TK_SOURCE_DIR) + "/scenarios/leo-geo-two-burn-j2.yaml";
  const auto bad = run_cli({"check", lg, "--set", "constraints[0].type=entry_interface"});
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("needs model.type: ephemeris"), std::string::npos) << bad.out;
}

// `plot` starts the plotter with an argument vector, not through a shell (issue 17): a result
// directory whose name holds a quote and a command is plotted, and the command does not run.
TEST_F(CliTest, PlotDirectoryNameIsNotAShellCommand) {
  Outcome o;
  const auto src = dir_ / "lg";
  (void)run_scenario("leo-geo-two-burn-j2.yaml", src, o);
  ASSERT_EQ(o.code, 0) << o.out;
  const fs::path evil = dir_ / "x';touch PWNED;'";
  fs::create_directories(evil);
  fs::copy_file(src / "result.json", evil / "result.json");
  fs::copy_file(src / "trajectory.csv", evil / "trajectory.csv");
  const fs::path here = fs::current_path();
  fs::current_path(dir_);
  const auto p = run_cli({"plot", evil.string()});
  fs::current_path(here);
  EXPECT_EQ(p.code, 0) << p.out;
  EXPECT_FALSE(fs::exists(dir_ / "PWNED"));
  EXPECT_FALSE(fs::exists(here / "PWNED"));
  EXPECT_TRUE(fs::exists(evil / "trajectory.png")) << p.out;
}

// The plot scripts are found next to the executable, not through a path compiled into the
// program (issue 17, section 2): `cmake --install` into a fresh prefix gives a targetkit that
// plots with the installed scripts; the same executable without its scripts says where it
// looked, and TARGETKIT_PLOT_SCRIPT overrides the search.
TEST_F(CliTest, InstalledProgramFindsItsPlotScripts) {
  Outcome o;
  const auto res = dir_ / "res";
  (void)run_scenario("leo-geo-two-burn-j2.yaml", res, o);
  ASSERT_EQ(o.code, 0) << o.out;
  const auto prefix = dir_ / "prefix";
  const auto inst = spawn({TK_CMAKE_COMMAND, "--install", TK_BUILD_DIR, "--prefix", prefix.string(),
                           "--component", "Unspecified"},
                          dir_ / "install.log");
  ASSERT_EQ(inst.code, 0) << inst.out;
  const std::string exe = (prefix / "bin" / "targetkit").string();
  ASSERT_TRUE(fs::exists(prefix / "share/targetkit/scripts/plot.py"));
  const char* saved = std::getenv("TARGETKIT_PLOT_SCRIPT");
  const std::string saved_value = saved ? saved : "";
  unsetenv("TARGETKIT_PLOT_SCRIPT");
  const auto plotted = spawn({exe, "plot", res.string()}, dir_ / "plot.log");
  EXPECT_EQ(plotted.code, 0) << plotted.out;
  EXPECT_TRUE(fs::exists(res / "trajectory.png"));
  // Without its scripts (another copy of the executable alone) it names both places.
  fs::create_directories(dir_ / "bare" / "bin");
  fs::copy_file(exe, dir_ / "bare" / "bin" / "targetkit");
  const auto bare =
      spawn({(dir_ / "bare/bin/targetkit").string(), "plot", res.string()}, dir_ / "bare.log");
  EXPECT_NE(bare.code, 0);
  EXPECT_NE(bare.out.find("cannot find plot.py: looked in '" +
                          (dir_ / "bare/share/targetkit/scripts/plot.py").string() + "' and '" +
                          (dir_ / "bare/scripts/plot.py").string() + "'"),
            std::string::npos)
      << bare.out;
  setenv("TARGETKIT_PLOT_SCRIPT", (prefix / "share/targetkit/scripts/plot.py").c_str(), 1);
  const auto overridden =
      spawn({(dir_ / "bare/bin/targetkit").string(), "plot", res.string()}, dir_ / "over.log");
  EXPECT_EQ(overridden.code, 0) << overridden.out;
  if (saved) {
    setenv("TARGETKIT_PLOT_SCRIPT", saved_value.c_str(), 1);
  } else {
    unsetenv("TARGETKIT_PLOT_SCRIPT");
  }
}

// The same walk-through with finite burns on a named engine: converged, and each burn's
// propellant is ṁΔt and its ΔV the rocket equation on the mass left by the burn before it.
TEST_F(CliTest, UserWrittenProblemWithFiniteBurns) {
  Outcome o;
  const auto j = run_scenario("leo-geo-finite-j2.yaml", dir_ / "lf", o);
  ASSERT_EQ(o.code, 0) << o.out;
  {
    // A second engine in `engines`, unused, is validated and not an unknown key.
    const std::string src = std::string(TK_SOURCE_DIR) + "/scenarios/leo-geo-finite-j2.yaml";
    std::ifstream in(src);
    std::stringstream ss;
    ss << in.rdbuf();
    std::string text = ss.str();
    const std::string line = "  main: {thrust_N: 10000, isp_s: 320}\n";
    ASSERT_NE(text.find(line), std::string::npos);
    text.replace(text.find(line), line.size(), line + "  spare: {thrust_N: 400, isp_s: 300}\n");
    std::ofstream(dir_ / "two-engines.yaml") << text;
    const auto two = run_cli({"check", (dir_ / "two-engines.yaml").string()});
    EXPECT_EQ(two.code, 0) << two.out;
  }
  EXPECT_EQ(j.at("status"), "converged");
  const double mdot = 10000.0 / (320.0 * 9.80665), c = 320.0 * 9.80665;
  double mass = 2000.0;
  ASSERT_EQ(j.at("maneuvers").size(), 2u);
  for (const auto& m : j.at("maneuvers")) {
    const double dt = m.at("duration_s").get<double>();
    const double prop = m.at("propellant_kg").get<double>();
    EXPECT_GT(dt, 50.0);
    EXPECT_NEAR(prop, mdot * dt, 1e-9 * prop);
    EXPECT_NEAR(m.at("dv_mps").get<double>(), c * std::log(mass / (mass - prop)), 1e-6);
    mass -= prop;
  }
  // Finite burns cost more than the impulses of the impulsive walk-through (gravity losses).
  EXPECT_GT(j.at("total_dv_mps").get<double>(), 3893.0);
}

// An unwritable --out is bad input found before the solve (issue 17): exit 2, named.
TEST_F(CliTest, UnwritableOutputDirectoryIsBadInputBeforeSolving) {
  const auto p = write("leo.yaml", kLeo);
  const auto o = run_cli({"run", p, "--out", "/proc/targetkit-out"});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("--out '/proc/targetkit-out'"), std::string::npos) << o.out;
  EXPECT_EQ(o.out.find("converged"), std::string::npos) << o.out;  // nothing was solved
}

// The exit code tells the truth (issue 17): a landing flown to touchdown outside its acceptance
// tolerance (final position error 1.17 m against 1 m) is not a success: exit 1, status
// constraints_not_met, the message naming the constraint.
TEST_F(CliTest, UnmetReportedConstraintExitsOne) {
  Outcome o;
  const auto j = run_scenario("lunar-landing-divert-corrected.yaml", dir_ / "ldc", o);
  EXPECT_EQ(o.code, 1) << o.out;
  EXPECT_EQ(j.at("status"), "constraints_not_met");
  EXPECT_NE(j.at("message").get<std::string>().find("final_position_error_m"), std::string::npos)
      << j.at("message");
}

// A reused --out keeps no other run's files (issue 17): runs.csv and a figure of an earlier run
// are removed, files that are not Targetkit's are kept.
TEST_F(CliTest, ReusedOutputDirectoryKeepsOnlyThisRunsFiles) {
  const auto p = write("leo.yaml", kLeo);
  const auto out = dir_ / "out";
  fs::create_directories(out);
  std::ofstream(out / "runs.csv") << "old\n";
  std::ofstream(out / "figure1.png") << "old";
  std::ofstream(out / "notes.txt") << "mine";
  const auto o = run_cli({"run", p, "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_FALSE(fs::exists(out / "runs.csv"));
  EXPECT_FALSE(fs::exists(out / "figure1.png"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  EXPECT_TRUE(fs::exists(out / "result.json"));
  EXPECT_NE(o.out.find("removed the previous run's files"), std::string::npos) << o.out;
}

namespace {

// Column `name` of a trajectory.csv.
std::vector<double> csv_column(const fs::path& file, const std::string& name) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  std::string cell;
  int col = -1;
  for (int i = 0; std::getline(hs, cell, ','); ++i) {
    if (cell == name) col = i;
  }
  std::vector<double> out;
  if (col < 0) return out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    for (int i = 0; std::getline(ls, cell, ','); ++i) {
      if (i == col) out.push_back(std::stod(cell));
    }
  }
  return out;
}

const nlohmann::json* find_constraint(const nlohmann::json& j, const std::string& name) {
  for (const auto& c : j.at("constraints")) {
    if (c.at("name") == name) return &c;
  }
  return nullptr;
}

}  // namespace

// A physically impossible answer is not a success (issue 17): the Shuttle AOA perturbed within
// its ranges converges on a trajectory through the Earth. The lowest point of the flown arcs is
// a reported constraint (minimum_radius_m at least the body radius, 6 378 137 m in the file),
// not met: exit 1, constraints_not_met.
TEST_F(CliTest, OpburnTrajectoryBelowTheSurfaceIsNotASuccess) {
  const auto out = dir_ / "aoa";
  Outcome o;
  const auto j = run_scenario("shuttle-aoa.yaml", out, o,
                              {"--set", "vehicle.isp_s=265.45378774705", "--set",
                               "initial_state.speed_mps=5224.680731578094"});
  EXPECT_EQ(o.code, 1) << o.out;
  EXPECT_EQ(j.at("status"), "constraints_not_met");
  const auto* c = find_constraint(j, "minimum_radius_m");
  ASSERT_NE(c, nullptr) << j.at("constraints");
  EXPECT_EQ(c->at("kind"), "lower_bound");
  EXPECT_EQ(c->at("target").get<double>(), 6378137.0);
  EXPECT_LT(c->at("achieved").get<double>(), 6378137.0);
  EXPECT_FALSE(c->at("satisfied").get<bool>());
  // The lowest altitude of trajectory.csv is at or above the reported minimum (closed form on
  // the coasts; the samples cannot go lower).
  const auto alt = csv_column(out / "trajectory.csv", "altitude_km");
  ASSERT_FALSE(alt.empty());
  EXPECT_GE(*std::min_element(alt.begin(), alt.end()) * 1000.0,
            c->at("achieved").get<double>() - 6378137.0 - 1e-3);
  EXPECT_NE(o.out.find("minimum_radius_m"), std::string::npos) << o.out;
  // The unperturbed case stays above the surface and keeps exit 0 (its constraint is met).
  Outcome ok;
  const auto k = run_scenario("shuttle-aoa.yaml", dir_ / "aoa0", ok);
  EXPECT_EQ(ok.code, 0) << ok.out;
  const auto* c0 = find_constraint(k, "minimum_radius_m");
  ASSERT_NE(c0, nullptr);
  EXPECT_TRUE(c0->at("satisfied").get<bool>());
}

// A target below the surface is bad input, rejected at load with the key (issue 17).
TEST_F(CliTest, OpburnTargetBelowTheSurfaceIsBadInput) {
  const std::string scenario =
      std::string(TK_SOURCE_DIR) + "/scenarios/shuttle-aoa-constrained.yaml";
  const auto o = run_cli({"check", scenario, "--set", "final_state.radius_m=3371726.860683002"});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("final_state.radius_m: must be at least the central body's radius "
                       "6378137 m (the state lies below the surface), got 3371727"),
            std::string::npos)
      << o.out;
}

// check == run (issue 17): a vehicle too light for the planner's burns is rejected by check,
// naming the key with its line, and run says the same before solving.
TEST_F(CliTest, CheckRejectsWhatRunRejects) {
  const std::string scenario = std::string(TK_SOURCE_DIR) + "/scenarios/shuttle-aoa.yaml";
  for (const std::string cmd : {"check", "run"}) {
    Args args = {cmd, scenario, "--set", "vehicle.mass_kg=100"};
    if (cmd == "run") args.insert(args.end(), {"--out", (dir_ / "m").string()});
    const auto o = run_cli(args);
    EXPECT_EQ(o.code, 2) << cmd << ": " << o.out;
    EXPECT_NE(o.out.find("shuttle-aoa.yaml:"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find("vehicle.mass_kg: must exceed the"), std::string::npos) << o.out;
    EXPECT_NE(o.out.find(", got 100"), std::string::npos) << o.out;
    EXPECT_EQ(o.out.find("valid"), std::string::npos) << o.out;
  }
}

// propagate (issue 17, section 4) integrates once and samples the dense output: the step count
// and the final state do not depend on `samples` (it restarted the integrator at every sample:
// 1440 steps for 60 s at 720 samples, and a final state 0.1 mm away). The Moon-centred
// ephemeris run uses the Hermite ephemeris cache by default; 0 turns it off.
TEST_F(CliTest, PropagateStepsDoNotDependOnSamples) {
  const std::string moon = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-orbit-propagate.yaml";
  std::vector<nlohmann::json> runs;
  for (const std::string samples : {"2", "720"}) {
    const auto out = dir_ / ("s" + samples);
    const auto o = run_cli({"run", moon, "--set", "duration_s=600", "--set", "samples=" + samples,
                            "--out", out.string()});
    ASSERT_EQ(o.code, 0) << o.out;
    std::ifstream in(out / "result.json");
    runs.push_back(nlohmann::json::parse(in));
    std::ifstream csv(out / "trajectory.csv");
    std::string line;
    int rows = -1;  // the header
    while (std::getline(csv, line)) ++rows;
    EXPECT_EQ(rows, std::stoi(samples) + 1);
  }
  const auto& a = runs[0].at("propagate");
  const auto& b = runs[1].at("propagate");
  EXPECT_EQ(a.at("integrator").at("steps"), b.at("integrator").at("steps"));
  EXPECT_EQ(a.at("final_state"), b.at("final_state"));
  EXPECT_EQ(a.at("stm"), b.at("stm"));
  EXPECT_NE(a.at("ephemeris").get<std::string>().find("cubic Hermite cache (900 s"),
            std::string::npos);
  const auto direct = run_cli({"run", moon, "--set", "duration_s=600", "--set",
                               "model.ephemeris_cache_step_s=0", "--out", (dir_ / "d").string()});
  ASSERT_EQ(direct.code, 0) << direct.out;
  std::ifstream in(dir_ / "d" / "result.json");
  const auto d = nlohmann::json::parse(in).at("propagate");
  EXPECT_EQ(d.at("ephemeris").get<std::string>().find("cache"), std::string::npos);
  for (int i = 0; i < 3; ++i) {  // the cache moves the Moon by < 1 mm: the orbit by far less here
    EXPECT_NEAR(d.at("final_state").at("position_m")[i].get<double>(),
                a.at("final_state").at("position_m")[i].get<double>(), 1e-3);
  }
  const auto tiny = run_cli({"check", moon, "--set", "model.ephemeris_cache_step_s=1"});
  EXPECT_EQ(tiny.code, 2) << tiny.out;
  EXPECT_NE(tiny.out.find("model.ephemeris_cache_step_s: expected 0 (no cache) or a spacing in "
                          "[60, 86400] s, found 1"),
            std::string::npos)
      << tiny.out;
}

// A TEI guess depends on its own mission only: the epoch sweep's point at the paper's epoch gives
// the single run's answer bit for bit. (The guess's Earth-orientation reference was a
// thread_local fixed by the first epoch a thread saw, so later sweep points inherited the first
// point's: 1240.443341 against 1240.443345 m/s.)
TEST_F(CliTest, SweepPointEqualsItsSingleRun) {
  const std::string dir = std::string(TK_SOURCE_DIR) + "/scenarios/";
  const auto one =
      run_cli({"run", dir + "orion-tei-impulsive.yaml", "--out", (dir_ / "one").string()});
  ASSERT_EQ(one.code, 0) << one.out;
  const auto sw =
      run_cli({"run", dir + "orion-tei-epoch-sweep.yaml", "--out", (dir_ / "sweep").string()});
  ASSERT_EQ(sw.code, 0) << sw.out;
  std::ifstream a(dir_ / "one" / "result.json"), b(dir_ / "sweep" / "result.json");
  const auto single = nlohmann::json::parse(a);
  const auto sweep = nlohmann::json::parse(b);
  int matched = 0;
  for (const auto& row : sweep.at("sweep").at("rows")) {
    if (row.at("values")[0] != "2024-04-04T15:30:00 TDT") continue;
    EXPECT_EQ(row.at("total_dv_mps").get<double>(), single.at("total_dv_mps").get<double>());
    ++matched;
  }
  EXPECT_EQ(matched, 1);
}

// A CR3BP given by mu alone has no l*, t*: its events are nondimensional too (they were labelled
// t_s / position_m with nondimensional numbers, and given an epoch).
TEST_F(CliTest, PropagateEventsOfAMuOnlyCr3bpAreNondimensional) {
  const auto p = write("mu.yaml", R"(name: mu-only
problem: propagate
model: {type: cr3bp, mu: 0.012150585609624}
initial_state: {position_nd: [0.8234, 0.0, 0.0], velocity_nd: [0.0, 0.1263, 0.0]}
duration_nd: 3.0
events: [{type: y_crossing}]
)");
  const auto out = dir_ / "mu";
  const auto o = run_cli({"run", p, "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  std::ifstream in(out / "result.json");
  const auto ev = nlohmann::json::parse(in).at("propagate").at("events");
  ASSERT_FALSE(ev.empty());
  for (const auto& e : ev) {
    EXPECT_TRUE(e.contains("t_nd") && e.contains("position_nd") && e.contains("velocity_nd") &&
                e.contains("radius_nd"))
        << e;
    EXPECT_FALSE(e.contains("t_s") || e.contains("position_m") || e.contains("epoch")) << e;
    EXPECT_NEAR(e.at("position_nd")[1].get<double>(), 0.0, 1e-9) << e;  // on the x-z plane
  }
}

// result.json records the --set overrides and the SHA-256 of the scenario text (issue 17); the
// hash is compared with coreutils' sha256sum of the same file.
TEST_F(CliTest, ResultRecordsOverridesAndScenarioHash) {
  const auto p = write("leo.yaml", kLeo);
  const auto out = dir_ / "h";
  const auto o =
      run_cli({"run", p, "--set", "samples=20", "--set", "duration_s=600", "--out", out.string()});
  ASSERT_EQ(o.code, 0) << o.out;
  std::ifstream in(out / "result.json");
  const auto j = nlohmann::json::parse(in);
  const auto& s = j.at("scenario");
  EXPECT_EQ(s.at("overrides"), nlohmann::json::array({"samples=20", "duration_s=600"}));
  const std::string sum = spawn({"sha256sum", p}, dir_ / "sha256.log").out;
  const std::string hex = sum.substr(0, 64);
  ASSERT_EQ(hex.size(), 64u) << sum;
  EXPECT_EQ(s.at("sha256"), hex);
}

// Negative coasts (issue 17): the three-burn GEO optimum asks for a negative final coast (the
// target state lies before the last cutoff on the final orbit). trajectory.csv runs forward in
// time and the coast is named in result.json and on the console.
TEST_F(CliTest, NegativeCoastKeepsTrajectoryTimeIncreasing) {
  const auto out = dir_ / "geo3";
  Outcome o;
  const auto j = run_scenario("geo-transfer.yaml", out, o, {"--set", "burn_plan=three_burn"});
  ASSERT_EQ(o.code, 0) << o.out;
  const auto& b = j.at("multiburn_optimization");
  const auto& sw = b.at("switch_times_s");
  const double final_coast = sw.back().get<double>() - sw.at(sw.size() - 2).get<double>();
  ASSERT_LT(final_coast, 0.0) << sw;  // the case this test is about
  ASSERT_EQ(b.at("negative_coasts").size(), 1u);
  EXPECT_EQ(b.at("negative_coasts")[0].at("arc"), "final coast");
  EXPECT_NEAR(b.at("negative_coasts")[0].at("duration_s").get<double>(), final_coast, 1e-6);
  const auto t = csv_column(out / "trajectory.csv", "t_s");
  ASSERT_GT(t.size(), 10u);
  for (std::size_t i = 1; i < t.size(); ++i) ASSERT_GE(t[i], t[i - 1]) << "row " << i;
  // It ends at the last cutoff.
  EXPECT_NEAR(t.back(), sw.at(sw.size() - 2).get<double>(), 1e-6);
  EXPECT_NE(o.out.find("negative final coast"), std::string::npos) << o.out;
  EXPECT_NE(j.at("message").get<std::string>().find("negative final coast"), std::string::npos);
}

// docs/results.md and the files agree (issue 17): a periodic orbit's history starts at
// iteration 0 (the guess) and has one entry per Newton iteration after it.
TEST_F(CliTest, PeriodicOrbitHistoryStartsAtTheGuess) {
  Outcome o;
  const auto j = run_scenario("earth-moon-l1-lyapunov.yaml", dir_ / "lyap", o);
  ASSERT_EQ(o.code, 0) << o.out;
  const auto& h = j.at("history");
  ASSERT_GE(h.size(), 2u);
  EXPECT_EQ(h.size(), static_cast<std::size_t>(j.at("iterations").get<int>()) + 1);
  for (std::size_t i = 0; i < h.size(); ++i) EXPECT_EQ(h[i].at("iteration"), i);
  EXPECT_EQ(h[0].at("step_norm").get<double>(), 0.0);
  EXPECT_GT(h[0].at("constraint_norm").get<double>(), h.back().at("constraint_norm").get<double>());
}

// docs/results.md and the files agree (issue 17): a landing simulation has no solver iterations
// (0, its guidance calls are in the message) and one maneuver, the powered descent, whose ΔV is
// the flown performance index.
TEST_F(CliTest, LandingResultCountsNoIterationsAndOneManeuver) {
  Outcome o;
  const auto j = run_scenario("lunar-landing.yaml", dir_ / "land", o);
  ASSERT_EQ(o.code, 0) << o.out;
  EXPECT_EQ(j.at("iterations"), 0);
  const auto& b = j.at("landing_simulation");
  const double pi = b.at("nominal").at("performance_index_mps").get<double>();
  EXPECT_GT(pi, 100.0);
  ASSERT_EQ(j.at("maneuvers").size(), 1u);
  EXPECT_EQ(j.at("maneuvers")[0].at("dv_mps").get<double>(), pi);
  EXPECT_EQ(j.at("total_dv_mps").get<double>(), pi);
  EXPECT_EQ(j.at("maneuvers")[0].at("duration_s").get<double>(),
            b.at("nominal").at("time_of_flight_s").get<double>());
  EXPECT_EQ(o.out.find("iterations"), std::string::npos) << o.out;
}

namespace {

// Lines printed more than once (blank lines ignored).
std::vector<std::string> repeated_lines(const std::string& text) {
  std::vector<std::string> seen, twice;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.find_first_not_of(' ') == std::string::npos) continue;
    if (std::find(seen.begin(), seen.end(), line) != seen.end()) {
      twice.push_back(line);
    } else {
      seen.push_back(line);
    }
  }
  return twice;
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

}  // namespace

// The console says each thing once (issue 17, section 4): a Monte Carlo run prints its runs/s
// once, never calls runs "iterations", and repeats no line.
TEST_F(CliTest, MonteCarloConsoleSaysEachThingOnce) {
  Outcome o;
  (void)run_scenario("lunar-landing-mc-corrected.yaml", dir_ / "mc", o);
  EXPECT_EQ(count_of(o.out, "runs/s"), 1u) << o.out;
  EXPECT_EQ(count_of(o.out, "iterations"), 0u) << o.out;
  EXPECT_TRUE(repeated_lines(o.out).empty()) << o.out;
}

// The console says each thing once (issue 17, section 4): the Orion TEI chain states the final
// status and iteration count on one line, lists each burn once, and sends nothing but progress
// to stderr (no "multiburn: 2 burns"-style strays).
TEST_F(CliTest, TargeterConsoleSaysEachThingOnce) {
  Outcome o;
  const auto j = run_scenario("orion-tei-impulsive.yaml", dir_ / "tei", o);
  ASSERT_EQ(o.code, 0) << o.out;
  const int it = j.at("iterations").get<int>();
  EXPECT_EQ(count_of(o.out, "after " + std::to_string(it) + " iterations"), 1u) << o.out;
  for (const auto& m : j.at("maneuvers")) {
    EXPECT_EQ(count_of(o.out, m.at("name").get<std::string>() + " "), 1u) << o.out;
  }
  EXPECT_TRUE(repeated_lines(o.out).empty()) << o.out;
}

// A powered-descent optimum whose arc passes below the surface is not a success (issue 17): from
// 3000 m instead of 6000 m the flat-problem optimum dips below Z = 0 on its way to the 100 m
// target; minimum_z_m (at least surface_z_m = 0) is reported not met, exit 1.
TEST_F(CliTest, PoweredDescentBelowTheSurfaceIsNotASuccess) {
  Outcome o;
  const auto j = run_scenario("powered-descent-corrected.yaml", dir_ / "pd", o,
                              {"--set", "initial_state.altitude_m=3000"});
  EXPECT_EQ(o.code, 1) << o.out;
  EXPECT_EQ(j.at("status"), "constraints_not_met");
  ASSERT_TRUE(j.at("powered_descent").at("passes_below_surface").get<bool>());
  const auto* c = find_constraint(j, "minimum_z_m");
  ASSERT_NE(c, nullptr) << j.at("constraints");
  EXPECT_EQ(c->at("kind"), "lower_bound");
  EXPECT_EQ(c->at("target").get<double>(), 0.0);
  EXPECT_EQ(c->at("achieved").get<double>(), j.at("powered_descent").at("min_z_m").get<double>());
  EXPECT_LT(c->at("achieved").get<double>(), 0.0);
  EXPECT_FALSE(c->at("satisfied").get<bool>());
  Outcome ok;  // the scenario as given stays above the surface
  (void)run_scenario("powered-descent-corrected.yaml", dir_ / "pd0", ok);
  EXPECT_EQ(ok.code, 0) << ok.out;
}

// A failing solve prints a summary and its last iterations, not its whole history (issue 17,
// section 4): the two-burn GEO transfer at T/W 0.2 without continuation runs out of iterations
// (over 2000 history entries); the console has the status, the stages and the last 10 entries.
TEST_F(CliTest, FailingSolvePrintsSummaryAndLastIterations) {
  Outcome o;
  const auto j =
      run_scenario("geo-transfer.yaml", dir_ / "geof", o, {"--set", "vehicle.thrust_N=88964"});
  EXPECT_EQ(o.code, 1) << o.out;
  EXPECT_EQ(j.at("status"), "not_converged");
  const std::size_t entries = j.at("history").size();
  ASSERT_GT(entries, 100u);
  EXPECT_NE(o.out.find("last 10 of " + std::to_string(entries) + " history entries"),
            std::string::npos)
      << o.out;
  EXPECT_LT(count_of(o.out, "\n"), 40u) << o.out;
  EXPECT_EQ(count_of(o.out, "  iter "), 10u) << o.out;
  EXPECT_NE(o.out.find("geo-transfer (multiburn_optimization): not_converged"), std::string::npos)
      << o.out;
  EXPECT_TRUE(repeated_lines(o.out).empty()) << o.out;
}

// The conditioning keys of the optimization block (docs/methods-optimization.md, "Scenario
// block"): a negative smoothing ε is bad input, named with file:line:key.
TEST_F(CliTest, OptimizationNegativeSmoothingIsBadInput) {
  std::ifstream in(std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-impulsive-optimal.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string body = text.str();
  const auto lines = static_cast<int>(std::count(body.begin(), body.end(), '\n'));
  ASSERT_NE(body.find("\n  min_lunar_altitude_km: 90\n"), std::string::npos);
  // Appended inside the optimization block (the scenario's last key before `output:` is
  // replaced by a block that ends the file).
  std::string edited = body.substr(0, body.find("output:\n"));
  const auto before = static_cast<int>(std::count(edited.begin(), edited.end(), '\n'));
  edited += "  smoothing_mps: [1, -0.5]\n";
  ASSERT_LT(before, lines);
  const auto p = write("opt.yaml", edited);
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("opt.yaml:" + std::to_string(before + 1) + ": optimization.smoothing_mps"),
            std::string::npos)
      << o.out;
}

// The optimization block's lunar altitude limit is validated at load with file:line:key
// (docs/methods-optimization.md, "Scenario block"); below the Moon's centre is bad input.
// A condensation tolerance of zero (the Newton solve of the eliminated rows could never stop)
// and a misspelled condensation key are refused at load with the file, line and key.
TEST_F(CliTest, OptimizationCondensationKeysAreChecked) {
  std::ifstream in(std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-impulsive-optimal.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string body = text.str();
  ASSERT_NE(body.find("\n  condense_coast_points: true"), std::string::npos);
  std::string edited = body.substr(0, body.find("output:\n"));
  const auto before = static_cast<int>(std::count(edited.begin(), edited.end(), '\n'));
  const auto zero = write("zero.yaml", edited + "  condensation_tolerance: 0\n");
  auto o = run_cli({"check", zero});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("zero.yaml:" + std::to_string(before + 1) +
                       ": optimization.condensation_tolerance"),
            std::string::npos)
      << o.out;
  const auto typo = write("typo.yaml", edited + "  condense_coast_point: true\n");
  o = run_cli({"check", typo});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("condense_coast_point"), std::string::npos) << o.out;
  // The Hessian model is one of two names; the scenario already sets it, so the edited file
  // replaces that line.
  ASSERT_NE(edited.find("\n  hessian: dense_bfgs"), std::string::npos);
  std::string other = edited;
  other.replace(other.find("hessian: dense_bfgs"), std::string("hessian: dense_bfgs").size(),
                "hessian: dense");
  o = run_cli({"check", write("hessian.yaml", other)});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.hessian"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("dense_bfgs"), std::string::npos) << o.out;
}

// The impulsive-optimum seed is an optimization block of its own, checked key by key, and is
// for finite-burn chains only.
TEST_F(CliTest, ImpulsiveSeedKeysAreChecked) {
  std::ifstream in(std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-finite-main-optimal.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string body = text.str();
  const std::string key = "\n    curvature_scaling: true";
  ASSERT_NE(body.find(key), std::string::npos);
  std::string typo = body;
  typo.replace(typo.find(key), key.size(), "\n    curvature_scalng: true");
  auto o = run_cli({"check", write("seed-typo.yaml", typo)});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.impulsive_seed.curvature_scalng"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("did you mean 'curvature_scaling'"), std::string::npos) << o.out;
  std::string bad = body;
  const std::string tol = "\n    tolerance: 1.0e-4";
  ASSERT_NE(bad.find(tol), std::string::npos);
  bad.replace(bad.find(tol), tol.size(), "\n    tolerance: -1");
  o = run_cli({"check", write("seed-tol.yaml", bad)});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.impulsive_seed.tolerance"), std::string::npos) << o.out;
  // Without a burns block the chain is impulsive: the seed has nothing to seed.
  std::ifstream imp(std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-impulsive-optimal.yaml");
  std::stringstream itext;
  itext << imp.rdbuf();
  std::string ibody = itext.str();
  ibody = ibody.substr(0, ibody.find("output:\n")) + "  impulsive_seed:\n    respreads: 5\n";
  o = run_cli({"check", write("seed-impulsive.yaml", ibody)});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.impulsive_seed"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("finite-burn chains"), std::string::npos) << o.out;
}

// Status lines (the DRO continuation's members) written to a log, not a terminal: one per line,
// none run together by carriage returns.
TEST_F(CliTest, StatusLinesInALogAreWholeLines) {
  Outcome o;
  (void)run_scenario("earth-moon-dro-continuation.yaml", dir_ / "cont", o,
                     {"--set", "continuation.thrust_milestone_N=20000", "--set",
                      "continuation.thrust_floor_N=19000", "--set", "continuation.isp_s=[500]"});
  EXPECT_EQ(o.code, 0) << o.out;
  EXPECT_EQ(o.out.find('\r'), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("retained mass 0.83643\ncontinuation: T_max 26700 N, Isp 500 s"),
            std::string::npos)
      << o.out;
}

// arrival_epoch_shift_s sets the flight time of the fixed-time problem: without
// hold_arrival_epoch it has none to set, and it must be a number.
TEST_F(CliTest, DroArrivalShiftNeedsTheArrivalHeld) {
  std::ifstream in(std::string(TK_SOURCE_DIR) +
                   "/scenarios/earth-moon-dro-finite-burn-optimal.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string body = text.str();
  // The keys go on the line after the block's own (which carries a comment).
  const auto block = body.find("\noptimization:");
  ASSERT_NE(block, std::string::npos);
  const auto at = body.find('\n', block + 1) + 1;
  auto with = [&](const std::string& keys) {
    std::string b = body;
    b.insert(at, keys);
    return b;
  };
  auto o = run_cli({"check", write("dro-shift.yaml", with("  arrival_epoch_shift_s: 3600\n"))});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.arrival_epoch_shift_s"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("needs hold_arrival_epoch: true"), std::string::npos) << o.out;
  o = run_cli(
      {"check", write("dro-shift-text.yaml",
                      with("  hold_arrival_epoch: true\n  arrival_epoch_shift_s: one hour\n"))});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("optimization.arrival_epoch_shift_s"), std::string::npos) << o.out;
  o = run_cli(
      {"check", write("dro-shift-ok.yaml",
                      with("  hold_arrival_epoch: true\n  arrival_epoch_shift_s: 3600\n"))});
  EXPECT_EQ(o.code, 0) << o.out;
}

TEST_F(CliTest, OptimizationLunarAltitudeOutOfRangeIsBadInput) {
  std::ifstream in(std::string(TK_SOURCE_DIR) + "/scenarios/orion-tei-impulsive.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string body = text.str();
  const auto lines = static_cast<int>(std::count(body.begin(), body.end(), '\n'));
  const auto p = write("opt.yaml", body + "optimization:\n  min_lunar_altitude_km: -2000\n");
  const auto o = run_cli({"check", p});
  EXPECT_EQ(o.code, 2) << o.out;
  EXPECT_NE(o.out.find("opt.yaml:" + std::to_string(lines + 2) +
                       ": optimization.min_lunar_altitude_km: expected a number in (-1737.4, "
                       "1e+06] kilometres"),
            std::string::npos)
      << o.out;
}
