#pragma once
/// @file CCSDS Orbit Ephemeris Message (OEM) in KVN form, CCSDS 502.0-B-3: written as
/// trajectory.oem (docs/results.md) and read back as a StateHistory. Rendering and parsing only:
/// the states arrive in the frame they are written in.
#include <string>
#include <string_view>

#include "targetkit/core/state_history.hpp"

namespace targetkit::io {

/// Digits written: seconds of epochs (microseconds) and significant digits of km, km/s values
/// (15: a value read back into m, m/s and written again gives the same digits).
inline constexpr int kOemEpochDecimals = 6;
inline constexpr int kOemSignificantDigits = 15;

/// Renders `history` as an OEM (CCSDS_OEM_VERS = 2.0): header (comments, CREATION_DATE =
/// `creation_date_utc` or the current UTC time when empty, ORIGINATOR), then per segment a
/// META block (OBJECT_NAME, OBJECT_ID, CENTER_NAME, REF_FRAME, TIME_SYSTEM, START_TIME,
/// USEABLE_START_TIME / USEABLE_STOP_TIME when set, STOP_TIME), the segment's comments and one
/// line per sample: epoch in the segment's time scale, position [km], velocity [km/s].
/// @throws InputError when a segment is empty, its epochs (as written, to the microsecond) do
/// not increase, a value is not finite, or a keyword value is empty or holds a line break.
std::string format_oem(const StateHistory& history, const std::string& creation_date_utc = "");

/// Writes format_oem(history) to `path`. @throws Error when the file cannot be written.
void write_oem(const std::string& path, const StateHistory& history);

/// Parses an OEM (KVN, versions 1.0 to 3.0): header, segments with their META keywords,
/// comments and ephemeris lines (epoch, position [km], velocity [km/s], optional acceleration
/// [km/s^2], which is ignored); covariance sections are skipped. Epochs are calendar
/// (YYYY-MM-DDThh:mm:ss[.f]) or day-of-year (YYYY-DDDThh:mm:ss[.f]) in the segment's
/// TIME_SYSTEM (UTC, TAI, TT, TDB). States are returned in m and m/s.
/// @throws InputError naming `source` and the line for a missing or misplaced mandatory keyword,
/// an unknown keyword, a malformed epoch or number, an unsupported time system, epochs that do
/// not increase or fall outside START_TIME..STOP_TIME.
StateHistory parse_oem(std::string_view text, const std::string& source = "OEM");

/// Reads and parses the file at `path`. @throws InputError when it cannot be read, or as
/// parse_oem.
StateHistory read_oem(const std::string& path);

}  // namespace targetkit::io
