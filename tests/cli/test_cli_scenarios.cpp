// `targetkit check` accepts every scenario shipped in scenarios/ (a sweep included): the
// command is started with an argument vector, each file as one argument.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "spawn.hpp"
#include "temp_dir_test.hpp"

namespace fs = std::filesystem;

class CliScenarios : public TempDirTest {};

TEST_F(CliScenarios, CheckAcceptsEveryScenario) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(TK_SOURCE_DIR) / "scenarios")) {
    if (e.is_regular_file() && e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 30u);  // the shipped set; a moved directory must not pass silently
  for (const auto& f : files) {
    const Proc p = spawn({TK_CLI_PATH, "check", f.string()}, dir_ / "check.log");
    EXPECT_EQ(p.code, 0) << f << ":\n" << p.out;
    EXPECT_NE(p.out.find(f.string() + ": valid "), std::string::npos) << f << ":\n" << p.out;
    EXPECT_EQ(p.out.find("error"), std::string::npos) << f << ":\n" << p.out;
  }
}
