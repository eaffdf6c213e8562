// targetkit: command-line front end. Loads a scenario, runs its problem kind, writes
// result.json / trajectory.csv, renders plots. Exit codes: 0 solved, 1 not converged or
// infeasible, 2 bad input, 3 internal error.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spawn.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/result_writer.hpp"
#include "targetkit/io/scenario.hpp"

extern char** environ;

namespace {

using namespace targetkit;

constexpr int kExitSolved = 0;
constexpr int kExitNotSolved = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

struct Loaded {
  io::ScenarioDocument doc;
  std::string name;
  std::string kind;
  Epoch epoch;
  std::unique_ptr<io::ProblemRun> run;
};

Loaded load(const std::string& path, const std::vector<std::string>& overrides) {
  Loaded l{io::ScenarioDocument::load(path, overrides), {}, {}, {}, {}};
  const auto root = l.doc.root();
  l.name = root.string("name");
  root.accept({"description"});
  l.kind = root.string("problem");
  l.epoch = root.has("epoch") ? root.epoch("epoch") : Epoch::from_tdb_seconds(0.0);
  const auto& handler = io::find_problem_kind(l.kind, root);
  l.run = handler.load(root, l.epoch);
  root.finish();
  return l;
}

std::string plot_script() {
  if (const char* env = std::getenv("TARGETKIT_PLOT_SCRIPT")) return env;
  return std::string(TARGETKIT_SOURCE_DIR) + "/scripts/plot.py";
}

int cmd_run(const std::string& path, const std::string& out_dir,
            const std::vector<std::string>& overrides, bool quiet, bool verbose) {
  auto l = load(path, overrides);
  io::check_output_dir(out_dir);  // an unwritable --out is bad input, found before the solve
  // A reused --out keeps no other run's files (a Shuttle result beside last week's runs.csv).
  if (const auto removed = io::remove_previous_results(out_dir); !removed.empty() && !quiet) {
    fmt::print(stderr, "removed the previous run's files from {}: {}\n", out_dir,
               fmt::join(removed, ", "));
  }
  io::RunContext ctx;
  ctx.verbose = verbose;
  ctx.output_dir = out_dir;
  if (!quiet) ctx.progress = [](const std::string& line) { fmt::print(stderr, "{}\n", line); };
  const auto t0 = std::chrono::steady_clock::now();
  io::RunOutput out = l.run->solve(ctx);
  flag_unmet_constraints(out.result);  // a reported constraint not met is not a success
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  io::ResultMeta meta{l.name, path, l.kind, l.epoch, wall};
  auto doc = io::result_to_json(out.result, meta, out.block);
  auto warnings = io::write_result_files(out_dir, doc, out.result.trajectory);
  bool oem_written = false;
  if (out.ephemeris) {
    std::string why;
    oem_written = io::write_trajectory_oem(out_dir, *out.ephemeris, why);
    if (!oem_written) warnings.push_back("trajectory.oem not written: " + why);
  } else if (!out.no_ephemeris_reason.empty()) {
    warnings.push_back("trajectory.oem not written: " + out.no_ephemeris_reason);
  }
  for (const auto& w : doc["warnings"]) warnings.push_back(w.get<std::string>());
  if (!quiet) {
    fmt::print("{} ({}): {} after {} iterations in {:.3f} s\n", l.name, l.kind,
               to_string(out.result.status), out.result.iterations, wall);
    if (!out.result.message.empty()) fmt::print("  {}\n", out.result.message);
    for (const auto& s : out.summary) fmt::print("  {}\n", s);
    for (const auto& m : out.result.maneuvers) {
      fmt::print("  {:<10} start {}  duration {:9.3f} s  dv {:10.4f} m/s  propellant {:9.2f} kg\n",
                 m.name, format_epoch(m.start_epoch, TimeScale::TDB, 3), m.duration_s, m.dv_mps,
                 m.propellant_kg);
    }
    if (!out.result.maneuvers.empty()) {
      fmt::print("  total dv {:.4f} m/s\n", out.result.total_dv_mps());
    }
    for (const auto& c : out.result.constraints) {
      fmt::print("  {:<32} achieved {:>16.9g}  target {:>16.9g}  {}\n", c.name, c.achieved,
                 c.target, c.satisfied ? "ok" : "NOT MET");
    }
    fmt::print("  wrote {}/result.json, {}/trajectory.csv{}\n", out_dir, out_dir,
               oem_written ? fmt::format(" and {}/trajectory.oem", out_dir) : std::string());
    if (verbose) {
      for (const auto& h : out.result.history) {
        fmt::print("  iter {:3d}  |F| {:12.5e}  |dx| {:12.5e}  {}\n", h.iteration,
                   h.constraint_norm, h.step_norm, h.note);
      }
    }
  }
  for (const auto& w : warnings) fmt::print(stderr, "warning: {}\n", w);
  if (out.result.status != SolveStatus::Converged) {
    if (!quiet && !verbose) {
      for (const auto& h : out.result.history) {
        fmt::print(stderr, "  iter {:3d}  |F| {:12.5e}  |dx| {:12.5e}  {}\n", h.iteration,
                   h.constraint_norm, h.step_norm, h.note);
      }
    }
    return kExitNotSolved;
  }
  return kExitSolved;
}

int cmd_check(const std::string& path, const std::vector<std::string>& overrides) {
  auto l = load(path, overrides);
  fmt::print("{}: valid {} scenario '{}'\n", path, l.kind, l.name);
  return kExitSolved;
}

int cmd_plot(const std::string& dir) {
  if (!std::filesystem::exists(dir + "/result.json")) {
    throw InputError(
        fmt::format("plot: '{}/result.json' not found (run 'targetkit run' first)", dir));
  }
  // Debian's interpreter has python3-matplotlib; another python3 on PATH may not. The plotter
  // is started with an argument vector (no shell): the directory name is passed as it is.
  const std::string py =
      std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string script = plot_script();
  std::vector<char*> args = {const_cast<char*>(py.c_str()), const_cast<char*>(script.c_str()),
                             const_cast<char*>(dir.c_str()), nullptr};
  pid_t pid = 0;
  const int err = posix_spawnp(&pid, py.c_str(), nullptr, nullptr, args.data(), environ);
  if (err != 0) {
    throw Error(fmt::format("plot: cannot start '{}': {}", py, std::strerror(err)));
  }
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) {
    throw Error(fmt::format("plot: waiting for '{}' failed: {}", py, std::strerror(errno)));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error(fmt::format("plot: '{} {} {}' failed with status {}", py, script, dir,
                            WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  return kExitSolved;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"targetkit: spacecraft maneuver targeting, optimization and guidance"};
  app.set_version_flag("--version", std::string("targetkit ") + TARGETKIT_VERSION);
  app.require_subcommand(1);

  std::string scenario, out_dir = "results", plot_dir;
  std::vector<std::string> overrides;
  bool quiet = false, verbose = false;

  auto* run = app.add_subcommand("run", "load, validate and solve a scenario; write result files");
  run->add_option("scenario", scenario, "scenario YAML file")->required();
  run->add_option("--out", out_dir, "output directory (default: results)");
  run->add_option("--set", overrides, "override a scenario value: dotted.key=value")
      ->allow_extra_args(false);
  auto* q = run->add_flag("--quiet", quiet, "print nothing but errors");
  run->add_flag("--verbose", verbose, "print the iteration history")->excludes(q);

  auto* check = app.add_subcommand("check", "validate a scenario without solving it");
  check->add_option("scenario", scenario, "scenario YAML file")->required();
  check->add_option("--set", overrides, "override a scenario value: dotted.key=value")
      ->allow_extra_args(false);

  auto* plot = app.add_subcommand("plot", "render a result directory's figures to PNG");
  plot->add_option("dir", plot_dir, "directory holding result.json and trajectory.csv")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitBadInput;
  }

  try {
    if (*run) return cmd_run(scenario, out_dir, overrides, quiet, verbose);
    if (*check) return cmd_check(scenario, overrides);
    if (*plot) return cmd_plot(plot_dir);
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "internal error: {}\n", e.what());
    return kExitInternal;
  } catch (...) {
    fmt::print(stderr, "internal error: unknown exception\n");
    return kExitInternal;
  }
  return kExitInternal;
}
