#include "targetkit/io/patch_point_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"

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

// The columns of the format: numbers (time, state, outgoing velocity, burn duration, angles,
// direction), flags (maneuver, whole arc, velocity design) and text (name, engine, axes).
enum class Kind { Number, Flag, Text };
struct Column {
  std::string name;
  Kind kind;
  int slot;
};
constexpr int kNumbers = 17, kFlags = 3, kTexts = 3;
// Slots in the number, flag and text arrays of a row.
constexpr int kT = 0, kPos = 1, kVel = 4, kVout = 7, kDuration = 10, kAngles = 11, kDir = 14;
constexpr int kManeuver = 0, kWholeArc = 1, kVelocityDesign = 2;
constexpr int kName = 0, kEngine = 1, kAxes = 2;

std::vector<Column> known_columns(bool nd) {
  const std::string pos = nd ? "_nd" : "_km";
  const std::string vel = nd ? "_nd" : "_kmps";
  const std::string vout = nd ? "_out_nd" : "_out_kmps";
  return {{"name", Kind::Text, kName},
          {nd ? "t_nd" : "t_s", Kind::Number, kT},
          {"x" + pos, Kind::Number, kPos},
          {"y" + pos, Kind::Number, kPos + 1},
          {"z" + pos, Kind::Number, kPos + 2},
          {"vx" + vel, Kind::Number, kVel},
          {"vy" + vel, Kind::Number, kVel + 1},
          {"vz" + vel, Kind::Number, kVel + 2},
          {"vx" + vout, Kind::Number, kVout},
          {"vy" + vout, Kind::Number, kVout + 1},
          {"vz" + vout, Kind::Number, kVout + 2},
          {"maneuver", Kind::Flag, kManeuver},
          {"burn_engine", Kind::Text, kEngine},
          {nd ? "burn_duration_nd" : "burn_duration_s", Kind::Number, kDuration},
          {"burn_whole_arc", Kind::Flag, kWholeArc},
          {"burn_gamma_rad", Kind::Number, kAngles},
          {"burn_alpha_rad", Kind::Number, kAngles + 1},
          {"burn_beta_rad", Kind::Number, kAngles + 2},
          {"burn_ux", Kind::Number, kDir},
          {"burn_uy", Kind::Number, kDir + 1},
          {"burn_uz", Kind::Number, kDir + 2},
          {"burn_axes", Kind::Text, kAxes},
          {"burn_velocity_design", Kind::Flag, kVelocityDesign}};
}

// Name of the column of a number slot (for messages).
std::string number_column(const std::vector<Column>& cols, int slot) {
  for (const auto& c : cols)
    if (c.kind == Kind::Number && c.slot == slot) return c.name;
  return "?";
}

}  // namespace

std::vector<PatchPointRow> parse_patch_point_csv(const std::string& text,
                                                 const std::string& display_name, bool nd) {
  const auto columns = known_columns(nd);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<const Column*> column_of_cell;  // header: cell index -> column
  std::vector<PatchPointRow> rows;
  std::array<bool, kNumbers> has_number{};
  auto fail = [&](int ln, const std::string& msg) {
    throw InputError(fmt::format("{}:{}: {}", display_name, ln, msg));
  };
  // A group of three number columns: all or none in the header.
  auto triple_in_header = [&](int slot, const char* what, int ln) {
    const int n = has_number[static_cast<std::size_t>(slot)] +
                  has_number[static_cast<std::size_t>(slot) + 1] +
                  has_number[static_cast<std::size_t>(slot) + 2];
    if (n != 0 && n != 3) fail(ln, fmt::format("give all three {} columns or none", what));
  };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    const auto cells = split_cells(t);
    if (column_of_cell.empty()) {
      for (const auto& c : cells) {
        const Column* col = nullptr;
        for (const auto& k : columns)
          if (k.name == c) col = &k;
        if (!col) {
          std::string list;
          for (const auto& k : columns) list += (list.empty() ? "" : ", ") + k.name;
          fail(line_no, fmt::format("unknown column '{}' (the columns are {}{})", c, list,
                                    nd ? "; this model is nondimensional" : ""));
        }
        for (const Column* seen : column_of_cell)
          if (seen == col) fail(line_no, fmt::format("column '{}' appears twice", c));
        if (col->kind == Kind::Number) has_number[static_cast<std::size_t>(col->slot)] = true;
        column_of_cell.push_back(col);
      }
      for (int s = kT; s < kVout; ++s) {
        if (!has_number[static_cast<std::size_t>(s)])
          fail(line_no, fmt::format("column '{}' is missing", number_column(columns, s)));
      }
      triple_in_header(kVout, "outgoing-velocity", line_no);
      triple_in_header(kAngles, "burn angle", line_no);
      triple_in_header(kDir, "burn direction", line_no);
      continue;
    }
    if (cells.size() != column_of_cell.size())
      fail(line_no,
           fmt::format("{} cells where the header has {}", cells.size(), column_of_cell.size()));
    PatchPointRow row;
    row.line = line_no;
    std::array<double, kNumbers> v{};
    std::array<bool, kNumbers> given{};
    std::array<bool, kFlags> flag{}, flag_given{};
    std::array<std::string, kTexts> text_cell{};
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const Column& col = *column_of_cell[i];
      const std::string& c = cells[i];
      const auto slot = static_cast<std::size_t>(col.slot);
      if (col.kind == Kind::Text) {
        text_cell[slot] = c;
      } else if (col.kind == Kind::Flag) {
        if (c == "1" || c == "true") {
          flag[slot] = true;
        } else if (!(c == "0" || c == "false" || c.empty())) {
          fail(line_no,
               fmt::format("column '{}': expected 0/1 or true/false, found '{}'", col.name, c));
        }
        flag_given[slot] = !c.empty();
      } else {
        // Only the time and the state are required in every row.
        if (c.empty() && col.slot >= kVout) continue;
        double x = 0.0;
        const auto res = std::from_chars(c.data(), c.data() + c.size(), x);
        if (c.empty() || res.ec != std::errc() || res.ptr != c.data() + c.size() ||
            !std::isfinite(x))
          fail(line_no,
               fmt::format("column '{}': expected a finite number, found '{}'", col.name, c));
        v[slot] = x;
        given[slot] = true;
      }
    }
    auto triple = [&](int slot, const char* what) -> std::optional<Vec3> {
      const auto s0 = static_cast<std::size_t>(slot);
      const int n = given[s0] + given[s0 + 1] + given[s0 + 2];
      if (n != 0 && n != 3)
        fail(line_no,
             fmt::format("give all three {} cells of the row or leave all three empty", what));
      if (n == 0) return std::nullopt;
      return Vec3(v[s0], v[s0 + 1], v[s0 + 2]);
    };
    row.name = text_cell[kName];
    row.t = v[kT];
    row.position = Vec3(v[kPos], v[kPos + 1], v[kPos + 2]);
    row.velocity = Vec3(v[kVel], v[kVel + 1], v[kVel + 2]);
    row.maneuver = flag[kManeuver];
    row.velocity_out = triple(kVout, "outgoing-velocity");
    const auto angles = triple(kAngles, "burn angle");
    const auto direction = triple(kDir, "burn direction");
    if (!rows.empty() && !(row.t > rows.back().t))
      fail(line_no, fmt::format("time {} does not increase (the previous row, line {}, is at {})",
                                row.t, rows.back().line, rows.back().t));
    if (row.velocity_out && !row.maneuver)
      fail(line_no,
           "an outgoing velocity is given but the row is not a maneuver (maneuver 1, or leave the "
           "outgoing-velocity cells empty)");
    if (!text_cell[kEngine].empty()) {
      BurnRow b;
      b.engine = text_cell[kEngine];
      b.whole_arc = flag[kWholeArc];
      b.velocity_design = flag[kVelocityDesign];
      b.axes = text_cell[kAxes];
      b.angles = angles;
      b.direction = direction;
      if (given[kDuration]) b.duration = v[kDuration];
      if (b.angles.has_value() == b.direction.has_value())
        fail(line_no, "a burn needs either the three burn angles or the three direction cells");
      if (b.whole_arc == b.duration.has_value())
        fail(line_no, fmt::format("a burn needs a duration ({}) or burn_whole_arc 1, not both",
                                  number_column(columns, kDuration)));
      if (b.duration && !(*b.duration > 0.0))
        fail(line_no, fmt::format("column '{}': the burn duration must be > 0, found {}",
                                  number_column(columns, kDuration), *b.duration));
      row.burn = std::move(b);
    } else if (angles || direction || given[kDuration] || flag_given[kWholeArc] ||
               flag_given[kVelocityDesign] || !text_cell[kAxes].empty()) {
      fail(line_no, "burn cells are given but burn_engine is empty");
    }
    rows.push_back(std::move(row));
  }
  if (column_of_cell.empty()) throw InputError(fmt::format("{}: no header row", display_name));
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
  bool burns = false;
  for (const auto& r : rows) burns = burns || r.burn.has_value();
  const auto cols = known_columns(nd);
  std::string header;
  for (const auto& c : cols) {
    if (!burns && c.name.rfind("burn_", 0) == 0) continue;
    header += (header.empty() ? "" : ",") + c.name;
  }
  out += header + "\n";
  auto num = [](double x) { return fmt::format(",{:.17g}", x); };
  auto triple = [&](const std::optional<Vec3>& t) {
    std::string s;
    for (int k = 0; k < 3; ++k) s += t ? num((*t)[k]) : ",";
    return s;
  };
  for (const auto& r : rows) {
    out += r.name + num(r.t);
    for (int k = 0; k < 3; ++k) out += num(r.position[k]);
    for (int k = 0; k < 3; ++k) out += num(r.velocity[k]);
    // The outgoing velocity only where it may differ (a maneuver); empty cells elsewhere.
    out += triple(r.maneuver ? r.velocity_out : std::nullopt);
    out += r.maneuver ? ",1" : ",0";
    if (burns) {
      if (r.burn) {
        const BurnRow& b = *r.burn;
        out += "," + b.engine + (b.duration ? num(*b.duration) : ",") + (b.whole_arc ? ",1" : ",0");
        out += triple(b.angles) + triple(b.direction) + "," + b.axes +
               (b.velocity_design ? ",1" : ",0");
      } else {
        out += ",,,,,,,,,,,";
      }
    }
    out += "\n";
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

std::vector<PatchPointRow> oem_patch_point_rows(const StateHistory& history,
                                                const std::string& center, const Epoch& t0,
                                                int count, const std::string& source) {
  const auto upper = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    return s;
  };
  std::vector<PatchPointRow> all;
  for (std::size_t si = 0; si < history.segments.size(); ++si) {
    const auto& seg = history.segments[si];
    if (upper(seg.center_name) != upper(center)) {
      throw InputError(fmt::format(
          "{}: segment {} is centred on {}, the model on {} (states are used as they are, not "
          "re-centred)",
          source, si + 1, seg.center_name, upper(center)));
    }
    try {
      if (parse_frame(seg.ref_frame) != FrameId::Icrf) throw InputError("");
    } catch (const InputError&) {
      throw InputError(
          fmt::format("{}: segment {} has REF_FRAME {}; patch points need inertial "
                      "axes (ICRF, EME2000, J2000, GCRF)",
                      source, si + 1, seg.ref_frame));
    }
    for (std::size_t k = 0; k < seg.samples.size(); ++k) {
      const auto& smp = seg.samples[k];
      const double t = smp.epoch.tdb_seconds() - t0.tdb_seconds();
      const Vec3 r = smp.state.head<3>() / 1000.0, v = smp.state.tail<3>() / 1000.0;
      if (k == 0 && !all.empty() && all.back().t < t) {
        // A segment that starts after the previous one ended: trajectory.oem's form of an
        // impulsive maneuver (the state after the impulse is not written). The previous
        // segment's last state is the maneuver point; its v⁺ guess is this segment's first
        // velocity (Level I then finds v⁺).
        all.back().maneuver = true;
        all.back().velocity_out = v;
      }
      if (k == 0 && !all.empty() && all.back().t == t) {
        // A segment boundary at one epoch: the maneuver's before and after states.
        auto& prev = all.back();
        if ((prev.position - r).norm() > 1e-6) {
          throw InputError(
              fmt::format("{}: segments {} and {} meet at one epoch {:.17g} s but {:.6g} km apart",
                          source, si, si + 1, t, (prev.position - r).norm()));
        }
        if ((prev.velocity - v).norm() > 1e-12) {
          prev.maneuver = true;
          prev.velocity_out = v;
        }
        continue;
      }
      PatchPointRow row;
      row.line = static_cast<int>(all.size()) + 1;  // the row's sample number
      row.t = t;
      row.position = r;
      row.velocity = v;
      all.push_back(row);
    }
  }
  if (all.size() < 2) {
    throw InputError(
        fmt::format("{}: {} state(s) after joining the segments; patch points need "
                    "at least two",
                    source, all.size()));
  }
  if (count <= 0 || static_cast<std::size_t>(count) >= all.size()) return all;
  std::vector<std::size_t> keep;
  keep.reserve(static_cast<std::size_t>(count) + all.size());
  for (int i = 0; i < count; ++i) {
    keep.push_back(static_cast<std::size_t>(
        std::lround(static_cast<double>(i) * static_cast<double>(all.size() - 1) / (count - 1))));
  }
  for (std::size_t i = 0; i < all.size(); ++i)
    if (all[i].maneuver) keep.push_back(i);
  std::sort(keep.begin(), keep.end());
  keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
  std::vector<PatchPointRow> out;
  out.reserve(keep.size());
  for (const auto i : keep) out.push_back(all[i]);
  return out;
}

}  // namespace targetkit::io
