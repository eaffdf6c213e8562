#pragma once
// An independent checker of the CCSDS OEM KVN keyword rules (CCSDS 502.0-B-3 section 5),
// written separately from io/oem.cpp so that a file our reader accepts is also checked against
// the standard's rules as written there: the version line first; CREATION_DATE and ORIGINATOR in
// the header; per segment META_START, the mandatory META keywords in the standard's order,
// META_STOP; ephemeris lines of an epoch and 6 (or 9) numbers; epochs increasing within a
// segment and inside START_TIME..STOP_TIME; units km and km/s (the velocities agree with the
// positions' differences, and magnitudes are those of km and km/s, not m and m/s). Returns the
// list of violations, each naming the line; empty for a valid file.
#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace oem_check {

inline double seconds_of(const std::string& epoch) {
  // YYYY-MM-DDThh:mm:ss.f -> seconds since 2000-01-01 (days from a civil-date formula; enough
  // to order epochs and to difference close ones).
  int y = std::stoi(epoch.substr(0, 4)), m = std::stoi(epoch.substr(5, 2)),
      d = std::stoi(epoch.substr(8, 2));
  const double hh = std::stod(epoch.substr(11, 2)), mm = std::stod(epoch.substr(14, 2)),
               ss = std::stod(epoch.substr(17));
  y -= m <= 2;
  const long era = (y >= 0 ? y : y - 399) / 400;
  const long yoe = y - era * 400;
  const long doy = (153 * (m + (m > 2 ? -3 : 9)) + 2) / 5 + d - 1;
  const long doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  const long days = era * 146097 + doe - 730425;  // 2000-01-01 = day 0
  return days * 86400.0 + hh * 3600.0 + mm * 60.0 + ss;
}

inline std::vector<std::string> check(const std::string& text) {
  std::vector<std::string> bad;
  std::vector<std::pair<int, std::string>> lines;
  {
    std::istringstream in(text);
    std::string l;
    int n = 0;
    while (std::getline(in, l)) {
      ++n;
      const auto b = l.find_first_not_of(" \t\r");
      if (b == std::string::npos) continue;
      const auto e = l.find_last_not_of(" \t\r");
      lines.emplace_back(n, l.substr(b, e - b + 1));
    }
  }
  const std::regex kv(R"(^([A-Z_]+)\s*=\s*(.+)$)");
  const std::regex epoch_re(R"(^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}(\.\d+)?$)");
  const std::regex num_re(R"(^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$)");
  std::size_t i = 0;
  auto say = [&](int line, const std::string& what) {
    bad.push_back("line " + std::to_string(line) + ": " + what);
  };
  auto key_is = [&](const std::string& key, std::string* value) {
    if (i >= lines.size()) return false;
    std::smatch m;
    if (!std::regex_match(lines[i].second, m, kv) || m[1] != key) return false;
    if (value) *value = m[2];
    return true;
  };
  auto need = [&](const std::string& key) {
    std::string v;
    if (!key_is(key, &v)) {
      say(i < lines.size() ? lines[i].first : -1, "mandatory keyword " + key + " missing here");
      return std::string();
    }
    ++i;
    return v;
  };
  auto comments = [&] {
    while (i < lines.size() && lines[i].second.rfind("COMMENT", 0) == 0) ++i;
  };
  if (need("CCSDS_OEM_VERS") != "2.0") say(1, "CCSDS_OEM_VERS must be 2.0 and come first");
  comments();
  const std::string created = need("CREATION_DATE");
  if (!std::regex_match(created, epoch_re)) say(lines[i - 1].first, "CREATION_DATE not an epoch");
  if (need("ORIGINATOR").empty()) say(lines[i - 1].first, "ORIGINATOR empty");
  int segments = 0;
  while (i < lines.size()) {
    if (lines[i].second != "META_START") {
      say(lines[i].first, "expected META_START");
      return bad;
    }
    ++segments;
    ++i;
    comments();
    need("OBJECT_NAME");
    need("OBJECT_ID");
    const std::string center = need("CENTER_NAME");
    const std::string frame = need("REF_FRAME");
    static const std::vector<std::string> kFrames = {
        "EME2000", "GCRF", "ICRF", "ITRF2000", "ITRF-93", "ITRF-97", "MCI", "TDR", "TEME", "TOD"};
    if (std::find(kFrames.begin(), kFrames.end(), frame) == kFrames.end())
      say(lines[i - 1].first, "REF_FRAME '" + frame + "' not a standard value");
    const std::string ts = need("TIME_SYSTEM");
    static const std::vector<std::string> kScales = {"GMST", "GPS", "MET", "MRT", "SCLK", "TAI",
                                                     "TCB",  "TDB", "TCG", "TT",  "UT1",  "UTC"};
    if (std::find(kScales.begin(), kScales.end(), ts) == kScales.end())
      say(lines[i - 1].first, "TIME_SYSTEM '" + ts + "' not a standard value");
    const std::string start = need("START_TIME");
    std::string v;
    if (key_is("USEABLE_START_TIME", &v)) ++i;
    if (key_is("USEABLE_STOP_TIME", &v)) ++i;
    const std::string stop = need("STOP_TIME");
    for (const auto& e : {start, stop})
      if (!std::regex_match(e, epoch_re)) say(lines[i - 1].first, "START/STOP_TIME malformed");
    if (i >= lines.size() || lines[i].second != "META_STOP") {
      say(i < lines.size() ? lines[i].first : -1, "expected META_STOP");
      return bad;
    }
    ++i;
    comments();
    int n = 0;
    double last_t = -1e300;
    std::vector<double> prev;
    double first_t = 0.0, final_t = 0.0;
    while (i < lines.size() && lines[i].second != "META_START") {
      const int ln = lines[i].first;
      std::istringstream in(lines[i].second);
      std::vector<std::string> tok;
      for (std::string t; in >> t;) tok.push_back(t);
      ++i;
      if (tok.size() != 7 && tok.size() != 10) {
        say(ln, "ephemeris line needs an epoch and 6 or 9 numbers");
        continue;
      }
      if (!std::regex_match(tok[0], epoch_re)) {
        say(ln, "epoch '" + tok[0] + "' malformed");
        continue;
      }
      std::vector<double> x;
      for (std::size_t k = 1; k < 7; ++k) {
        if (!std::regex_match(tok[k], num_re)) say(ln, "'" + tok[k] + "' is not a number");
        x.push_back(std::stod(tok[k]));
      }
      const double t = seconds_of(tok[0]);
      if (n == 0) first_t = t;
      final_t = t;
      if (!(t > last_t)) say(ln, "epoch does not increase");
      const double r = std::hypot(x[0], x[1], x[2]), vel = std::hypot(x[3], x[4], x[5]);
      if (center == "EARTH" || center == "MOON") {
        if (!(r > 100.0 && r < 1e7)) say(ln, "|r| = " + std::to_string(r) + " is not in km");
        if (!(vel < 50.0)) say(ln, "|v| = " + std::to_string(vel) + " is not in km/s");
      }
      if (!prev.empty()) {
        const double dt = t - last_t;
        double dr = 0.0, vm = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double diff = (x[c] - prev[c]) / dt - 0.5 * (x[c + 3] + prev[c + 3]);
          dr += diff * diff;
          vm += 0.25 * (x[c + 3] + prev[c + 3]) * (x[c + 3] + prev[c + 3]);
        }
        // Only where the velocity changes little over the step (< 5%: the trapezoid rule then
        // holds to a few per cent); metres or a wrong time unit fail by factors of 1000.
        double dv = 0.0;
        for (int c = 3; c < 6; ++c) dv += (x[c] - prev[c]) * (x[c] - prev[c]);
        const bool fine = std::sqrt(dv) < 0.05 * std::sqrt(vm);
        if (fine && std::sqrt(dr) > 0.1 * std::sqrt(vm) + 1e-6)
          say(ln, "velocity does not match the positions' rate of change (km and km/s, s)");
      }
      prev = x;
      last_t = t;
      ++n;
    }
    if (n == 0) say(lines[i - 1].first, "segment without ephemeris lines");
    if (std::regex_match(start, epoch_re) && std::regex_match(stop, epoch_re) && n > 0) {
      if (first_t < seconds_of(start) - 1e-6 || final_t > seconds_of(stop) + 1e-6)
        say(lines[i - 1].first, "ephemeris lines outside START_TIME..STOP_TIME");
    }
  }
  if (segments == 0) bad.emplace_back("no segment");
  return bad;
}

}  // namespace oem_check
