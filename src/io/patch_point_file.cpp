#include "targetkit/io/patch_point_file.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "targetkit/core/error.hpp"

namespace targetkit::io {

namespace {

constexpr std::uintmax_t kMaxFileBytes = 64u << 20;

std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(std::string_view(line).substr(
        start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

// The columns of the format: index into a row's 14 numeric slots, or -1 for `name`.
struct Column {
  std::string name;
  int slot;
};

std::vector<Column> known_columns(bool nd) {
  const std::string pos = nd ? "_nd" : "_km";
  const std::string vel = nd ? "_nd" : "_kmps";
  const std::string vout = nd ? "_out_nd" : "_out_kmps";
  return {{"name", -1},     {nd ? "t_nd" : "t_s", 0}, {"x" + pos, 1},   {"y" + pos, 2},
          {"z" + pos, 3},   {"vx" + vel, 4},          {"vy" + vel, 5},  {"vz" + vel, 6},
          {"vx" + vout, 7}, {"vy" + vout, 8},         {"vz" + vout, 9}, {"maneuver", 10}};
}

}  // namespace

std::vector<PatchPointRow> parse_patch_point_csv(const std::string& text,
                                                 const std::string& display_name, bool nd) {
  const auto columns = known_columns(nd);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  // Header: cell index -> slot.
  std::vector<int> slot_of_cell;
  std::vector<std::string> header;
  std::vector<PatchPointRow> rows;
  auto fail = [&](int ln, const std::string& msg) -> void {
    throw InputError(fmt::format("{}:{}: {}", display_name, ln, msg));
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto cells = split_cells(t);
    if (header.empty()) {
      header = cells;
      std::array<bool, 11> seen{};
      bool has_name = false;
      for (const auto& c : cells) {
        int slot = -2;
        for (const auto& k : columns)
          if (k.name == c) slot = k.slot;
        if (slot == -2) {
          std::string list;
          for (const auto& k : columns) list += (list.empty() ? "" : ", ") + k.name;
          fail(line_no, fmt::format("unknown column '{}' (the columns are {}{})", c, list,
                                    nd ? "; this model is nondimensional" : ""));
        }
        if (slot == -1 ? has_name : seen[static_cast<std::size_t>(slot)])
          fail(line_no, fmt::format("column '{}' appears twice", c));
        (slot == -1 ? has_name : seen[static_cast<std::size_t>(slot)]) = true;
        slot_of_cell.push_back(slot);
      }
      for (int s = 0; s <= 6; ++s) {
        if (!seen[static_cast<std::size_t>(s)])
          fail(line_no, fmt::format("column '{}' is missing",
                                    columns[static_cast<std::size_t>(s + 1)].name));
      }
      const int vout = seen[7] + seen[8] + seen[9];
      if (vout != 0 && vout != 3) fail(line_no, "give all three outgoing-velocity columns or none");
      continue;
    }
    if (cells.size() != header.size())
      fail(line_no, fmt::format("{} cells where the header has {}", cells.size(), header.size()));
    PatchPointRow row;
    row.line = line_no;
    std::array<double, 11> v{};
    std::array<bool, 11> given{};
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const int slot = slot_of_cell[i];
      const std::string& c = cells[i];
      if (slot == -1) {
        row.name = c;
        continue;
      }
      if (slot == 10) {
        if (c == "1" || c == "true") {
          row.maneuver = true;
        } else if (c == "0" || c == "false" || c.empty()) {
          row.maneuver = false;
        } else {
          fail(line_no,
               fmt::format("column 'maneuver': expected 0/1 or true/false, found '{}'", c));
        }
        continue;
      }
      if (slot >= 7 && slot <= 9 && c.empty()) continue;  // no outgoing velocity on this row
      double x = 0.0;
      const auto res = std::from_chars(c.data(), c.data() + c.size(), x);
      if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size() || !std::isfinite(x))
        fail(line_no,
             fmt::format("column '{}': expected a finite number, found '{}'", header[i], c));
      v[static_cast<std::size_t>(slot)] = x;
      given[static_cast<std::size_t>(slot)] = true;
    }
    row.t = v[0];
    row.position = Vec3(v[1], v[2], v[3]);
    row.velocity = Vec3(v[4], v[5], v[6]);
    const int vout = given[7] + given[8] + given[9];
    if (vout != 0 && vout != 3)
      fail(line_no, "give all three outgoing-velocity cells of the row or leave all three empty");
    if (vout == 3) row.velocity_out = Vec3(v[7], v[8], v[9]);
    if (!rows.empty() && !(row.t > rows.back().t))
      fail(line_no, fmt::format("time {} does not increase (the previous row, line {}, is at {})",
                                row.t, rows.back().line, rows.back().t));
    if (row.velocity_out && !row.maneuver)
      fail(line_no,
           "an outgoing velocity is given but the row is not a maneuver (maneuver 1, or leave the "
           "outgoing-velocity cells empty)");
    rows.push_back(std::move(row));
  }
  if (header.empty()) throw InputError(fmt::format("{}: no header row", display_name));
  if (rows.size() < 2)
    throw InputError(
        fmt::format("{}: {} patch point(s); give at least two", display_name, rows.size()));
  return rows;
}

std::vector<PatchPointRow> read_patch_point_csv(const std::string& path, bool nd) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st))
    throw InputError(fmt::format("{}: the patch-point file does not exist", path));
  if (!fs::is_regular_file(st))
    throw InputError(fmt::format("{}: the patch-point file is not a regular file", path));
  const auto size = fs::file_size(path, ec);
  if (ec || size > kMaxFileBytes)
    throw InputError(fmt::format("{}: the patch-point file is larger than 64 MiB", path));
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(fmt::format("{}: cannot read the patch-point file", path));
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_patch_point_csv(ss.str(), path, nd);
}

std::string format_patch_point_csv(const std::vector<PatchPointRow>& rows, bool nd,
                                   const std::vector<std::string>& comments) {
  std::string out;
  for (const auto& c : comments) out += "# " + c + "\n";
  const auto cols = known_columns(nd);
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + cols[i].name;
  out += "\n";
  for (const auto& r : rows) {
    out += fmt::format("{},{:.17g}", r.name, r.t);
    for (int k = 0; k < 3; ++k) out += fmt::format(",{:.17g}", r.position[k]);
    for (int k = 0; k < 3; ++k) out += fmt::format(",{:.17g}", r.velocity[k]);
    // The outgoing velocity only where it may differ (a maneuver); empty cells elsewhere.
    for (int k = 0; k < 3; ++k)
      out += r.velocity_out && r.maneuver ? fmt::format(",{:.17g}", (*r.velocity_out)[k]) : ",";
    out += r.maneuver ? ",1\n" : ",0\n";
  }
  return out;
}

void write_patch_point_csv(const std::string& path, const std::vector<PatchPointRow>& rows, bool nd,
                           const std::vector<std::string>& comments) {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(fmt::format("cannot write '{}'", path));
  f << format_patch_point_csv(rows, nd, comments);
  if (!f) throw Error(fmt::format("cannot write '{}'", path));
}

}  // namespace targetkit::io
