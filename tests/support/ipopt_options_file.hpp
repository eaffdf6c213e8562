#pragma once
// A working directory holding an Ipopt options file (ipopt.opt), for the tests that check the
// solvers never read one: Ipopt's default Initialize() reads ./ipopt.opt and lets it override
// every option the code sets.
#include <filesystem>
#include <fstream>
#include <string>

namespace targetkit::test_support {

class IpoptOptionsFileDirectory {
 public:
  /// Makes a fresh directory under the system's temporary one, writes `options` to its
  /// ipopt.opt and makes it the working directory.
  IpoptOptionsFileDirectory(const std::string& name, const std::string& options)
      : previous_(std::filesystem::current_path()),
        dir_(std::filesystem::temp_directory_path() / name) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    std::ofstream(dir_ / "ipopt.opt") << options;
    std::filesystem::current_path(dir_);
  }
  /// Back to the previous working directory; the directory is removed.
  ~IpoptOptionsFileDirectory() {
    std::error_code ec;
    std::filesystem::current_path(previous_, ec);
    std::filesystem::remove_all(dir_, ec);
  }
  IpoptOptionsFileDirectory(const IpoptOptionsFileDirectory&) = delete;
  IpoptOptionsFileDirectory& operator=(const IpoptOptionsFileDirectory&) = delete;
  IpoptOptionsFileDirectory(IpoptOptionsFileDirectory&&) = delete;
  IpoptOptionsFileDirectory& operator=(IpoptOptionsFileDirectory&&) = delete;

 private:
  std::filesystem::path previous_;
  std::filesystem::path dir_;
};

}  // namespace targetkit::test_support
