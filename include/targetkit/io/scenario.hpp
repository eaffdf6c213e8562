#pragma once
/// @file Scenario files: YAML with snake_case keys carrying units (thrust_N, isp_s, ...).
/// ScenarioNode is a checked view of one YAML mapping: every getter validates type and range
/// and names the file, line, key path, what was expected and what was found; keys never read
/// are reported by finish() as unknown, with the nearest known key suggested.
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "targetkit/core/epoch.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/types.hpp"

namespace YAML {  // NOLINT(readability-identifier-naming): yaml-cpp's namespace
class Node;
}

namespace targetkit::io {

/// Largest scenario file read (bytes); a larger file, a directory, FIFO or device is refused.
inline constexpr std::size_t kMaxScenarioBytes = std::size_t{1} << 20;
/// Most YAML nodes in a scenario (aliases can expand a small file to a huge tree).
inline constexpr std::size_t kMaxScenarioNodes = 100000;

/// Closed interval for a scalar; either side may be open (exclusive) or absent.
struct Range {
  double min = -1e300;
  double max = 1e300;
  bool min_exclusive = false;
  bool max_exclusive = false;
  static Range positive() { return {0.0, 1e300, true, false}; }
  static Range non_negative() { return {0.0, 1e300, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range any() { return {}; }
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;  ///< e.g. "> 0", "in [-90, 90]"
};

class ScenarioDocument;

/// A mapping in a scenario file.
class ScenarioNode {
 public:
  /// Dotted path of this node from the root ("" for the root, "vehicle", "maneuvers[1]").
  [[nodiscard]] const std::string& path() const;
  [[nodiscard]] bool has(std::string_view key) const;

  /// Required number. @throws InputError if missing, not a finite number, or outside `range`.
  [[nodiscard]] double number(std::string_view key, Range range = Range::any()) const;
  [[nodiscard]] double number_or(std::string_view key, double fallback,
                                 Range range = Range::any()) const;
  [[nodiscard]] int integer(std::string_view key, int min, int max) const;
  [[nodiscard]] int integer_or(std::string_view key, int fallback, int min, int max) const;
  [[nodiscard]] bool boolean_or(std::string_view key, bool fallback) const;
  /// Required string; if `allowed` is not empty the value must be one of them.
  [[nodiscard]] std::string string(std::string_view key,
                                   const std::vector<std::string>& allowed = {}) const;
  [[nodiscard]] std::string string_or(std::string_view key, std::string fallback,
                                      const std::vector<std::string>& allowed = {}) const;
  /// ISO-8601 epoch with an explicit scale.
  [[nodiscard]] Epoch epoch(std::string_view key) const;
  [[nodiscard]] std::optional<Epoch> epoch_opt(std::string_view key) const;
  /// A sequence of exactly N finite numbers, each in `range`.
  [[nodiscard]] Vec3 vec3(std::string_view key, Range range = Range::any()) const;
  [[nodiscard]] std::vector<double> numbers(std::string_view key, Range range = Range::any(),
                                            std::size_t min_count = 0,
                                            std::size_t max_count = 1000000) const;
  /// A sequence of strings, each one of `allowed` when `allowed` is not empty.
  [[nodiscard]] std::vector<std::string> strings(
      std::string_view key, const std::vector<std::string>& allowed = {}) const;
  /// Nested mapping (required / optional).
  [[nodiscard]] ScenarioNode child(std::string_view key) const;
  [[nodiscard]] std::optional<ScenarioNode> child_opt(std::string_view key) const;
  /// A sequence of mappings.
  [[nodiscard]] std::vector<ScenarioNode> children(std::string_view key) const;
  /// Whether `key` holds a sequence (lets a key take either a list or a mapping form).
  [[nodiscard]] bool is_sequence(std::string_view key) const;
  /// A file named by a string value, resolved by relative_file (relative to the scenario file's
  /// directory; absolute paths and --set paths as given). @throws InputError if missing, empty,
  /// or the file does not exist.
  [[nodiscard]] std::string file_path(std::string_view key) const;
  /// Keys present in this mapping (in file order).
  [[nodiscard]] std::vector<std::string> keys() const;

  /// Declares keys as known without reading them (e.g. keys read conditionally).
  void accept(std::initializer_list<std::string_view> keys) const;
  /// @throws InputError for the first key present but never read or accepted, suggesting the
  /// nearest key that was read or accepted ("did you mean 'thrust_N'?"). Recurses into every
  /// child obtained from this node.
  void finish() const;

  /// True when the value at `key` was given with --set (for a check between two keys, to blame
  /// the one the user just changed).
  [[nodiscard]] bool overridden(std::string_view key) const;
  /// A file path named in the scenario, relative to the scenario file's directory (absolute paths
  /// and paths given through --set are returned as they are).
  [[nodiscard]] std::string relative_file(std::string_view key, std::string_view path) const;

  /// Error at this node's key: "FILE:LINE: KEYPATH: MESSAGE".
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

  struct Impl;
  explicit ScenarioNode(std::shared_ptr<Impl> impl);

 private:
  std::shared_ptr<Impl> impl_;
};

/// A loaded scenario file, with --set overrides applied.
class ScenarioDocument {
 public:
  /// Loads `path`; applies each override "dotted.key=value" (any YAML value; list items as
  /// key[i]; a key the file lacks is created, and finish() rejects it if the problem kind does
  /// not read it). @throws InputError: not a regular file, larger than kMaxScenarioBytes,
  /// unreadable, empty, not UTF-8 text, not YAML, more than one YAML document, top level not a
  /// mapping, a duplicate key, a key that is not a plain scalar, a YAML tag, a key with a null
  /// value, an override of a list item that does not exist.
  static ScenarioDocument load(const std::string& path,
                               const std::vector<std::string>& overrides = {});
  static ScenarioDocument parse(const std::string& text, const std::string& display_name,
                                const std::vector<std::string>& overrides = {});
  [[nodiscard]] ScenarioNode root() const;
  [[nodiscard]] const std::string& file() const { return file_; }
  /// The scenario text as read, before the overrides (what result.json's hash is taken of).
  [[nodiscard]] const std::string& text() const { return text_; }

 private:
  std::string file_;
  std::string text_;
  std::shared_ptr<ScenarioNode::Impl> root_;
};

/// Levenshtein distance (case-insensitive), for key suggestions.
std::size_t edit_distance(std::string_view a, std::string_view b);

}  // namespace targetkit::io
