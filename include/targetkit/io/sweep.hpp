#pragma once
/// @file Parameter sweeps: a scenario's `sweep:` block names a grid (or a list) of `--set`
/// overrides of the same scenario; each point is the scenario with the command's --set values
/// and then the point's applied, loaded and solved as `targetkit run` would. The table of
/// points is sweep.csv (docs/results.md), the block is documented in docs/scenarios.md.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "targetkit/io/scenario.hpp"

namespace targetkit::io {

/// One point: its overrides "dotted.key=value", one per axis, in axis order.
struct SweepPoint {
  std::size_t index = 0;
  std::vector<std::string> values;     ///< the value of each axis as written in the file
  std::vector<std::string> overrides;  ///< "axis=value", ready for ScenarioDocument::load
};

struct SweepSpec {
  std::vector<std::string> axes;  ///< dotted scenario keys (the --set paths), in file order
  std::vector<SweepPoint> points;
  /// result.json values tabulated for every point: dotted paths into result.json
  /// ("total_dv_mps", "multiburn_optimization.final_mass_kg", "maneuvers[0].dv_mps").
  std::vector<std::string> columns;
};

/// Largest number of points a sweep may have.
inline constexpr std::size_t kMaxSweepPoints = 100000;

/// Reads a `sweep:` block: `grid:` (a mapping of dotted key -> list of values; the points are
/// every combination, the last key varying fastest) or `points:` (a list of mappings of dotted
/// key -> value, every point naming the same keys), and optional `columns:` (list of result.json
/// paths). Calls sweep.finish(). @throws InputError naming file, line and key.
SweepSpec read_sweep(const ScenarioNode& sweep);

/// What one point gave.
struct SweepRow {
  std::size_t index = 0;
  std::vector<std::string> values;  ///< per axis, as in SweepPoint
  std::string status;  ///< result status (converged, not_converged, ...), bad_input or error
  int exit_code = 0;   ///< what `targetkit run` of the point exits with (0, 1, 2, 3)
  int iterations = 0;
  double total_dv_mps = 0.0;
  double wall_time_s = 0.0;
  std::vector<std::string> columns;  ///< per SweepSpec::columns, rendered (empty: absent)
  std::string message;               ///< the result's message or the error text
};

/// Renders the value at a dotted path of a result.json document for sweep.csv: a number with 10
/// significant digits, true/false as 1/0, a string as it is; "" when the path is absent or null.
std::string result_value(const nlohmann::json& doc, const std::string& path);

/// A row as JSON and back (for gathering rows across processes).
nlohmann::json to_json(const SweepRow& row);
SweepRow sweep_row_from_json(const nlohmann::json& j);

/// sweep.csv: header `point,<axes...>,status,exit_code,iterations,total_dv_mps,wall_time_s,
/// <columns...>,message`, one row per point in index order; fields with a comma, quote or
/// line break are quoted. @throws Error if the file cannot be written.
void write_sweep_csv(const std::string& path, const SweepSpec& spec,
                     const std::vector<SweepRow>& rows);

}  // namespace targetkit::io
