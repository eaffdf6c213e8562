// targetkit: command-line front end. Loads a scenario, runs its problem kind (or the sweep of a
// scenario with a `sweep:` block), writes result.json / trajectory.csv, renders plots. Exit
// codes: 0 solved, 1 not converged, infeasible, constraints not met or a numerical failure
// (NumericalError), 2 bad input, 3 internal error. Started by mpirun, the ranks split a campaign;
// rank 0 writes the files and prints, the others are silent.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/core/result.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/io/result_writer.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/io/sweep.hpp"
#include "targetkit/sim/process_group.hpp"
#ifdef TARGETKIT_HAVE_MPI
#include "targetkit/sim/mpi_process_group.hpp"
#endif

namespace {

using namespace targetkit;

constexpr int kExitSolved = 0;
constexpr int kExitNotSolved = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitInternal = 3;

using Loaded = io::LoadedScenario;

/// How this process takes part: alone, or as one rank of an MPI job.
struct Process {
  const sim::ProcessGroup* group = &sim::single_process();
  std::FILE* rank_err = stderr;  ///< the real stderr (a non-root rank's stdio goes to /dev/null)
  [[nodiscard]] bool root() const { return group->is_root(); }
  [[nodiscard]] bool alone() const { return group->size() == 1; }
};

/// `in_sweep`: the scenario's `sweep:` block is accepted unread (a sweep point).
Loaded load(const std::string& path, const std::vector<std::string>& overrides,
            bool in_sweep = false) {
  return io::load_scenario(io::ScenarioDocument::load(path, overrides), in_sweep);
}

/// Runs `f` on every rank and agrees on the outcome before any rank goes on to a collective
/// call: bad input found by one rank stops them all. Returns 0 or the worst exit code; rank 0
/// prints its error, another rank prints only an error that rank 0 did not have. Alone, `f`
/// runs as it is (its exceptions go to main).
template <typename F>
int agree(const Process& p, F&& f) {
  if (p.alone()) {
    f();
    return kExitSolved;
  }
  int code = kExitSolved;
  std::string message;
  try {
    f();
  } catch (const InputError& e) {
    code = kExitBadInput;
    message = fmt::format("error: {}", e.what());
  } catch (const NumericalError& e) {
    code = kExitNotSolved;
    message = fmt::format("error: {}", e.what());
  } catch (const std::exception& e) {
    code = kExitInternal;
    message = fmt::format("internal error: {}", e.what());
  }
  const int worst = p.group->max(code);
  const bool root_failed = p.group->max(p.root() && code != kExitSolved ? 1 : 0) != 0;
  if (code != kExitSolved && p.root()) fmt::print(stderr, "{}\n", message);
  if (code != kExitSolved && !p.root() && !root_failed) {
    fmt::print(p.rank_err, "rank {}: {}\n", p.group->rank(), message);
  }
  return worst;
}

/// The plot script: $TARGETKIT_PLOT_SCRIPT when set, else found from the executable's own
/// location, so that the program works wherever it and its scripts are: an installed tree
/// (<prefix>/bin/targetkit, <prefix>/share/targetkit/scripts/plot.py) or the build directory of
/// a checkout (<checkout>/build/targetkit, <checkout>/scripts/plot.py).
/// @throws Error naming the places looked in.
std::string plot_script() {
  if (const char* env = std::getenv("TARGETKIT_PLOT_SCRIPT"); env && *env) return env;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec)
    throw Error(fmt::format("plot: cannot locate the targetkit executable: {}", ec.message()));
  const fs::path bin = exe.parent_path();
  const std::array<fs::path, 2> candidates = {bin / "../share/targetkit/scripts/plot.py",
                                              bin / "../scripts/plot.py"};
  for (const auto& c : candidates) {
    if (fs::is_regular_file(c, ec)) return fs::weakly_canonical(c).string();
  }
  throw Error(fmt::format(
      "plot: cannot find plot.py: looked in '{}' and '{}' (next to the executable {}); install "
      "with 'cmake --install', or set TARGETKIT_PLOT_SCRIPT to the script's path",
      candidates[0].lexically_normal().string(), candidates[1].lexically_normal().string(),
      exe.string()));
}

constexpr std::size_t kFailedTail = 10;  // history entries printed after a failed solve

void print_history_entry(std::FILE* stream, const IterationRecord& h) {
  fmt::print(stream, "  iter {:4d}  |F| {:11.4e}  |dx| {:11.4e}  {}\n", h.iteration,
             h.constraint_norm, h.step_norm, h.note);
}

// The one rendering of a run's outcome: status line, the solver's message, the kind's summary,
// maneuvers, constraints, files. Each fact once.
void print_summary(const Loaded& l, const io::RunOutput& out, double wall,
                   const std::string& out_dir, bool oem_written) {
  const auto& r = out.result;
  fmt::print(
      "{} ({}): {}{} in {:.3f} s\n", l.name, l.kind, to_string(r.status),
      r.iterations > 0 ? fmt::format(" after {}", count_text(r.iterations, "iteration")) : "",
      wall);
  if (!r.message.empty()) fmt::print("  {}\n", r.message);
  for (const auto& s : out.summary) fmt::print("  {}\n", s);
  for (const auto& m : r.maneuvers) {
    fmt::print("  {:<10} start {}  duration {:9.3f} s  dv {:10.4f} m/s  propellant {:9.2f} kg{}\n",
               m.name, format_epoch(m.start_epoch, TimeScale::TDB, 3), m.duration_s, m.dv_mps,
               m.propellant_kg, m.engine.empty() ? "" : "  " + m.engine + " engine");
  }
  if (!r.maneuvers.empty()) fmt::print("  total dv {:.4f} m/s\n", r.total_dv_mps());
  for (const auto& c : r.constraints) {
    fmt::print("  {:<32} {:>16.9g}  {:<28} {}\n", c.name, c.achieved, describe_requirement(c),
               c.satisfied ? "ok" : "NOT MET");
  }
  fmt::print("  wrote {}/result.json, {}/trajectory.csv{}\n", out_dir, out_dir,
             oem_written ? fmt::format(" and {}/trajectory.oem", out_dir) : std::string());
}

int exit_code_of(const SolveResult& r) {
  return r.status == SolveStatus::Converged ? kExitSolved : kExitNotSolved;
}

/// The output directory made ready by rank 0: writable, and emptied of an earlier run's files.
void prepare_output_dir(const Process& p, const std::string& out_dir, bool quiet) {
  if (!p.root()) return;
  io::check_output_dir(out_dir);  // an unwritable --out is bad input, found before the solve
  // A reused --out keeps no other run's files (a Shuttle result beside last week's runs.csv).
  if (const auto removed = io::remove_previous_results(out_dir); !removed.empty() && !quiet) {
    fmt::print(stderr, "removed the previous run's files from {}: {}\n", out_dir,
               fmt::join(removed, ", "));
  }
}

int cmd_sweep(const Process& p, const std::string& path, const std::string& out_dir,
              const std::vector<std::string>& overrides, bool quiet);

int cmd_run(const Process& p, const std::string& path, const std::string& out_dir,
            const std::vector<std::string>& overrides, bool quiet, bool verbose) {
  std::optional<Loaded> loaded;
  bool sweep = false;
  if (const int rc = agree(p,
                           [&] {
                             sweep =
                                 io::ScenarioDocument::load(path, overrides).root().has("sweep");
                             if (sweep) return;
                             loaded.emplace(load(path, overrides));
                             prepare_output_dir(p, out_dir, quiet);
                           });
      rc != kExitSolved) {
    return rc;
  }
  if (sweep) return cmd_sweep(p, path, out_dir, overrides, quiet);
  Loaded& l = *loaded;
  if (p.root())
    for (const auto& w : l.warnings) fmt::print(stderr, "warning: {}\n", w);
  io::RunContext ctx;
  ctx.verbose = verbose;
  ctx.processes = p.group;
  if (p.root()) ctx.output_dir = out_dir;  // the other ranks write nothing
  // Progress lines, and one updating status line for long loops (rewritten in place; a
  // progress line or the end of the solve closes it).
  auto status_open = std::make_shared<bool>(false);
  if (!quiet && p.root()) {
    const bool tty = isatty(fileno(stderr)) != 0;
    ctx.progress = [status_open, tty](const std::string& line) {
      if (*status_open) std::fputs(tty ? "\r\x1b[K" : "\n", stderr);
      *status_open = false;
      fmt::print(stderr, "{}\n", line);
    };
    ctx.status = [status_open, tty](const std::string& line) {
      if (!tty) {
        // A log or a pipe keeps every status, one per line (a carriage return would run them
        // together into one line there).
        fmt::print(stderr, "{}\n", line);
        return;
      }
      std::fputs("\r\x1b[K", stderr);
      std::fputs(line.c_str(), stderr);
      std::fflush(stderr);
      *status_open = true;
    };
  }
  io::SolvedScenario result = io::solve_scenario(l, path, overrides, ctx);
  if (*status_open) fmt::print(stderr, "\n");
  const io::RunOutput& out = result.out;
  if (!p.root()) return exit_code_of(out.result);
  auto warnings = io::write_result_files(out_dir, result.doc, out.result.trajectory);
  bool oem_written = false;
  if (out.ephemeris) {
    std::string why;
    oem_written = io::write_trajectory_oem(out_dir, *out.ephemeris, why);
    if (!oem_written) warnings.push_back("trajectory.oem not written: " + why);
  } else if (!out.no_ephemeris_reason.empty()) {
    warnings.push_back("trajectory.oem not written: " + out.no_ephemeris_reason);
  }
  warnings.insert(warnings.end(), result.warnings.begin(), result.warnings.end());
  const double wall = result.wall_time_s;
  const bool solved = out.result.status == SolveStatus::Converged;
  if (!quiet) print_summary(l, out, wall, out_dir, oem_written);
  std::fflush(stdout);  // the summary before the history tail on stderr
  for (const auto& w : warnings) fmt::print(stderr, "warning: {}\n", w);
  // The iteration history: all of it with --verbose; after a failure the last entries only
  // (a failed OPBURN chain has thousands), the whole history being in result.json.
  const auto& hist = out.result.history;
  if (!quiet && (verbose || !solved) && !hist.empty()) {
    const std::size_t first = verbose ? 0 : hist.size() - std::min(hist.size(), kFailedTail);
    std::FILE* stream = verbose ? stdout : stderr;
    if (first > 0) {
      fmt::print(stream, "  last {} of {} history entries (all in {}/result.json):\n",
                 hist.size() - first, hist.size(), out_dir);
    }
    for (std::size_t i = first; i < hist.size(); ++i) print_history_entry(stream, hist[i]);
  }
  return solved ? kExitSolved : kExitNotSolved;
}

// ---------------------------------------------------------------------------------------
// sweeps

nlohmann::json trajectory_json(const TrajectoryTable& t) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& r : t.rows) {
    nlohmann::json row = nlohmann::json::array();
    for (double v : r) row.push_back(std::isfinite(v) ? nlohmann::json(v) : nlohmann::json());
    rows.push_back(std::move(row));
  }
  return {{"columns", t.columns}, {"rows", rows}};
}

TrajectoryTable trajectory_from_json(const nlohmann::json& j) {
  TrajectoryTable t;
  t.columns = j.at("columns").get<std::vector<std::string>>();
  for (const auto& row : j.at("rows")) {
    std::vector<double> r;
    r.reserve(row.size());
    for (const auto& v : row) {
      r.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    }
    t.rows.push_back(std::move(r));
  }
  return t;
}

/// Loads and solves one point as `targetkit run` would; a failure becomes the row's status.
/// `payload` receives {row, result, trajectory} for rank 0 to write.
io::SweepRow run_point(const std::string& path, const std::vector<std::string>& base_overrides,
                       const io::SweepSpec& spec, const io::SweepPoint& point,
                       nlohmann::json& payload) {
  io::SweepRow row;
  row.index = point.index;
  row.values = point.values;
  row.columns.assign(spec.columns.size(), "");
  row.total_dv_mps = std::numeric_limits<double>::quiet_NaN();  // empty unless solved
  std::vector<std::string> overrides = base_overrides;
  overrides.insert(overrides.end(), point.overrides.begin(), point.overrides.end());
  payload = nlohmann::json::object();
  try {
    Loaded l = load(path, overrides, true);
    io::RunContext ctx;  // no progress, no extra files, one process: the sweep splits points
    io::SolvedScenario solved = io::solve_scenario(l, path, overrides, ctx);
    const SolveResult& r = solved.out.result;
    row.status = std::string(to_string(r.status));
    row.exit_code = exit_code_of(r);
    row.iterations = r.iterations;
    row.total_dv_mps = r.total_dv_mps();
    row.wall_time_s = solved.wall_time_s;
    row.message = r.message;
    for (std::size_t c = 0; c < spec.columns.size(); ++c) {
      row.columns[c] = io::result_value(solved.doc, spec.columns[c]);
    }
    payload["result"] = std::move(solved.doc);
    payload["trajectory"] = trajectory_json(r.trajectory);
  } catch (const InputError& e) {
    row.status = "bad_input";
    row.exit_code = kExitBadInput;
    row.message = e.what();
  } catch (const NumericalError& e) {
    row.status = "numerical_failure";
    row.exit_code = kExitNotSolved;
    row.message = e.what();
  } catch (const std::exception& e) {
    row.status = "error";
    row.exit_code = kExitInternal;
    row.message = e.what();
  }
  payload["row"] = io::to_json(row);
  return row;
}

std::string describe_point(const io::SweepPoint& point) {
  return fmt::format("{}", fmt::join(point.overrides, " "));
}

int cmd_sweep(const Process& p, const std::string& path, const std::string& out_dir,
              const std::vector<std::string>& overrides, bool quiet) {
  io::SweepSpec spec;
  std::string name, kind;
  if (const int rc = agree(p,
                           [&] {
                             const auto doc = io::ScenarioDocument::load(path, overrides);
                             const auto root = doc.root();
                             name = root.string("name");
                             kind = root.string("problem");
                             spec = io::read_sweep(root.child("sweep"));
                             prepare_output_dir(p, out_dir, quiet);
                           });
      rc != kExitSolved) {
    return rc;
  }
  const std::size_t n = spec.points.size();
  const std::vector<std::size_t> mine = p.group->owned(n);
  const auto t0 = std::chrono::steady_clock::now();
  nlohmann::json local = nlohmann::json::array();
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const io::SweepPoint& point = spec.points[mine[k]];
    nlohmann::json payload;
    const io::SweepRow row = run_point(path, overrides, spec, point, payload);
    local.push_back(std::move(payload));
    if (p.root() && !quiet) {
      const double el =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string share = p.alone()
                                    ? fmt::format("{}/{} points", k + 1, n)
                                    : fmt::format("{}/{} points of rank 0 ({} points on {} ranks)",
                                                  k + 1, mine.size(), n, p.group->size());
      fmt::print(stderr, "sweep: {}, {:.1f} s elapsed; point {} [{}]: {} (exit {}) in {:.2f} s\n",
                 share, el, point.index, describe_point(point), row.status, row.exit_code,
                 row.wall_time_s);
    }
  }
  // Every rank's points, in point order.
  std::vector<nlohmann::json> payloads(n);
  if (p.alone()) {
    for (std::size_t k = 0; k < mine.size(); ++k) payloads[mine[k]] = std::move(local[k]);
  } else {
    for (const std::string& part : p.group->all_gather(local.dump())) {
      for (auto& pl : nlohmann::json::parse(part)) {
        const std::size_t i = pl.at("row").at("point").get<std::size_t>();
        payloads.at(i) = std::move(pl);
      }
    }
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<io::SweepRow> rows;
  rows.reserve(n);
  for (const auto& pl : payloads) rows.push_back(io::sweep_row_from_json(pl.at("row")));
  std::size_t solved = 0;
  for (const auto& r : rows) solved += r.exit_code == kExitSolved ? 1 : 0;
  const int code = solved == n ? kExitSolved : kExitNotSolved;
  if (!p.root()) return code;

  // Rank 0 writes: each point's result files, the table, the sweep's result.json.
  for (std::size_t i = 0; i < n; ++i) {
    if (!payloads[i].contains("result")) continue;
    const std::string dir = fmt::format("{}/points/{:03d}", out_dir, i);
    for (const auto& w : io::write_result_files(dir, payloads[i]["result"],
                                                trajectory_from_json(payloads[i]["trajectory"]))) {
      if (!quiet) fmt::print(stderr, "warning: point {}: {}\n", i, w);
    }
  }
  io::write_sweep_csv(out_dir + "/sweep.csv", spec, rows);
  SolveResult summary;
  summary.status = code == kExitSolved ? SolveStatus::Converged : SolveStatus::NotConverged;
  summary.iterations = static_cast<int>(n);
  summary.message = fmt::format("{} points: {} solved (exit 0), {} not", n, solved, n - solved);
  nlohmann::json block = {{"base_problem", kind}, {"axes", spec.axes}, {"columns", spec.columns},
                          {"points", n},          {"solved", solved},  {"ranks", p.group->size()},
                          {"table", "sweep.csv"}};
  nlohmann::json table = nlohmann::json::array();
  for (const auto& r : rows) table.push_back(io::to_json(r));
  block["rows"] = table;
  io::ResultMeta meta{name,
                      path,
                      "sweep",
                      Epoch::from_tdb_seconds(0.0),
                      wall,
                      overrides,
                      io::sha256_hex(io::ScenarioDocument::load(path, {}).text())};
  {
    const auto doc = io::result_to_json(summary, meta, block);
    std::ofstream f(out_dir + "/result.json");
    if (!f) throw Error(fmt::format("cannot write '{}/result.json'", out_dir));
    f << doc.dump(2) << "\n";
  }
  if (!quiet) {
    fmt::print("{} (sweep of {}): {} in {:.3f} s on {} rank{}\n", name, kind, summary.message, wall,
               p.group->size(), p.group->size() == 1 ? "" : "s");
    for (const auto& r : rows) {
      if (r.exit_code == kExitSolved) continue;
      fmt::print("  point {} [{}]: {} (exit {}): {}\n", r.index,
                 describe_point(spec.points[r.index]), r.status, r.exit_code, r.message);
    }
    fmt::print("  wrote {}/sweep.csv, {}/result.json and {}/points/NNN/\n", out_dir, out_dir,
               out_dir);
  }
  return code;
}

int cmd_check_sweep(const std::string& path, const std::vector<std::string>& overrides) {
  const auto doc = io::ScenarioDocument::load(path, overrides);
  const auto root = doc.root();
  const std::string name = root.string("name");
  const std::string kind = root.string("problem");
  const io::SweepSpec spec = io::read_sweep(root.child("sweep"));
  // A point that is bad input is recorded as such by `run` without stopping the sweep: named
  // here as a warning. When every point is bad the sweep itself is (a misspelled axis).
  std::vector<std::string> bad;
  for (const auto& point : spec.points) {
    std::vector<std::string> o = overrides;
    o.insert(o.end(), point.overrides.begin(), point.overrides.end());
    try {
      (void)load(path, o, true);
    } catch (const InputError& e) {
      bad.push_back(
          fmt::format("sweep point {} [{}]: {}", point.index, describe_point(point), e.what()));
    }
  }
  const bool all_bad = !bad.empty() && bad.size() == spec.points.size();
  for (const auto& b : bad) fmt::print(stderr, "{}: {}\n", all_bad ? "error" : "warning", b);
  if (all_bad) return kExitBadInput;
  fmt::print("{}: valid sweep of {} {} points over '{}'{}\n", path, spec.points.size(), kind, name,
             bad.empty()
                 ? std::string()
                 : fmt::format(" ({} of them bad input, to be recorded as bad_input)", bad.size()));
  return kExitSolved;
}
int cmd_check(const std::string& path, const std::vector<std::string>& overrides) {
  if (io::ScenarioDocument::load(path, overrides).root().has("sweep")) {
    return cmd_check_sweep(path, overrides);
  }
  auto l = load(path, overrides);
  for (const auto& w : l.warnings) fmt::print(stderr, "warning: {}\n", w);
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
  if (WIFEXITED(status) && WEXITSTATUS(status) == 2) {
    // The plotter found the result directory malformed and said why on stderr.
    throw InputError(fmt::format("plot: '{}' does not hold a readable Targetkit result", dir));
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw Error(fmt::format("plot: '{} {} {}' failed with status {}", py, script, dir,
                            WIFEXITED(status) ? WEXITSTATUS(status) : -1));
  }
  return kExitSolved;
}

}  // namespace

/// Under mpirun, the ranks of the job (rank 0 prints; the others' stdout and stderr go to
/// /dev/null, an error of their own to `rank_err`). Alone otherwise.
struct ProcessSetup {
#ifdef TARGETKIT_HAVE_MPI
  std::unique_ptr<sim::MpiProcessGroup> mpi;
#endif
  Process process;
  void start() {
    if (!sim::launched_by_mpi()) return;
#ifdef TARGETKIT_HAVE_MPI
    mpi = std::make_unique<sim::MpiProcessGroup>();
    process.group = mpi.get();
    if (!process.root()) {
      const int fd = dup(STDERR_FILENO);
      if (fd >= 0) {
        if (std::FILE* f = fdopen(fd, "w")) process.rank_err = f;
      }
      std::fflush(stdout);
      std::fflush(stderr);
      if (!std::freopen("/dev/null", "w", stdout) || !std::freopen("/dev/null", "w", stderr)) {
        throw Error("cannot silence a rank other than 0 (/dev/null)");
      }
    }
#else
    throw InputError(
        "targetkit was started by mpirun but built without MPI (CMake option TARGETKIT_WITH_MPI, "
        "Debian package libopenmpi-dev); run it without mpirun or rebuild");
#endif
  }
  /// An error after the ranks' agreement: this rank alone may have it, so the job is ended.
  [[noreturn]] void fail_job(int code, const std::string& message) {
    fmt::print(process.rank_err, "{}{}\n",
               process.root() ? "" : fmt::format("rank {}: ", process.group->rank()), message);
    std::fflush(process.rank_err);
#ifdef TARGETKIT_HAVE_MPI
    if (mpi) mpi->abort(code);
#endif
    std::exit(code);
  }
};

// The command; main() adds the last guard against an exception escaping it.
static int run_main(int argc, char** argv) {
  ProcessSetup setup;
  try {
    setup.start();
  } catch (const InputError& e) {
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "internal error: {}\n", e.what());
    return kExitInternal;
  }
  const Process& proc = setup.process;

  CLI::App app{"targetkit: spacecraft maneuver targeting, optimization and guidance"};
  app.set_version_flag("--version", std::string("targetkit ") + TARGETKIT_VERSION);
  app.require_subcommand(1);

  std::string scenario, out_dir = "results", plot_dir;
  std::vector<std::string> overrides;
  bool quiet = false, verbose = false;

  auto* run = app.add_subcommand(
      "run", "load, validate and solve a scenario (or run its sweep); write result files");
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
    if (*run) return cmd_run(proc, scenario, out_dir, overrides, quiet, verbose);
    if (*check) return cmd_check(scenario, overrides);
    if (*plot) return proc.root() ? cmd_plot(plot_dir) : kExitSolved;  // one plotter per job
  } catch (const InputError& e) {
    if (!proc.alone() && *run) setup.fail_job(kExitBadInput, fmt::format("error: {}", e.what()));
    fmt::print(stderr, "error: {}\n", e.what());
    return kExitBadInput;
  } catch (const NumericalError& e) {
    // A numerical method that could not do what the input asked (Kepler iteration on an
    // extreme state, integrator underflow): the run did not solve, it did not crash.
    fmt::print(stderr, "error: numerical failure: {}\n", e.what());
    return kExitNotSolved;
  } catch (const std::exception& e) {
    if (!proc.alone() && *run)
      setup.fail_job(kExitInternal, fmt::format("internal error: {}", e.what()));
    fmt::print(stderr, "internal error: {}\n", e.what());
    return kExitInternal;
  } catch (...) {
    if (!proc.alone() && *run) setup.fail_job(kExitInternal, "internal error: unknown exception");
    fmt::print(stderr, "internal error: unknown exception\n");
    return kExitInternal;
  }
  return kExitInternal;
}

int main(int argc, char** argv) {
  try {
    return run_main(argc, argv);
  } catch (...) {
    // Setting up the command line itself failed (std::bad_alloc, a CLI11 construction error).
    std::fputs("internal error: unexpected exception\n", stderr);
    return kExitInternal;
  }
}
