// Scenario loader: bad-input suite (issue 2, section 5). Each case asserts the exact message.
// The expected texts are the loader's specified wording (docs/scenarios.md, "Errors").
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/io/result_writer.hpp"
#include "targetkit/io/scenario.hpp"

using targetkit::InputError;
using targetkit::io::Range;
using targetkit::io::ScenarioDocument;

namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

constexpr const char* kVehicle =
    "name: test\n"
    "vehicle:\n"
    "  thrust_N: 4448\n"
    "  isp_s: 309\n";

}  // namespace

TEST(ScenarioLoader, EmptyFile) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("", "empty.yaml"); }),
            "empty.yaml: the scenario file is empty");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("# only a comment\n", "c.yaml"); }),
            "c.yaml: the scenario file is empty");
}

TEST(ScenarioLoader, NotYaml) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: [unclosed\n", "bad.yaml"); }),
            "bad.yaml:2: not valid YAML: end of sequence flow not found");
}

TEST(ScenarioLoader, TopLevelNotMapping) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("- a\n- b\n", "seq.yaml"); }),
            "seq.yaml: expected a YAML mapping of keys at the top level (name, problem, ...), "
            "found a sequence");
}

TEST(ScenarioLoader, BinaryJunk) {
  const std::string junk(
      "\x7f"
      "ELF\x02\x01\x01\x00\x00\x00",
      10);
  EXPECT_EQ(error_of([&] { ScenarioDocument::parse(junk, "a.out"); }),
            "a.out: not a text file (binary content); expected a YAML scenario");
}

TEST(ScenarioLoader, MissingKey) {
  auto doc = ScenarioDocument::parse(kVehicle, "s.yaml");
  auto v = doc.root().child("vehicle");
  EXPECT_EQ(error_of([&] { (void)v.number("mass_kg", Range::positive()); }),
            "s.yaml:3: vehicle.mass_kg: missing required key 'mass_kg' in 'vehicle' "
            "(expected a number > 0 kilograms (the unit is fixed by the key suffix _kg))");
}

TEST(ScenarioLoader, MisspelledKeySuggestsNearest) {
  auto doc = ScenarioDocument::parse("name: t\nvehicle:\n  thrust_n: 4448\n", "s.yaml");
  auto v = doc.root().child("vehicle");
  // Asked for while absent: the near miss is named.
  EXPECT_EQ(error_of([&] { (void)v.number("thrust_N", Range::positive()); }),
            "s.yaml:3: vehicle.thrust_N: missing required key 'thrust_N' in 'vehicle' (expected "
            "a number > 0 newtons (the unit is fixed by the key suffix _N)) (found 'thrust_n': did "
            "you mean 'thrust_N'?)");
  // Never asked for: finish() reports it as unknown, with a suggestion.
  auto doc2 =
      ScenarioDocument::parse("name: t\nvehicle:\n  thrust_N: 1\n  isp_sec: 300\n", "s.yaml");
  auto root = doc2.root();
  (void)root.string("name");
  auto v2 = root.child("vehicle");
  (void)v2.number("thrust_N");
  (void)v2.number_or("isp_s", 300.0);
  EXPECT_EQ(error_of([&] { root.finish(); }),
            "s.yaml:4: vehicle.isp_sec: unknown key 'isp_sec': did you mean 'isp_s'?");
}

TEST(ScenarioLoader, UnknownKeyWithoutNeighbour) {
  auto doc = ScenarioDocument::parse("name: t\nzzzqqq: 1\n", "s.yaml");
  auto root = doc.root();
  (void)root.string("name");
  EXPECT_EQ(error_of([&] { root.finish(); }), "s.yaml:2: zzzqqq: unknown key 'zzzqqq'");
}

TEST(ScenarioLoader, WrongType) {
  auto doc = ScenarioDocument::parse("name: t\nvehicle:\n  thrust_N: [1, 2]\n", "s.yaml");
  auto v = doc.root().child("vehicle");
  EXPECT_EQ(error_of([&] { (void)v.number("thrust_N", Range::positive()); }),
            "s.yaml:3: vehicle.thrust_N: expected a number > 0 newtons (the unit is fixed by the "
            "key suffix _N), found a sequence of 2 items");
  EXPECT_EQ(error_of([&] { (void)doc.root().child("name"); }),
            "s.yaml:1: name: expected a mapping of keys, found 't'");
}

TEST(ScenarioLoader, WrongUnit) {
  auto doc = ScenarioDocument::parse("name: t\nvehicle:\n  thrust_N: 1000 lbf\n", "s.yaml");
  auto v = doc.root().child("vehicle");
  EXPECT_EQ(error_of([&] { (void)v.number("thrust_N", Range::positive()); }),
            "s.yaml:3: vehicle.thrust_N: expected a number > 0 newtons (the unit is fixed by the "
            "key suffix _N), found '1000 lbf' (write the bare number: units are given by the key "
            "suffix, not in the value)");
}

TEST(ScenarioLoader, OutOfRange) {
  auto doc = ScenarioDocument::parse("name: t\nsite:\n  latitude_deg: 95\n", "s.yaml");
  auto s = doc.root().child("site");
  EXPECT_EQ(error_of([&] { (void)s.number("latitude_deg", Range::closed(-90, 90)); }),
            "s.yaml:3: site.latitude_deg: expected a number in [-90, 90] degrees (the unit is "
            "fixed by the key suffix _deg), found 95");
}

TEST(ScenarioLoader, NaNAndInfinity) {
  auto doc = ScenarioDocument::parse("name: t\nv:\n  mass_kg: .nan\n  isp_s: .inf\n", "s.yaml");
  auto v = doc.root().child("v");
  EXPECT_EQ(error_of([&] { (void)v.number("mass_kg", Range::positive()); }),
            "s.yaml:3: v.mass_kg: expected a number > 0 kilograms (the unit is fixed by the key "
            "suffix _kg), found '.nan' (NaN is not allowed)");
  EXPECT_EQ(error_of([&] { (void)v.number("isp_s", Range::positive()); }),
            "s.yaml:4: v.isp_s: expected a number > 0 seconds (the unit is fixed by the key "
            "suffix _s), found '.inf' (infinity is not allowed)");
}

TEST(ScenarioLoader, HugeNumber) {
  auto doc = ScenarioDocument::parse("name: t\nv:\n  mass_kg: 1e999\n  thrust_N: 1e30\n", "s.yaml");
  auto v = doc.root().child("v");
  EXPECT_EQ(error_of([&] { (void)v.number("mass_kg", Range::positive()); }),
            "s.yaml:3: v.mass_kg: expected a number > 0 kilograms (the unit is fixed by the key "
            "suffix _kg), found '1e999' (the number is too large to represent)");
  EXPECT_EQ(error_of([&] {
              (void)v.number("thrust_N", Range{0.0, 1e9, true, false});
            }),
            "s.yaml:4: v.thrust_N: expected a number in (0, 1e+09] newtons (the unit is fixed by "
            "the key suffix _N), found 1e+30");
}

TEST(ScenarioLoader, EpochWithoutScale) {
  auto doc = ScenarioDocument::parse("name: t\nepoch: 2024-04-04T15:30:00\n", "s.yaml");
  const std::string msg = error_of([&] { (void)doc.root().epoch("epoch"); });
  EXPECT_EQ(msg.rfind("s.yaml:2: epoch: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("missing time scale"), std::string::npos) << msg;
}

TEST(ScenarioLoader, GoodValuesAreRead) {
  auto doc = ScenarioDocument::parse(kVehicle, "s.yaml");
  auto root = doc.root();
  EXPECT_EQ(root.string("name"), "test");
  auto v = root.child("vehicle");
  EXPECT_DOUBLE_EQ(v.number("thrust_N", Range::positive()), 4448.0);
  EXPECT_DOUBLE_EQ(v.number("isp_s", Range::positive()), 309.0);
  EXPECT_NO_THROW(root.finish());
}

TEST(ScenarioOverrides, SetReplacesAValue) {
  auto doc = ScenarioDocument::parse(kVehicle, "s.yaml", {"vehicle.thrust_N=33361.6621"});
  EXPECT_DOUBLE_EQ(doc.root().child("vehicle").number("thrust_N"), 33361.6621);
}

TEST(ScenarioOverrides, MissingKeyIsCreatedAndJudgedByTheLoader) {
  // A key the file lacks is created; the reads of the problem's loader decide whether it is
  // known (issue 17, section 2: --set model.j2=true on a file without it).
  auto doc = ScenarioDocument::parse(kVehicle, "s.yaml",
                                     {"vehicle.mass_kg=1200", "solver.max_iterations=7"});
  auto v = doc.root().child("vehicle");
  EXPECT_DOUBLE_EQ(v.number_or("mass_kg", 1.0), 1200.0);
  EXPECT_EQ(doc.root().child("solver").integer("max_iterations", 1, 100), 7);
  (void)v.number("thrust_N");
  (void)v.number("isp_s");
  (void)doc.root().string("name");
  EXPECT_NO_THROW(doc.root().finish());
  // A key no loader reads is unknown, named as the override, with the nearest read key.
  auto typo = ScenarioDocument::parse(kVehicle, "s.yaml", {"vehicle.thrust_n=1"});
  auto tv = typo.root().child("vehicle");
  (void)tv.number("thrust_N");
  (void)tv.number("isp_s");
  (void)typo.root().string("name");
  EXPECT_EQ(error_of([&] { typo.root().finish(); }),
            "s.yaml: --set vehicle.thrust_n: unknown key 'thrust_n': did you mean 'thrust_N'?");
  // A mapping created by --set that the problem does not read names the override too.
  auto extra = ScenarioDocument::parse(kVehicle, "s.yaml", {"solvr.max_iterations=7"});
  (void)extra.root().string("name");
  (void)extra.root().child_opt("solver");
  (void)extra.root().child_opt("vehicle");
  EXPECT_EQ(error_of([&] { extra.root().finish(); }),
            "s.yaml: --set solvr: unknown key 'solvr': did you mean 'solver'?");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse(kVehicle, "s.yaml", {"thrust_N"}); }),
            "--set 'thrust_N': expected dotted.key=value");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse(kVehicle, "s.yaml", {"name.x=1"}); }),
            "s.yaml: --set name.x: 'name' is not a mapping, so it has no key 'x'");
}

TEST(ScenarioOverrides, BadOverriddenValueNamesTheOverride) {
  auto doc = ScenarioDocument::parse(kVehicle, "s.yaml", {"vehicle.thrust_N=-5"});
  EXPECT_EQ(
      error_of([&] { (void)doc.root().child("vehicle").number("thrust_N", Range::positive()); }),
      "s.yaml: --set vehicle.thrust_N: expected a number > 0 newtons (the unit is fixed by "
      "the key suffix _N), found -5");
}

TEST(ScenarioOverrides, ListItems) {
  auto doc = ScenarioDocument::parse("name: t\nburns:\n  - dt_s: 1\n  - dt_s: 2\n", "s.yaml",
                                     {"burns[1].dt_s=7"});
  auto b = doc.root().children("burns");
  ASSERT_EQ(b.size(), 2u);
  EXPECT_DOUBLE_EQ(b[1].number("dt_s"), 7.0);
  EXPECT_EQ(error_of([] {
              ScenarioDocument::parse("name: t\nburns:\n  - dt_s: 1\n", "s.yaml",
                                      {"burns[3].dt_s=7"});
            }),
            "s.yaml: --set burns[3].dt_s: 'burns[3]' does not exist in the scenario");
  // Not valid YAML as a list item is bad input like on a plain key (it was an internal error).
  EXPECT_EQ(error_of([] {
              ScenarioDocument::parse("name: t\nburns:\n  - dt_s: 1\n", "s.yaml", {"burns[0]={"});
            }),
            "--set burns[0]: value '{' is not valid YAML: end of map flow not found");
}

// Issue 17, section 2: the YAML a scenario does not use is rejected, naming file, line and key.
TEST(ScenarioLoader, DuplicateKeyNamesBothLines) {
  EXPECT_EQ(error_of([] {
              ScenarioDocument::parse("name: t\nduration_s: 86400\nsamples: 3\nduration_s: 60\n",
                                      "s.yaml");
            }),
            "s.yaml:4: duration_s: duplicate key 'duration_s' (first at line 2, again at line 4); "
            "a key may appear once in a mapping");
  EXPECT_EQ(
      error_of([] { ScenarioDocument::parse("name: t\nv:\n  - a: 1\n    a: 2\n", "s.yaml"); }),
      "s.yaml:4: v[0].a: duplicate key 'a' (first at line 3, again at line 4); a key may "
      "appear once in a mapping");
}

TEST(ScenarioLoader, ComplexKeyIsAnError) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\n? [a, b]\n: 1\n", "s.yaml"); }),
            "s.yaml:2: (top level): a key must be a plain name, found a sequence of 2 items as a "
            "key");
}

TEST(ScenarioLoader, InvalidUtf8IsAnError) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\xff\n", "s.yaml"); }),
            "s.yaml:1: invalid UTF-8 (byte 0xff); a scenario file is UTF-8 text");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\n# caf\xc3\n", "s.yaml"); }),
            "s.yaml:2: invalid UTF-8 (byte 0xc3); a scenario file is UTF-8 text");
  // Overlong encoding of '/' and a surrogate are not UTF-8 either; real UTF-8 is fine.
  EXPECT_NE(error_of([] { ScenarioDocument::parse("name: \xc0\xaf\n", "s.yaml"); }), "<no error>");
  EXPECT_NE(error_of([] { ScenarioDocument::parse("name: \xed\xa0\x80\n", "s.yaml"); }),
            "<no error>");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: \xce\x94v caf\xc3\xa9\n", "s.yaml"); }),
            "<no error>");
}

TEST(ScenarioLoader, NullValueIsAnErrorNotTheDefault) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\nv:\n  mass_kg: ~\n", "s.yaml"); }),
            "s.yaml:3: v.mass_kg: no value given (null); give a value, or remove the key to take "
            "its default");
  // The empty --set value used to say "found 'thrust_N': did you mean 'thrust_N'?".
  EXPECT_EQ(error_of([] { ScenarioDocument::parse(kVehicle, "s.yaml", {"vehicle.thrust_N="}); }),
            "s.yaml: --set vehicle.thrust_N: no value given (null); give a value, or remove the "
            "key to take its default");
}

TEST(ScenarioLoader, SecondDocumentIsAnError) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\n---\nname: u\n", "s.yaml"); }),
            "s.yaml:3: a second YAML document (after '---'); a scenario file holds one document");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\n...\n", "s.yaml"); }), "<no error>");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\n---\n", "s.yaml"); }), "<no error>");
  // A fuzz finding: yaml-cpp's LoadAll never returned on a stray ',' starting a document.
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("# a\n,# b\nname: t\n", "s.yaml"); }),
            "s.yaml:2: not valid YAML: the parser cannot read past line 2 (a stray ',' or other "
            "flow indicator?)");
}

TEST(ScenarioLoader, TagsAreAnError) {
  EXPECT_EQ(error_of([] { ScenarioDocument::parse("name: t\nsamples: !!str 5\n", "s.yaml"); }),
            "s.yaml:2: samples: YAML tags are not supported (found 'tag:yaml.org,2002:str'); "
            "write the plain value, quoted if it is a string");
  EXPECT_EQ(error_of([] { ScenarioDocument::parse(kVehicle, "s.yaml", {"vehicle.isp_s=!x 3"}); }),
            "s.yaml: --set vehicle.isp_s: YAML tags are not supported (found '!x'); write the "
            "plain value, quoted if it is a string");
}

TEST(ScenarioLoader, AliasBombIsBounded) {
  std::string text = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 8; ++i) {
    text += fmt::format("a{}: &a{} [", i, i);
    for (int k = 0; k < 10; ++k) text += fmt::format("{}*a{}", k ? ", " : "", i - 1);
    text += "]\n";
  }
  EXPECT_EQ(error_of([&] { ScenarioDocument::parse(text, "s.yaml"); }),
            "s.yaml: more than 100000 YAML nodes (anchors and aliases expand to too large a "
            "tree); a scenario is a small file");
}

TEST(ScenarioLoader, IntegersAreWrittenAsIntegers) {
  auto doc = ScenarioDocument::parse("name: t\nmc:\n  runs: 100000001\n  seed: 1.5\n", "s.yaml");
  auto mc = doc.root().child("mc");
  EXPECT_EQ(error_of([&] { (void)mc.integer("runs", 1, 100000000); }),
            "s.yaml:3: mc.runs: expected an integer in [1, 100000000], found 100000001");
  EXPECT_EQ(error_of([&] { (void)mc.integer("seed", 0, 10); }),
            "s.yaml:4: mc.seed: expected an integer in [0, 10], found 1.5");
}

// Only regular files of at most kMaxScenarioBytes are read (a FIFO blocked, /dev/zero grew to
// 2 GB, a directory said "the scenario file is empty").
TEST(ScenarioLoader, OnlyBoundedRegularFilesAreRead) {
  EXPECT_EQ(error_of([] { ScenarioDocument::load("/dev/zero"); }),
            "/dev/zero: not a regular file (a FIFO, device or socket); expected a scenario file");
  const auto dir =
      std::filesystem::temp_directory_path() / ("targetkit_scenario_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  EXPECT_EQ(error_of([&] { ScenarioDocument::load(dir.string()); }),
            dir.string() + ": is a directory; expected a scenario file");
  const auto fifo = dir / "fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(
      error_of([&] { ScenarioDocument::load(fifo.string()); }),
      fifo.string() + ": not a regular file (a FIFO, device or socket); expected a scenario file");
  const auto big = dir / "big.yaml";
  {
    std::ofstream out(big);
    out << "name: t\n";
    out << "# " << std::string(targetkit::io::kMaxScenarioBytes, 'x') << "\n";
  }
  EXPECT_EQ(error_of([&] { ScenarioDocument::load(big.string()); }),
            big.string() + ": the scenario file is larger than 1048576 bytes");
  std::filesystem::remove_all(dir);
}

TEST(EditDistance, Basic) {
  EXPECT_EQ(targetkit::io::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(targetkit::io::edit_distance("thrust_N", "thrust_n"), 0u);  // case-insensitive
  EXPECT_EQ(targetkit::io::edit_distance("", "abc"), 3u);
}

// Issue 17, section 2: a name holding invalid UTF-8 left a 0-byte result.json. The writer
// renders everything before touching a file and writes each file through a temporary + rename.
TEST(ResultWriter, WritesWholeFilesOrNone) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("targetkit_writer_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  nlohmann::json doc = {{"scenario", {{"name", std::string("bad \xff name")}}}};
  targetkit::TrajectoryTable traj;
  traj.columns = {"t_s"};
  traj.rows = {{0.0}};
  const std::string msg = [&] {
    try {
      (void)targetkit::io::write_result_files(dir.string(), doc, traj);
    } catch (const targetkit::Error& e) {
      return std::string(e.what());
    }
    return std::string("<no error>");
  }();
  EXPECT_EQ(msg.rfind("cannot write '" + dir.string() + "/result.json': ", 0), 0u) << msg;
  EXPECT_FALSE(std::filesystem::exists(dir / "result.json"));
  EXPECT_FALSE(std::filesystem::exists(dir / "result.json.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv"));
  // A good document is written whole, and no temporary file stays behind.
  doc["scenario"]["name"] = "good";
  EXPECT_TRUE(targetkit::io::write_result_files(dir.string(), doc, traj).empty());
  std::ifstream in(dir / "result.json");
  EXPECT_EQ(nlohmann::json::parse(in)["scenario"]["name"], "good");
  EXPECT_FALSE(std::filesystem::exists(dir / "result.json.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir / "trajectory.csv.tmp"));
  std::filesystem::remove_all(dir);
}
