// The descent kinds' spec mapping: what the scenario says reaches the guidance.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "targetkit/core/error.hpp"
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
