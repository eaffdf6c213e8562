#include "targetkit/io/sweep.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "targetkit/core/error.hpp"

namespace targetkit::io {

namespace {

using nlohmann::json;

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::string number_text(double v) {
  if (!std::isfinite(v)) return "";
  return fmt::format("{:.10g}", v);
}

}  // namespace

SweepSpec read_sweep(const ScenarioNode& sweep) {
  SweepSpec spec;
  const bool has_grid = sweep.has("grid");
  const bool has_points = sweep.has("points");
  sweep.accept({"grid", "points", "columns"});
  if (!has_grid && !has_points) sweep.finish();  // a misspelled grid: named, with the suggestion
  if (has_grid == has_points) {
    sweep.fail(has_grid ? "points" : "grid",
               "a sweep takes either grid: (a mapping of dotted key -> list of values) or "
               "points: (a list of mappings of dotted key -> value), not both and not neither");
  }
  if (has_grid) {
    const ScenarioNode grid = sweep.child("grid");
    std::vector<std::vector<std::string>> values;
    std::size_t count = 1;
    for (const auto& key : grid.keys()) {
      auto v = grid.strings(key);
      if (v.empty()) grid.fail(key, "expected at least one value");
      count *= v.size();
      if (count > kMaxSweepPoints) {
        grid.fail(key, fmt::format("the grid has more than {} points", kMaxSweepPoints));
      }
      spec.axes.push_back(key);
      values.push_back(std::move(v));
    }
    if (spec.axes.empty()) sweep.fail("grid", "expected at least one dotted key with values");
    // Odometer order: the last axis varies fastest.
    std::vector<std::size_t> at(spec.axes.size(), 0);
    for (std::size_t n = 0; n < count; ++n) {
      SweepPoint p;
      p.index = n;
      for (std::size_t a = 0; a < spec.axes.size(); ++a) {
        p.values.push_back(values[a][at[a]]);
        p.overrides.push_back(spec.axes[a] + "=" + values[a][at[a]]);
      }
      spec.points.push_back(std::move(p));
      for (std::size_t a = spec.axes.size(); a-- > 0;) {
        if (++at[a] < values[a].size()) break;
        at[a] = 0;
      }
    }
  } else {
    const auto points = sweep.children("points");
    if (points.empty()) sweep.fail("points", "expected at least one point");
    if (points.size() > kMaxSweepPoints) {
      sweep.fail("points", fmt::format("more than {} points", kMaxSweepPoints));
    }
    spec.axes = points.front().keys();
    if (spec.axes.empty()) sweep.fail("points", "point 0: expected at least one dotted key: value");
    for (std::size_t n = 0; n < points.size(); ++n) {
      const ScenarioNode& pn = points[n];
      const auto keys = pn.keys();
      if (keys != spec.axes) {
        const std::string msg =
            fmt::format("every point names the keys of point 0 in its order ({}); found {}",
                        fmt::join(spec.axes, ", "),
                        keys.empty() ? "none" : fmt::format("{}", fmt::join(keys, ", ")));
        if (keys.empty()) sweep.fail("points", fmt::format("point {}: {}", n, msg));
        pn.fail(keys.front(), msg);
      }
      SweepPoint p;
      p.index = n;
      for (const auto& key : spec.axes) {
        const std::string v = pn.string(key);
        p.values.push_back(v);
        p.overrides.push_back(fmt::format("{}={}", key, v));
      }
      spec.points.push_back(std::move(p));
    }
  }
  if (sweep.has("columns")) spec.columns = sweep.strings("columns");
  sweep.finish();
  return spec;
}

std::string result_value(const json& doc, const std::string& path) {
  const json* cur = &doc;
  std::string part;
  auto step = [&](const std::string& key) {
    if (cur == nullptr || key.empty()) return;
    if (cur->is_object() && cur->contains(key)) {
      cur = &(*cur)[key];
    } else {
      cur = nullptr;
    }
  };
  for (std::size_t i = 0; i <= path.size() && cur != nullptr; ++i) {
    const char c = i < path.size() ? path[i] : '.';
    if (c == '.' || c == '[') {
      step(part);
      part.clear();
    } else if (c == ']') {
      std::size_t idx = 0;
      bool ok = !part.empty();
      for (char d : part) {
        if (d < '0' || d > '9') ok = false;
      }
      if (ok) idx = std::stoul(part);
      if (ok && cur->is_array() && idx < cur->size()) {
        cur = &(*cur)[idx];
      } else {
        cur = nullptr;
      }
      part.clear();
    } else {
      part += c;
    }
  }
  if (cur == nullptr || cur->is_null()) return "";
  if (cur->is_boolean()) return cur->get<bool>() ? "1" : "0";
  if (cur->is_number_integer() || cur->is_number_unsigned()) return cur->dump();
  if (cur->is_number()) return number_text(cur->get<double>());
  if (cur->is_string()) return cur->get<std::string>();
  return cur->dump();
}

json to_json(const SweepRow& r) {
  return {{"point", r.index},
          {"values", r.values},
          {"status", r.status},
          {"exit_code", r.exit_code},
          {"iterations", r.iterations},
          {"total_dv_mps", std::isfinite(r.total_dv_mps) ? json(r.total_dv_mps) : json(nullptr)},
          {"wall_time_s", r.wall_time_s},
          {"columns", r.columns},
          {"message", r.message}};
}

SweepRow sweep_row_from_json(const json& j) {
  SweepRow r;
  r.index = j.at("point").get<std::size_t>();
  r.values = j.at("values").get<std::vector<std::string>>();
  r.status = j.at("status").get<std::string>();
  r.exit_code = j.at("exit_code").get<int>();
  r.iterations = j.at("iterations").get<int>();
  r.total_dv_mps = j.at("total_dv_mps").is_null() ? std::numeric_limits<double>::quiet_NaN()
                                                  : j.at("total_dv_mps").get<double>();
  r.wall_time_s = j.at("wall_time_s").get<double>();
  r.columns = j.at("columns").get<std::vector<std::string>>();
  r.message = j.at("message").get<std::string>();
  return r;
}

void write_sweep_csv(const std::string& path, const SweepSpec& spec,
                     const std::vector<SweepRow>& rows) {
  std::ofstream f(path);
  if (!f) throw Error(fmt::format("cannot write '{}'", path));
  std::string head = "point";
  for (const auto& a : spec.axes) fmt::format_to(std::back_inserter(head), ",{}", csv_field(a));
  head += ",status,exit_code,iterations,total_dv_mps,wall_time_s";
  for (const auto& c : spec.columns) fmt::format_to(std::back_inserter(head), ",{}", csv_field(c));
  f << head << ",message\n";
  for (const auto& r : rows) {
    std::string line = std::to_string(r.index);
    for (const auto& v : r.values) fmt::format_to(std::back_inserter(line), ",{}", csv_field(v));
    line += fmt::format(",{},{},{},{},{:.3f}", csv_field(r.status), r.exit_code, r.iterations,
                        number_text(r.total_dv_mps), r.wall_time_s);
    for (const auto& c : r.columns) fmt::format_to(std::back_inserter(line), ",{}", csv_field(c));
    f << line << "," << csv_field(r.message) << "\n";
  }
  if (!f) throw Error(fmt::format("cannot write '{}'", path));
}

}  // namespace targetkit::io
