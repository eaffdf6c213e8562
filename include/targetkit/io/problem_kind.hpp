#pragma once
/// @file Problem kinds: each `problem:` value of a scenario maps to a KindHandler that turns
/// the validated scenario into a runnable problem. The solver itself lives in its module
/// (propagation, targeting, optimal, descent, sim); the handler is the adapter in io.
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/core/state_history.hpp"
#include "targetkit/io/scenario.hpp"
#include "targetkit/sim/process_group.hpp"

namespace targetkit::io {

/// What the CLI gives a running problem.
struct RunContext {
  bool verbose = false;
  /// Progress line for long runs (the CLI prints it on stderr); may be empty.
  std::function<void(const std::string&)> progress;
  /// Status of a long loop, shown on one updating line (the CLI rewrites one stderr line);
  /// may be empty (then a kind may fall back to `progress`).
  std::function<void(const std::string&)> status;
  /// Where result.json goes (for kinds that write extra files); empty: write no files (the
  /// MPI ranks other than 0).
  std::string output_dir;
  /// The processes a campaign kind splits its work over (landing_monte_carlo); nullptr: this
  /// process alone. Every rank solves the same problem and gets the same RunOutput.
  const sim::ProcessGroup* processes = nullptr;
};

/// What a problem returns to the CLI.
struct RunOutput {
  SolveResult result;
  /// The kind's own block in result.json (written under the key named by the kind).
  nlohmann::json block = nlohmann::json::object();
  /// Short human summary lines for the terminal.
  std::vector<std::string> summary;
  /// The trajectory as an orbit ephemeris (centre, axes, segments at maneuvers), written as
  /// trajectory.oem. Empty when the kind's trajectory has no such form.
  std::optional<StateHistory> ephemeris;
  /// Why there is no ephemeris (said on stderr), when `ephemeris` is empty.
  std::string no_ephemeris_reason;
};

/// A validated problem, ready to solve.
class ProblemRun {
 public:
  virtual ~ProblemRun() = default;
  virtual RunOutput solve(const RunContext& context) = 0;
};

struct KindHandler {
  std::string name;         ///< value of `problem:`, e.g. "propagate"
  std::string description;  ///< one line for `targetkit check` and the docs
  /// Reads and validates the whole scenario (calls root.finish()). @throws InputError.
  std::function<std::unique_ptr<ProblemRun>(const ScenarioNode& root, const Epoch& epoch)> load;
};

/// A scenario read and validated as far as it can be without solving: what `targetkit check`
/// reports valid and `targetkit run` then solves.
struct LoadedScenario {
  ScenarioDocument doc;
  std::string name;
  std::string kind;
  Epoch epoch;
  std::unique_ptr<ProblemRun> run;
  /// What is valid but doubtful (an epoch outside the analytic ephemeris' stated span).
  std::vector<std::string> warnings;
};

/// Reads the common keys (name, description, problem, epoch), hands the rest to the problem
/// kind's loader and rejects any key nobody read. @throws InputError (bad input) or
/// NumericalError (a check at load time that could not be computed). `in_sweep`: the scenario's
/// `sweep:` block is accepted unread (the load of one sweep point).
LoadedScenario load_scenario(ScenarioDocument doc, bool in_sweep = false);

/// A solved scenario rendered as result.json: what `targetkit run` writes and the Python module
/// returns.
struct SolvedScenario {
  RunOutput out;
  nlohmann::json doc;                 ///< result.json (result_to_json, docs/results.md)
  std::vector<std::string> warnings;  ///< non-finite values (the writer adds the trajectory's)
  double wall_time_s = 0.0;
};

/// Solves a loaded scenario: its problem's one solve entry, a reported constraint not met made
/// not a success (flag_unmet_constraints), then result.json with `path` and the --set
/// `overrides` recorded. Throws what the solve throws (NumericalError, InputError).
SolvedScenario solve_scenario(LoadedScenario& loaded, const std::string& path,
                              const std::vector<std::string>& overrides, const RunContext& context);

/// Every registered kind (src/io/problem_kinds.cpp lists them).
const std::vector<KindHandler>& problem_kinds();
/// @throws InputError naming the known kinds (with a suggestion).
const KindHandler& find_problem_kind(const std::string& name, const ScenarioNode& root);

}  // namespace targetkit::io
