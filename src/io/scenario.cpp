#include "targetkit/io/scenario.hpp"

#include <fmt/format.h>
#include <sys/stat.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace targetkit::io {

bool Range::contains(double v) const {
  if (min_exclusive ? !(v > min) : !(v >= min)) return false;
  if (max_exclusive ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::describe() const {
  const bool has_min = min > -1e299;
  const bool has_max = max < 1e299;
  if (has_min && has_max) {
    return fmt::format("in {}{:g}, {:g}{}", min_exclusive ? "(" : "[", min, max,
                       max_exclusive ? ")" : "]");
  }
  if (has_min) return fmt::format("{} {:g}", min_exclusive ? ">" : ">=", min);
  if (has_max) return fmt::format("{} {:g}", max_exclusive ? "<" : "<=", max);
  return "finite";
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) ==
                        std::tolower(static_cast<unsigned char>(b[j - 1]));
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (same ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

struct ScenarioNode::Impl {
  std::string file;
  std::string path;  // dotted path of this mapping
  YAML::Node node;
  int line = 0;  // 1-based line of this mapping (0: unknown)
  std::shared_ptr<const std::set<std::string>> overridden;
  mutable std::set<std::string> requested;  // keys asked for or accepted
  mutable std::vector<std::shared_ptr<Impl>> kids;
};

namespace {

std::string join_path(const std::string& base, std::string_view key) {
  return base.empty() ? std::string(key) : base + "." + std::string(key);
}

int line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string describe_found(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing (null)";
  if (n.IsSequence()) return fmt::format("a sequence of {} items", n.size());
  if (n.IsMap()) return "a mapping";
  std::string s = n.Scalar();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return fmt::format("'{}'", s);
}

/// Nearest of `candidates` to `key` when close enough to be a likely misspelling.
std::string nearest(std::string_view key, const std::set<std::string>& candidates) {
  std::string best;
  std::size_t best_d = 1000;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(key, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  const std::size_t limit = std::max<std::size_t>(2, key.size() / 3);
  return best_d <= limit ? best : std::string();
}

/// Strict number parsing: the whole scalar must be a finite decimal number.
bool parse_number(const std::string& text, double& out) {
  if (text.empty()) return false;
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin) return false;
  while (*end != '\0' && std::isspace(static_cast<unsigned char>(*end))) ++end;
  if (*end != '\0') return false;
  if (errno == ERANGE && std::abs(v) > 1.0) return false;  // overflow
  if (!std::isfinite(v)) return false;
  out = v;
  return true;
}

std::string unit_hint(std::string_view key) {
  const auto pos = key.rfind('_');
  if (pos == std::string_view::npos) return "";
  const std::string_view suffix = key.substr(pos + 1);
  static const std::vector<std::pair<std::string_view, std::string_view>> kUnits = {
      {"m", "metres"},
      {"km", "kilometres"},
      {"s", "seconds"},
      {"kg", "kilograms"},
      {"N", "newtons"},
      {"deg", "degrees"},
      {"mps", "m/s"},
      {"kmps", "km/s"},
      {"mps2", "m/s^2"},
      {"rad", "radians"},
      {"min", "minutes"},
      {"days", "days"},
      {"nd", "nondimensional units"}};
  for (const auto& [s, name] : kUnits) {
    if (suffix == s) return fmt::format(" {} (the unit is fixed by the key suffix _{})", name, s);
  }
  return "";
}

}  // namespace

ScenarioNode::ScenarioNode(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}

const std::string& ScenarioNode::path() const { return impl_->path; }

bool ScenarioNode::has(std::string_view key) const {
  impl_->requested.insert(std::string(key));
  const YAML::Node v = impl_->node[std::string(key)];
  return v.IsDefined() && !v.IsNull();
}

bool ScenarioNode::overridden(std::string_view key) const {
  return impl_->overridden && impl_->overridden->count(join_path(impl_->path, key)) > 0;
}

std::string ScenarioNode::relative_file(std::string_view key, std::string_view path) const {
  const std::filesystem::path p{std::string(path)};
  if (p.is_absolute() ||
      (impl_->overridden && impl_->overridden->count(join_path(impl_->path, key))))
    return p.string();
  return (std::filesystem::path(impl_->file).parent_path() / p).string();
}

void ScenarioNode::fail(std::string_view key, const std::string& message) const {
  const std::string full = join_path(impl_->path, key);
  if (impl_->overridden && impl_->overridden->count(full)) {
    throw InputError(fmt::format("{}: --set {}: {}", impl_->file, full, message), impl_->file, 0,
                     full);
  }
  int line = impl_->line;
  if (!key.empty()) {
    const YAML::Node v = impl_->node[std::string(key)];
    if (v.IsDefined()) {
      const int l = line_of(v);
      if (l > 0) line = l;
    }
  }
  const std::string where = line > 0 ? fmt::format("{}:{}", impl_->file, line) : impl_->file;
  throw InputError(fmt::format("{}: {}: {}", where, full.empty() ? "(top level)" : full, message),
                   impl_->file, line, full);
}

namespace {
YAML::Node require(const ScenarioNode& self, const ScenarioNode::Impl& impl, std::string_view key,
                   const std::string& expected) {
  impl.requested.insert(std::string(key));
  YAML::Node v = impl.node[std::string(key)];
  if (!v.IsDefined() || v.IsNull()) {
    std::set<std::string> present;
    for (const auto& kv : impl.node) present.insert(kv.first.as<std::string>());
    const std::string near = nearest(key, present);
    const std::string suffix =
        near.empty() ? std::string() : fmt::format(" (found '{}': did you mean '{}'?)", near, key);
    std::string mapping = impl.path.empty() ? std::string("the top level") : "'" + impl.path + "'";
    // Point at the near-miss key when there is one, else at the mapping.
    int line = impl.line;
    if (!near.empty()) {
      for (const auto& kv : impl.node) {
        if (kv.first.as<std::string>() == near && line_of(kv.first) > 0) line = line_of(kv.first);
      }
    }
    const std::string where = line > 0 ? fmt::format("{}:{}", impl.file, line) : impl.file;
    throw InputError(fmt::format("{}: {}: missing required key '{}' in {} (expected {}){}", where,
                                 join_path(impl.path, key), key, mapping, expected, suffix),
                     impl.file, line, join_path(impl.path, key));
  }
  (void)self;
  return v;
}
}  // namespace

double ScenarioNode::number(std::string_view key, Range range) const {
  const std::string expected = "a number " + range.describe() + unit_hint(key);
  const YAML::Node v = require(*this, *impl_, key, expected);
  double out = 0.0;
  if (!v.IsScalar() || !parse_number(v.Scalar(), out)) {
    std::string extra;
    if (v.IsScalar()) {
      const std::string& s = v.Scalar();
      std::string lower(s);
      std::transform(lower.begin(), lower.end(), lower.begin(),
                     [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
      if (lower.find("nan") != std::string::npos)
        extra = " (NaN is not allowed)";
      else if (lower.find("inf") != std::string::npos)
        extra = " (infinity is not allowed)";
      else {
        double lead = 0.0;
        char* end = nullptr;
        lead = std::strtod(s.c_str(), &end);
        (void)lead;
        if (end != s.c_str() && *end != '\0') {
          extra = " (write the bare number: units are given by the key suffix, not in the value)";
        } else if (end != s.c_str()) {
          extra = " (the number is too large to represent)";
        }
      }
    }
    fail(key, fmt::format("expected {}, found {}{}", expected, describe_found(v), extra));
  }
  if (!range.contains(out)) {
    fail(key,
         fmt::format("expected a number {}{}, found {:g}", range.describe(), unit_hint(key), out));
  }
  return out;
}

double ScenarioNode::number_or(std::string_view key, double fallback, Range range) const {
  return has(key) ? number(key, range) : fallback;
}

int ScenarioNode::integer(std::string_view key, int min, int max) const {
  // Read as any number first, so that an out-of-range integer is written as an integer
  // ("found 100000001", not "found 1e+08").
  const std::string hint = unit_hint(key);
  const double v = number(key, Range::any());
  const bool whole = std::floor(v) == v;
  if (!whole || v < min || v > max) {
    const std::string found = whole && std::abs(v) < 1e18
                                  ? fmt::format("{}", static_cast<long long>(v))
                                  : fmt::format("{:g}", v);
    fail(key, fmt::format("expected an integer in [{}, {}]{}, found {}", min, max, hint, found));
  }
  return static_cast<int>(v);
}

int ScenarioNode::integer_or(std::string_view key, int fallback, int min, int max) const {
  return has(key) ? integer(key, min, max) : fallback;
}

bool ScenarioNode::boolean_or(std::string_view key, bool fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node v = impl_->node[std::string(key)];
  if (v.IsScalar()) {
    const std::string& s = v.Scalar();
    if (s == "true" || s == "True" || s == "yes") return true;
    if (s == "false" || s == "False" || s == "no") return false;
  }
  fail(key, fmt::format("expected true or false, found {}", describe_found(v)));
}

std::string ScenarioNode::string(std::string_view key,
                                 const std::vector<std::string>& allowed) const {
  std::string expected = "a string";
  if (!allowed.empty()) expected = "one of " + fmt::format("{}", fmt::join(allowed, ", "));
  const YAML::Node v = require(*this, *impl_, key, expected);
  if (!v.IsScalar()) fail(key, fmt::format("expected {}, found {}", expected, describe_found(v)));
  std::string s = v.Scalar();
  if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
    std::set<std::string> cands(allowed.begin(), allowed.end());
    const std::string near = nearest(s, cands);
    fail(key, fmt::format("expected {}, found '{}'{}", expected, s,
                          near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
  }
  return s;
}

std::string ScenarioNode::string_or(std::string_view key, std::string fallback,
                                    const std::vector<std::string>& allowed) const {
  return has(key) ? string(key, allowed) : std::move(fallback);
}

Epoch ScenarioNode::epoch(std::string_view key) const {
  const YAML::Node v = require(*this, *impl_, key,
                               "an ISO-8601 epoch with a time scale, e.g. 2024-04-04T15:30:00 TDT");
  if (!v.IsScalar())
    fail(key, fmt::format("expected an ISO-8601 epoch, found {}", describe_found(v)));
  try {
    return parse_epoch(v.Scalar());
  } catch (const InputError& e) {
    fail(key, e.what());
  }
}

std::optional<Epoch> ScenarioNode::epoch_opt(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return epoch(key);
}

std::vector<double> ScenarioNode::numbers(std::string_view key, Range range, std::size_t min_count,
                                          std::size_t max_count) const {
  const std::string count = min_count == max_count ? fmt::format("{}", min_count)
                                                   : fmt::format("{} to {}", min_count, max_count);
  const bool bounded = range.min > -1e299 || range.max < 1e299;
  std::string unit = unit_hint(key);
  if (!unit.empty()) unit = " in" + unit;
  const std::string expected = fmt::format("a sequence of {} numbers{}{}", count,
                                           bounded ? " " + range.describe() : std::string(), unit);
  const YAML::Node v = require(*this, *impl_, key, expected);
  if (!v.IsSequence() || v.size() < min_count || v.size() > max_count) {
    fail(key, fmt::format("expected {}, found {}", expected, describe_found(v)));
  }
  std::vector<double> out;
  out.reserve(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    double x = 0.0;
    if (!v[i].IsScalar() || !parse_number(v[i].Scalar(), x)) {
      fail(key,
           fmt::format("item {}: expected a finite number, found {}", i, describe_found(v[i])));
    }
    if (!range.contains(x)) {
      fail(key, fmt::format("item {}: expected a number {}, found {:g}", i, range.describe(), x));
    }
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> ScenarioNode::strings(std::string_view key,
                                               const std::vector<std::string>& allowed) const {
  std::string expected = "a sequence of strings";
  if (!allowed.empty()) expected += fmt::format(" from {}", fmt::join(allowed, ", "));
  const YAML::Node v = require(*this, *impl_, key, expected);
  if (!v.IsSequence()) fail(key, fmt::format("expected {}, found {}", expected, describe_found(v)));
  std::vector<std::string> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsScalar()) {
      fail(key, fmt::format("item {}: expected a string, found {}", i, describe_found(v[i])));
    }
    const std::string s = v[i].Scalar();
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), s) == allowed.end()) {
      std::set<std::string> cands(allowed.begin(), allowed.end());
      const std::string near = nearest(s, cands);
      fail(key,
           fmt::format("item {}: expected one of {}, found '{}'{}", i, fmt::join(allowed, ", "), s,
                       near.empty() ? "" : fmt::format(" (did you mean '{}'?)", near)));
    }
    out.push_back(s);
  }
  return out;
}

Vec3 ScenarioNode::vec3(std::string_view key, Range range) const {
  const auto v = numbers(key, range, 3, 3);
  return {v[0], v[1], v[2]};
}

ScenarioNode ScenarioNode::child(std::string_view key) const {
  const YAML::Node v = require(*this, *impl_, key, "a mapping");
  if (!v.IsMap()) fail(key, fmt::format("expected a mapping of keys, found {}", describe_found(v)));
  auto kid = std::make_shared<Impl>();
  kid->file = impl_->file;
  kid->path = join_path(impl_->path, key);
  kid->node = v;
  kid->line = line_of(v);
  kid->overridden = impl_->overridden;
  impl_->kids.push_back(kid);
  return ScenarioNode(kid);
}

std::optional<ScenarioNode> ScenarioNode::child_opt(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return child(key);
}

std::vector<ScenarioNode> ScenarioNode::children(std::string_view key) const {
  const YAML::Node v = require(*this, *impl_, key, "a sequence of mappings");
  if (!v.IsSequence()) {
    fail(key, fmt::format("expected a sequence of mappings, found {}", describe_found(v)));
  }
  std::vector<ScenarioNode> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].IsMap()) {
      fail(key, fmt::format("item {}: expected a mapping, found {}", i, describe_found(v[i])));
    }
    auto kid = std::make_shared<Impl>();
    kid->file = impl_->file;
    kid->path = fmt::format("{}[{}]", join_path(impl_->path, key), i);
    kid->node = v[i];
    kid->line = line_of(v[i]);
    kid->overridden = impl_->overridden;
    impl_->kids.push_back(kid);
    out.emplace_back(kid);
  }
  return out;
}

std::vector<std::string> ScenarioNode::keys() const {
  std::vector<std::string> out;
  for (const auto& kv : impl_->node) out.push_back(kv.first.as<std::string>());
  return out;
}

void ScenarioNode::accept(std::initializer_list<std::string_view> keys) const {
  for (auto k : keys) impl_->requested.insert(std::string(k));
}

void ScenarioNode::finish() const {
  for (const auto& kv : impl_->node) {
    const auto key = kv.first.as<std::string>();
    if (impl_->requested.count(key)) continue;
    const std::string near = nearest(key, impl_->requested);
    std::string msg = fmt::format("unknown key '{}'", key);
    if (!near.empty()) msg += fmt::format(": did you mean '{}'?", near);
    const int line = line_of(kv.first);
    const std::string full = join_path(impl_->path, key);
    if (impl_->overridden && impl_->overridden->count(full)) {
      throw InputError(fmt::format("{}: --set {}: {}", impl_->file, full, msg), impl_->file, 0,
                       full);
    }
    throw InputError(
        fmt::format("{}: {}: {}", line > 0 ? fmt::format("{}:{}", impl_->file, line) : impl_->file,
                    full, msg),
        impl_->file, std::max(line, 0), full);
  }
  for (const auto& kid : impl_->kids) ScenarioNode(kid).finish();
}

namespace {

/// Splits "a.b[2].c" into {"a", "b", "[2]", "c"}.
std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else if (c == '[') {
      if (!cur.empty()) parts.push_back(cur);
      cur = "[";
    } else if (c == ']') {
      cur += c;
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  return parts;
}

YAML::Node parse_override_value(const std::string& path, const std::string& value) {
  try {
    return YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("--set {}: value '{}' is not valid YAML: {}", path, value, e.msg));
  }
}

/// Applies "dotted.key=value". A key missing from the file is created (with any missing parent
/// mappings): whether the problem kind knows it is decided by the loader itself, which reports a
/// key it never reads as unknown (ScenarioNode::finish), so the documented keys have one home.
/// Records in `overridden` the canonical path of the value and of every mapping it created.
// NOLINTNEXTLINE(performance-unnecessary-value-param): YAML::Node is a handle to the tree
void apply_override(YAML::Node root, const std::string& display, const std::string& text,
                    std::set<std::string>& overridden) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw InputError(fmt::format("--set '{}': expected dotted.key=value", text));
  }
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  const auto parts = split_path(path);
  if (parts.empty()) throw InputError(fmt::format("--set '{}': empty key path", text));
  const YAML::Node parsed = parse_override_value(path, value);
  YAML::Node cur = root;
  std::string walked;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    const bool last = i + 1 == parts.size();
    if (p.front() == '[') {
      std::size_t idx = 0;
      const std::string digits = p.substr(1, p.size() - 2);
      if (digits.empty() || p.back() != ']' ||
          !std::all_of(digits.begin(), digits.end(),
                       [](unsigned char c) { return std::isdigit(c) != 0; }) ||
          digits.size() > 9) {
        throw InputError(fmt::format("--set {}: bad index '{}'", path, p));
      }
      idx = std::stoul(digits);
      if (!cur.IsSequence() || idx >= cur.size()) {
        throw InputError(fmt::format("{}: --set {}: '{}{}' does not exist in the scenario", display,
                                     path, walked, p),
                         display, 0, path);
      }
      walked += p;
      if (last) {
        cur[idx] = parsed;
      } else {
        cur.reset(cur[idx]);
      }
    } else {
      const std::string here = walked.empty() ? p : fmt::format("{}.{}", walked, p);
      if (!cur.IsMap()) {
        throw InputError(fmt::format("{}: --set {}: '{}' is not a mapping, so it has no key '{}'",
                                     display, path, walked, p),
                         display, 0, path);
      }
      bool present = false;
      for (const auto& kv : cur) {
        if (kv.first.IsScalar() && kv.first.Scalar() == p) present = true;
      }
      walked = here;
      if (last) {
        cur[p] = parsed;
      } else {
        if (!present) {
          if (parts[i + 1].front() == '[') {
            throw InputError(fmt::format("{}: --set {}: '{}' does not exist in the scenario",
                                         display, path, here),
                             display, 0, path);
          }
          cur[p] = YAML::Node(YAML::NodeType::Map);
          overridden.insert(here);
        }
        YAML::Node next = cur[p];
        cur.reset(next);
      }
    }
  }
  // Record the canonical path (indices glued to the key, as ScenarioNode paths are).
  std::string canon;
  for (const auto& p : parts) {
    if (p.front() == '[')
      canon += p;
    else
      canon += (canon.empty() ? "" : ".") + p;
  }
  overridden.insert(canon);
}

/// Where a node is: "FILE:LINE: PATH" or, for a value given with --set, "FILE: --set PATH".
std::string locate(const std::string& file, const std::string& path, int line,
                   const std::set<std::string>& overridden) {
  for (std::string p = path;;) {  // the value itself or a mapping or sequence --set replaced
    if (overridden.count(p)) return fmt::format("{}: --set {}", file, p);
    const auto cut = p.find_last_of(".[");
    if (cut == std::string::npos) break;
    p.resize(cut);
  }
  return line > 0 ? fmt::format("{}:{}: {}", file, line, path.empty() ? "(top level)" : path)
                  : fmt::format("{}: {}", file, path.empty() ? "(top level)" : path);
}

/// The YAML features a scenario does not use, rejected before any value is read: duplicate
/// keys (yaml-cpp keeps both and a lookup finds the first), keys that are not plain scalars
/// (`? [a, b]`), tags (`!!str 5`), and keys with no value (`key: ~`), which would otherwise
/// silently take the default. `budget` bounds the nodes visited (aliases can make a small file a
/// huge tree).
void check_tree(const YAML::Node& node, const std::string& path, const std::string& file,
                const std::set<std::string>& overridden, std::size_t& budget) {
  if (budget == 0) {
    throw InputError(
        fmt::format("{}: more than {} YAML nodes (anchors and aliases expand to "
                    "too large a tree); a scenario is a small file",
                    file, kMaxScenarioNodes));
  }
  --budget;
  const std::string& tag = node.Tag();
  if (!tag.empty() && tag != "?" && tag != "!") {
    throw InputError(
        fmt::format("{}: YAML tags are not supported (found '{}'); write the plain "
                    "value, quoted if it is a string",
                    locate(file, path, line_of(node), overridden), tag));
  }
  if (node.IsMap()) {
    std::vector<std::pair<std::string, int>> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) {
        throw InputError(fmt::format("{}: a key must be a plain name, found {} as a key",
                                     locate(file, path, line_of(kv.first), overridden),
                                     describe_found(kv.first)));
      }
      const std::string key = kv.first.Scalar();
      const std::string full = join_path(path, key);
      const int line = line_of(kv.first);
      for (const auto& [k, first_line] : seen) {
        if (k == key) {
          throw InputError(fmt::format(
              "{}: duplicate key '{}' (first at line {}, again at line {}); a key may appear "
              "once in a mapping",
              locate(file, full, line, overridden), key, first_line, line));
        }
      }
      seen.emplace_back(key, line);
      const std::string& ktag = kv.first.Tag();
      if (!ktag.empty() && ktag != "?" && ktag != "!") {
        throw InputError(fmt::format("{}: YAML tags are not supported (found '{}')",
                                     locate(file, full, line, overridden), ktag));
      }
      if (!kv.second.IsDefined() || kv.second.IsNull()) {
        throw InputError(fmt::format(
            "{}: no value given (null); give a value, or remove the key to take its default",
            locate(file, full, line, overridden)));
      }
      check_tree(kv.second, full, file, overridden, budget);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      check_tree(node[i], fmt::format("{}[{}]", path, i), file, overridden, budget);
    }
  }
}

/// Records where a YAML document's first node is and whether it has more than a null.
struct FirstNode : YAML::EventHandler {
  int nodes = 0;
  YAML::Mark mark;
  bool only_null = true;
  void note(const YAML::Mark& m, bool null) {
    if (nodes++ == 0) mark = m;
    if (!null) only_null = false;
  }
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { note(m, true); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { note(m, false); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string&) override {
    note(m, false);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    note(m, false);
  }
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    note(m, false);
  }
  void OnMapEnd() override {}
};

/// A scenario is one YAML document: a second one (after '---') would be silently ignored.
/// Reads at most two documents with yaml-cpp's event parser -- its LoadAll never returns on a
/// stray ',' at the start of a document (the parser yields the same null document forever),
/// which is recognised here as a second document at the same place as the first.
/// @throws YAML::ParserException for YAML the parser rejects.
void check_single_document(const std::string& text, const std::string& display_name) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  FirstNode first, second;
  if (!parser.HandleNextDocument(first)) return;
  if (!parser.HandleNextDocument(second)) return;
  const int line = second.mark.line + 1;
  if (second.mark.pos == first.mark.pos) {
    throw InputError(
        fmt::format("{}:{}: not valid YAML: the parser cannot read past line {} "
                    "(a stray ',' or other flow indicator?)",
                    display_name, line, line));
  }
  if (!second.only_null) {
    throw InputError(
        fmt::format("{}:{}: a second YAML document (after '---'); a scenario file "
                    "holds one document",
                    display_name, line));
  }
}

/// First byte offset where `text` is not valid UTF-8 (text.size() if it all is).
std::size_t invalid_utf8_at(const std::string& text) {
  std::size_t i = 0;
  const std::size_t n = text.size();
  while (i < n) {
    const auto c = static_cast<unsigned char>(text[i]);
    std::size_t len = 0;
    std::uint32_t cp = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
    } else {
      return i;
    }
    if (i + len > n) return i;
    for (std::size_t k = 1; k < len; ++k) {
      const auto cc = static_cast<unsigned char>(text[i + k]);
      if ((cc & 0xC0) != 0x80) return i;
      cp = (cp << 6) | (cc & 0x3F);
    }
    // Overlong forms, surrogates and code points past U+10FFFF are not UTF-8.
    const std::uint32_t min_cp[] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < min_cp[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
    i += len;
  }
  return n;
}

}  // namespace

ScenarioDocument ScenarioDocument::parse(const std::string& text, const std::string& display_name,
                                         const std::vector<std::string>& overrides) {
  if (text.size() > kMaxScenarioBytes) {
    throw InputError(fmt::format("{}: the scenario file is larger than {} bytes", display_name,
                                 kMaxScenarioBytes));
  }
  for (unsigned char c : text) {
    if (c == 0 || (c < 0x09) || (c > 0x0d && c < 0x20 && c != 0x1b)) {
      throw InputError(fmt::format("{}: not a text file (binary content); expected a YAML scenario",
                                   display_name));
    }
  }
  if (const std::size_t bad = invalid_utf8_at(text); bad < text.size()) {
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(bad), '\n');
    throw InputError(
        fmt::format("{}:{}: invalid UTF-8 (byte 0x{:02x}); a scenario file is UTF-8 "
                    "text",
                    display_name, line, static_cast<unsigned char>(text[bad])));
  }
  YAML::Node root;
  try {
    check_single_document(text, display_name);
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(
        fmt::format("{}:{}: not valid YAML: {}", display_name, e.mark.line + 1, e.msg));
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: not valid YAML: {}", display_name, e.msg));
  }
  if (!root.IsDefined() || root.IsNull()) {
    throw InputError(fmt::format("{}: the scenario file is empty", display_name));
  }
  if (!root.IsMap()) {
    throw InputError(fmt::format(
        "{}: expected a YAML mapping of keys at the top level (name, problem, ...), found {}",
        display_name, root.IsSequence() ? "a sequence" : "a single value"));
  }
  auto overridden = std::make_shared<std::set<std::string>>();
  {
    std::size_t budget = kMaxScenarioNodes;
    check_tree(root, "", display_name, *overridden, budget);
  }
  for (const auto& o : overrides) apply_override(root, display_name, o, *overridden);
  if (!overrides.empty()) {
    std::size_t budget = kMaxScenarioNodes;
    check_tree(root, "", display_name, *overridden, budget);
  }
  ScenarioDocument doc;
  doc.file_ = display_name;
  doc.text_ = text;
  doc.root_ = std::make_shared<ScenarioNode::Impl>();
  doc.root_->file = display_name;
  doc.root_->node = root;
  doc.root_->line = 1;
  doc.root_->overridden = overridden;
  return doc;
}

ScenarioDocument ScenarioDocument::load(const std::string& path,
                                        const std::vector<std::string>& overrides) {
  // stat() first: a directory, FIFO or device is refused before it is opened (a FIFO would
  // block, /dev/zero never ends).
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(
        fmt::format("{}: cannot open the scenario file: {}", path, std::strerror(errno)));
  }
  if (S_ISDIR(st.st_mode)) {
    throw InputError(fmt::format("{}: is a directory; expected a scenario file", path));
  }
  if (!S_ISREG(st.st_mode)) {
    throw InputError(fmt::format(
        "{}: not a regular file (a FIFO, device or socket); expected a scenario file", path));
  }
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxScenarioBytes) {
    throw InputError(
        fmt::format("{}: the scenario file is larger than {} bytes", path, kMaxScenarioBytes));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open the scenario file", path));
  // Read at most one byte past the limit: the file may have grown since stat().
  std::string text(kMaxScenarioBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse(text, path, overrides);
}

ScenarioNode ScenarioDocument::root() const { return ScenarioNode(root_); }

bool ScenarioNode::is_sequence(std::string_view key) const {
  impl_->requested.insert(std::string(key));
  return impl_->node[std::string(key)].IsSequence();
}

std::string ScenarioNode::file_path(std::string_view key) const {
  const std::string value = string(key);
  if (value.empty()) fail(key, "expected a file name, found an empty string");
  namespace fs = std::filesystem;
  const fs::path p(relative_file(key, value));
  std::error_code ec;
  if (!fs::exists(p, ec))
    fail(key, fmt::format("the file '{}' does not exist (relative paths start at the scenario "
                          "file's directory)",
                          p.string()));
  return p.string();
}

}  // namespace targetkit::io
