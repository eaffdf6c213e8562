#pragma once
/// @file result.json and trajectory.csv writers (formats in docs/results.md).
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "targetkit/core/result.hpp"
#include "targetkit/core/state_history.hpp"

namespace targetkit::io {

/// What the writer needs to know besides the solver's result.
struct ResultMeta {
  std::string scenario_name;
  std::string scenario_path;
  std::string problem;   ///< problem kind
  Epoch scenario_epoch;  ///< the scenario's epoch (start_s counts from it)
  double wall_time_s = 0.0;
  std::vector<std::string> overrides;  ///< the --set arguments, in order
  std::string scenario_sha256;         ///< sha256_hex of the scenario text (before --set)
};

/// SHA-256 (FIPS 180-4) of `bytes` as 64 lowercase hexadecimal digits (OpenSSL's libcrypto).
std::string sha256_hex(std::string_view bytes);

/// Builds the result.json document. Non-finite numbers are written as null and each is listed
/// in "warnings" with its JSON path, so no NaN or infinity ever reaches a file.
nlohmann::json result_to_json(const SolveResult& result, const ResultMeta& meta,
                              const nlohmann::json& block);

/// Replaces every non-finite number in `doc` by null; returns the JSON paths replaced.
std::vector<std::string> sanitize_non_finite(nlohmann::json& doc);

/// Writes DIR/result.json and DIR/trajectory.csv (creating DIR).
/// A non-finite trajectory value is written as an empty field and reported in the returned
/// warnings. @throws Error if the files cannot be written.
/// Creates `dir` and checks that a file can be written there, before any solve.
/// @throws InputError naming the directory and the reason.
void check_output_dir(const std::string& dir);

/// Removes what an earlier run, sweep or plot left in `dir` (result.json, trajectory.csv,
/// trajectory.oem, runs.csv, sweep.csv, patch_points.csv, guess_points.csv, *.png and a sweep's
/// points/ directory), so that the directory holds only this run's files. Returns the names
/// removed.
std::vector<std::string> remove_previous_results(const std::string& dir);

std::vector<std::string> write_result_files(const std::string& dir, const nlohmann::json& doc,
                                            const TrajectoryTable& trajectory);

/// Writes DIR/trajectory.oem (CCSDS OEM, io/oem.hpp). Returns false and the reason in `why`
/// when the history cannot be an OEM (e.g. its time runs backwards); nothing is written then.
/// @throws Error if the file cannot be written.
bool write_trajectory_oem(const std::string& dir, const StateHistory& history, std::string& why);

}  // namespace targetkit::io
