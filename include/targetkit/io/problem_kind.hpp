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

namespace targetkit::io {

/// What the CLI gives a running problem.
struct RunContext {
  bool verbose = false;
  /// Progress line for long runs (the CLI prints it on stderr); may be empty.
  std::function<void(const std::string&)> progress;
  std::string output_dir;  ///< where result.json goes (for kinds that write extra files)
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

/// Every registered kind (src/io/problem_kinds.cpp lists them).
const std::vector<KindHandler>& problem_kinds();
/// @throws InputError naming the known kinds (with a suggestion).
const KindHandler& find_problem_kind(const std::string& name, const ScenarioNode& root);

}  // namespace targetkit::io
