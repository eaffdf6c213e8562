// The descent kinds' spec mapping: what the scenario says reaches the guidance.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "oem_checker.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/moon_orientation.hpp"
#include "targetkit/io/oem.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/sim/planet.hpp"

namespace {

using targetkit::io::load_scenario;
using targetkit::io::RunContext;
using targetkit::io::ScenarioDocument;

const std::string kLanding = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing.yaml";

targetkit::io::RunOutput solve(const std::string& path, const std::vector<std::string>& sets) {
  auto l = load_scenario(ScenarioDocument::load(path, sets));
  return l.run->solve(RunContext{});
}

int count_warm(const nlohmann::json& calls) {
  int n = 0;
  for (const auto& c : calls) n += c.at("warm_started").get<bool>() ? 1 : 0;
  return n;
}

}  // namespace

// guidance.warm_start: true makes the calls after the first start from the previous solution
// (the calls it answers need no margin iterations), false never does; the flights are the same.
TEST(DescentKinds, WarmStartReachesTheGuidance) {
  const auto cold = solve(kLanding, {"guidance.warm_start=false"});
  const auto warm = solve(kLanding, {"guidance.warm_start=true"});
  const auto& cc = cold.block.at("guidance_calls");
  const auto& wc = warm.block.at("guidance_calls");
  ASSERT_GT(cc.size(), 3u);
  ASSERT_EQ(cc.size(), wc.size());
  EXPECT_EQ(count_warm(cc), 0);
  // The first call has no previous solution; later ones are answered warm when the warm answer
  // is certified (the calls at 10 s and 20 s of this flight).
  EXPECT_FALSE(wc.front().at("warm_started").get<bool>());
  EXPECT_GE(count_warm(wc), 2);
  int cold_iterations = 0, warm_iterations = 0;
  for (const auto& c : cc) cold_iterations += c.at("dual_iterations").get<int>();
  for (const auto& c : wc) warm_iterations += c.at("dual_iterations").get<int>();
  EXPECT_LT(warm_iterations, cold_iterations);
  EXPECT_EQ(warm.block.at("config").at("guidance_warm_start"), true);
  EXPECT_EQ(cold.block.at("config").at("guidance_warm_start"), false);
  // Same landing (certified answers only).
  const auto& cn = cold.block.at("nominal");
  const auto& wn = warm.block.at("nominal");
  EXPECT_EQ(cn.at("status"), wn.at("status"));
  EXPECT_NEAR(cn.at("time_of_flight_s").get<double>(), wn.at("time_of_flight_s").get<double>(),
              1e-6);
  EXPECT_NEAR(cn.at("performance_index_mps").get<double>(),
              wn.at("performance_index_mps").get<double>(), 1e-5);
}

// The bounded law has no warm start: asking for one is bad input naming the key.
TEST(DescentKinds, WarmStartWithTheBoundedLawIsBadInput) {
  const std::string bounded =
      std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing-corrected-bounded.yaml";
  try {
    (void)load_scenario(ScenarioDocument::load(bounded, {"guidance.warm_start=true"}));
    FAIL() << "no error";
  } catch (const targetkit::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("guidance.warm_start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no warm start"), std::string::npos) << e.what();
  }
}

// The moon block's defaults are the library's Moon (sim::rea_bishop_moon(), Rea & Bishop Table
// 4): a scenario without the keys flies the scenario that gives Table 4's values.
TEST(DescentKinds, MoonDefaultsAreTheLibrarysMoon) {
  std::ifstream in(kLanding);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string full = ss.str();
  const std::string block =
      "moon:                      # Table 4\n"
      "  radius_km: 1737.4\n"
      "  gm_km3ps2: 4902.8\n"
      "  rotation_period_h: 655.728\n";
  ASSERT_NE(full.find(block), std::string::npos);
  auto solve_text = [](const std::string& text) {
    auto l = load_scenario(ScenarioDocument::parse(text, "landing.yaml"));
    return l.run->solve(RunContext{});
  };
  const auto given = solve_text(full);
  for (const std::string& moon : {std::string(), std::string("moon: {radius_km: 1737.4}\n")}) {
    std::string text = full;
    text.replace(text.find(block), block.size(), moon);
    const auto dflt = solve_text(text);
    const auto& m = dflt.block.at("config").at("moon");
    const targetkit::sim::Planet lib = targetkit::sim::rea_bishop_moon();
    EXPECT_EQ(m.at("radius_m").get<double>(), lib.radius) << moon;
    EXPECT_EQ(m.at("gm_m3ps2").get<double>(), lib.gm) << moon;
    EXPECT_EQ(m.at("rotation_rate_radps").get<double>(), lib.rotation_rate) << moon;
    EXPECT_EQ(dflt.block.at("nominal"), given.block.at("nominal")) << moon;
  }
}

namespace {

/// Column `name` of the kind's trajectory table.
std::size_t column(const targetkit::TrajectoryTable& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  EXPECT_NE(it, t.columns.end()) << name;
  return static_cast<std::size_t>(it - t.columns.begin());
}

}  // namespace

// With an epoch the landing kinds write trajectory.oem: Moon-centred ICRF states that pass the
// OEM keyword checker, whose first state is the Table 1 start (R + 6000 m from the Moon's
// centre), and which, rotated back by the IAU Moon orientation at the epoch and the simulation's
// own rotation, give the flight's planet-fixed latitude, longitude, altitude and speed as
// trajectory.csv records them.
TEST(DescentKinds, LandingOemIsMoonCentredIcrfAndRotatesBackToTheFlight) {
  using namespace targetkit;
  const std::string epoch_text = "2026-12-17T12:00:00 TDB";
  const auto out = solve(kLanding, {"epoch=" + epoch_text});
  ASSERT_TRUE(out.ephemeris.has_value()) << out.no_ephemeris_reason;
  const std::string text = io::format_oem(*out.ephemeris, "2026-12-17T00:00:00");
  const auto problems = oem_check::check(text);
  EXPECT_TRUE(problems.empty()) << problems.front();
  const StateHistory h = io::parse_oem(text, "trajectory.oem");
  ASSERT_EQ(h.segments.size(), 1u);
  const StateSegment& seg = h.segments.front();
  EXPECT_EQ(seg.center_name, "MOON");
  EXPECT_EQ(seg.ref_frame, "ICRF");
  EXPECT_EQ(seg.time_scale, TimeScale::TDB);
  const Epoch e0 = parse_epoch(epoch_text);
  EXPECT_NEAR(seg.samples.front().epoch - e0, 0.0, 1e-6);
  // Table 1: altitude 6000 m above the Table 4 sphere of radius 1737.4 km
  EXPECT_NEAR(seg.samples.front().state.head<3>().norm(), 1737400.0 + 6000.0, 1e-6);

  const sim::Planet moon = sim::rea_bishop_moon();
  const Mat3 m = icrf_to_iau_moon_matrix(e0);
  const auto& traj = out.result.trajectory;
  ASSERT_EQ(traj.rows.size(), seg.samples.size());
  const std::size_t ct = column(traj, "t_s"), clat = column(traj, "latitude_deg"),
                    clon = column(traj, "longitude_deg"), calt = column(traj, "altitude_m"),
                    cv = column(traj, "speed_mps");
  for (std::size_t i : {std::size_t{0}, traj.rows.size() / 2, traj.rows.size() - 1}) {
    const auto& row = traj.rows[i];
    const StateSample& s = seg.samples[i];
    EXPECT_NEAR(s.epoch - e0, row[ct], 1e-6);
    Vec6 inertial;
    inertial << m * s.state.head<3>(), m * s.state.tail<3>();
    const Vec6 fixed = sim::inertial_to_fixed(inertial, moon, row[ct]);
    const Vec3 r = sim::spherical_to_fixed(row[clat] * constants::kDegToRad,
                                           row[clon] * constants::kDegToRad, row[calt], moon);
    EXPECT_NEAR((fixed.head<3>() - r).norm(), 0.0, 1e-5) << "row " << i;
    EXPECT_NEAR(fixed.tail<3>().norm(), row[cv], 1e-8) << "row " << i;
  }
  // The maneuver starts at the epoch.
  ASSERT_EQ(out.result.maneuvers.size(), 1u);
  EXPECT_EQ(out.result.maneuvers.front().start_epoch, e0);
}

// Without an epoch there is no OEM, and the reason says what to add.
TEST(DescentKinds, LandingWithoutEpochHasNoOemAndSaysWhy) {
  const auto out = solve(kLanding, {});
  EXPECT_FALSE(out.ephemeris.has_value());
  EXPECT_NE(out.no_ephemeris_reason.find("has no epoch"), std::string::npos)
      << out.no_ephemeris_reason;
  EXPECT_NE(out.no_ephemeris_reason.find("--set epoch="), std::string::npos);
}

// The Monte Carlo kind writes its nominal run: the same flight as landing_simulation's.
TEST(DescentKinds, MonteCarloOemIsTheNominalRun) {
  const std::string mc = std::string(TK_SOURCE_DIR) + "/scenarios/lunar-landing-mc.yaml";
  const auto out = solve(mc, {"epoch=2026-12-17T12:00:00 TDB", "monte_carlo.runs=2",
                              "monte_carlo.threads=1", "monte_carlo.plot_runs=0"});
  ASSERT_TRUE(out.ephemeris.has_value()) << out.no_ephemeris_reason;
  const auto problems =
      oem_check::check(targetkit::io::format_oem(*out.ephemeris, "2026-12-17T00:00:00"));
  EXPECT_TRUE(problems.empty()) << problems.front();
  const auto one =
      solve(kLanding, {"epoch=2026-12-17T12:00:00 TDB", "simulation.sample_interval_s=1.0"});
  ASSERT_TRUE(one.ephemeris.has_value());
  const auto& a = out.ephemeris->segments.front().samples;
  const auto& b = one.ephemeris->segments.front().samples;
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.back().epoch, b.back().epoch);
  EXPECT_EQ(a.back().state, b.back().state);
}
