#include "targetkit/io/result_writer.hpp"

#include <fmt/format.h>
#include <openssl/evp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <ostream>

#include "targetkit/core/error.hpp"
#include "targetkit/io/oem.hpp"

namespace targetkit::io {

namespace {

nlohmann::json vec_json(const Vec3& v) { return nlohmann::json::array({v.x(), v.y(), v.z()}); }

void sanitize(nlohmann::json& j, const std::string& path, std::vector<std::string>& found) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>())) {
      found.push_back(path);
      j = nullptr;
    }
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      sanitize(j[i], fmt::format("{}[{}]", path, i), found);
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      sanitize(it.value(), path.empty() ? it.key() : path + "." + it.key(), found);
    }
  }
}

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(bytes.data(), bytes.size(), digest, &len, EVP_sha256(), nullptr) != 1) {
    throw Error("sha256: OpenSSL's EVP_Digest failed");
  }
  std::string hex;
  for (unsigned int i = 0; i < len; ++i) hex += fmt::format("{:02x}", digest[i]);
  return hex;
}

std::vector<std::string> sanitize_non_finite(nlohmann::json& doc) {
  std::vector<std::string> found;
  sanitize(doc, "", found);
  return found;
}

nlohmann::json result_to_json(const SolveResult& r, const ResultMeta& meta,
                              const nlohmann::json& block) {
  using nlohmann::json;
  json doc;
  doc["targetkit_version"] = TARGETKIT_VERSION;
  doc["scenario"] = {{"name", meta.scenario_name},
                     {"path", meta.scenario_path},
                     {"sha256", meta.scenario_sha256},
                     {"overrides", meta.overrides},
                     {"epoch", format_epoch(meta.scenario_epoch, TimeScale::TDB, 3)}};
  doc["problem"] = meta.problem;
  doc["status"] = std::string(to_string(r.status));
  doc["message"] = r.message;
  doc["iterations"] = r.iterations;
  doc["wall_time_s"] = meta.wall_time_s;
  json hist = json::array();
  for (const auto& h : r.history) {
    json e = {{"iteration", h.iteration},
              {"constraint_norm", h.constraint_norm},
              {"step_norm", h.step_norm},
              {"note", h.note}};
    for (const auto& [k, v] : h.values) e[k] = v;
    hist.push_back(e);
  }
  doc["history"] = hist;
  json mans = json::array();
  for (const auto& m : r.maneuvers) {
    json e = {{"name", m.name},
              {"start_epoch", format_epoch(m.start_epoch, TimeScale::TDB, 3)},
              {"start_epoch_utc", format_epoch(m.start_epoch, TimeScale::UTC, 3)},
              {"start_s", m.start_s},
              {"duration_s", m.duration_s},
              {"dv_mps", m.dv_mps},
              {"dv_vector", {{"frame", m.dv_frame}, {"values_mps", vec_json(m.dv_vector)}}},
              {"propellant_kg", m.propellant_kg}};
    if (m.dv_vector_vnb) {
      e["dv_vector_vnb"] = {{"frame", "VNB"}, {"values_mps", vec_json(*m.dv_vector_vnb)}};
    }
    mans.push_back(e);
  }
  doc["maneuvers"] = mans;
  doc["total_dv_mps"] = r.total_dv_mps();
  json cons = json::array();
  for (const auto& c : r.constraints) {
    cons.push_back({{"name", c.name},
                    {"kind", c.kind},
                    {"achieved", c.achieved},
                    {"target", c.target},
                    {"tolerance", c.tolerance},
                    {"satisfied", c.satisfied}});
  }
  doc["constraints"] = cons;
  doc[meta.problem] = block;
  const auto bad = sanitize_non_finite(doc);
  json warnings = json::array();
  for (const auto& p : bad)
    warnings.push_back(fmt::format("non-finite value at {} written as null", p));
  doc["warnings"] = warnings;
  return doc;
}

void check_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw InputError(
        fmt::format("--out '{}': cannot create the output directory: {}", dir, ec.message()));
  }
  const std::string probe = dir + "/.targetkit-write-check";
  {
    std::ofstream out(probe);
    if (!out) throw InputError(fmt::format("--out '{}': the directory is not writable", dir));
  }
  std::filesystem::remove(probe, ec);
}

std::vector<std::string> remove_previous_results(const std::string& dir) {
  // What a run or `targetkit plot` writes: the result files, the Monte Carlo table, figures.
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    const bool ours = name == "result.json" || name == "trajectory.csv" ||
                      name == "trajectory.oem" || name == "runs.csv" || name == "sweep.csv" ||
                      name == "patch_points.csv" || name == "guess_points.csv" ||
                      entry.path().extension() == ".png";
    if (ours && std::filesystem::remove(entry.path(), ec)) removed.push_back(name);
  }
  // A sweep's per-point results.
  const auto points = std::filesystem::path(dir) / "points";
  if (std::filesystem::is_directory(points, ec) && std::filesystem::remove_all(points, ec) > 0) {
    removed.emplace_back("points/");
  }
  std::sort(removed.begin(), removed.end());
  return removed;
}

namespace {

/// Writes `path` whole or not at all: the text goes to a temporary file in the same directory,
/// which is renamed over `path` only once it is complete and flushed. `render` may throw (e.g.
/// invalid UTF-8 in a string of the JSON document); then nothing is left behind.
void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& render) {
  const std::string tmp = path + ".tmp";
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw Error(fmt::format("cannot write '{}'", path));
      render(out);
      out.flush();
      if (!out) throw Error(fmt::format("cannot write '{}'", path));
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw Error(fmt::format("cannot write '{}': {}", path, ec.message()));
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

}  // namespace

std::vector<std::string> write_result_files(const std::string& dir, const nlohmann::json& doc,
                                            const TrajectoryTable& traj) {
  std::vector<std::string> warnings;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("cannot create output directory '{}': {}", dir, ec.message()));
  // Render the JSON first: an unrepresentable document throws before any file is touched.
  std::string json_text;
  try {
    json_text = doc.dump(2) + "\n";
  } catch (const nlohmann::json::exception& e) {
    throw Error(fmt::format("cannot write '{}/result.json': {}", dir, e.what()));
  }
  write_file_atomically(dir + "/result.json", [&](std::ostream& out) { out << json_text; });
  std::size_t bad = 0;
  write_file_atomically(dir + "/trajectory.csv", [&](std::ostream& csv) {
    for (std::size_t i = 0; i < traj.columns.size(); ++i) csv << (i ? "," : "") << traj.columns[i];
    csv << "\n";
    for (const auto& row : traj.rows) {
      for (std::size_t i = 0; i < row.size(); ++i) {
        if (i) csv << ',';
        if (std::isfinite(row[i])) {
          csv << fmt::format("{:.15g}", row[i]);
        } else {
          ++bad;
        }
      }
      csv << "\n";
    }
  });
  if (bad)
    warnings.push_back(fmt::format("{} non-finite trajectory values written as empty fields", bad));
  return warnings;
}

bool write_trajectory_oem(const std::string& dir, const StateHistory& history, std::string& why) {
  std::string text;
  try {
    text = format_oem(history);
  } catch (const InputError& e) {
    why = e.what();
    return false;
  }
  std::ofstream out(dir + "/trajectory.oem");
  if (!out) throw Error(fmt::format("cannot write '{}/trajectory.oem'", dir));
  out << text;
  return true;
}

}  // namespace targetkit::io
