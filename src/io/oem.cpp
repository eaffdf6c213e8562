/// @file CCSDS OEM (KVN) writer and reader.
#include "targetkit/io/oem.hpp"

#include <fmt/format.h>

#include <cctype>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

#include "targetkit/core/error.hpp"

namespace targetkit::io {

namespace {

/// Epoch as an OEM writes it: the calendar form without the scale suffix.
std::string oem_epoch(const Epoch& e, TimeScale scale) {
  std::string s = format_epoch(e, scale, kOemEpochDecimals);
  return s.substr(0, s.find(' '));
}

void check_value(const std::string& key, const std::string& value) {
  if (value.empty()) throw InputError(fmt::format("OEM: {} must not be empty", key));
  if (value.find_first_of("\r\n") != std::string::npos)
    throw InputError(fmt::format("OEM: {} must be one line, got '{}'", key, value));
}

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string km(double metres) {
  return fmt::format("{: .{}e}", metres / 1000.0, kOemSignificantDigits - 1);
}

}  // namespace

std::string format_oem(const StateHistory& h, const std::string& creation_date_utc) {
  std::string out = "CCSDS_OEM_VERS = 2.0\n";
  auto it = std::back_inserter(out);
  for (const auto& c : h.comments) fmt::format_to(it, "COMMENT {}\n", c);
  fmt::format_to(it, "CREATION_DATE = {}\n",
                 (creation_date_utc.empty() ? utc_now() : creation_date_utc));
  check_value("ORIGINATOR", h.originator);
  fmt::format_to(it, "ORIGINATOR = {}\n", h.originator);
  if (h.segments.empty()) throw InputError("OEM: the trajectory has no samples (no segment)");
  for (std::size_t k = 0; k < h.segments.size(); ++k) {
    const StateSegment& s = h.segments[k];
    if (s.samples.empty()) throw InputError(fmt::format("OEM: segment {} has no samples", k + 1));
    check_value("OBJECT_NAME", s.object_name);
    check_value("OBJECT_ID", s.object_id);
    check_value("CENTER_NAME", s.center_name);
    check_value("REF_FRAME", s.ref_frame);
    std::vector<std::string> epochs;
    epochs.reserve(s.samples.size());
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
      if (!s.samples[i].state.allFinite())
        throw InputError(fmt::format("OEM: segment {} sample {} has a non-finite state", k + 1, i));
      epochs.push_back(oem_epoch(s.samples[i].epoch, s.time_scale));
      // Same-width calendar strings order as the epochs they name.
      if (i > 0 && !(epochs[i] > epochs[i - 1]))
        throw InputError(
            fmt::format("OEM: segment {}: epochs must increase, sample {} at {} follows {}", k + 1,
                        i, epochs[i], epochs[i - 1]));
    }
    out += "\nMETA_START\n";
    fmt::format_to(it, "OBJECT_NAME = {}\n", s.object_name);
    fmt::format_to(it, "OBJECT_ID = {}\n", s.object_id);
    fmt::format_to(it, "CENTER_NAME = {}\n", s.center_name);
    fmt::format_to(it, "REF_FRAME = {}\n", s.ref_frame);
    fmt::format_to(it, "TIME_SYSTEM = {}\n", to_string(s.time_scale));
    fmt::format_to(it, "START_TIME = {}\n", epochs.front());
    if (s.useable_start)
      fmt::format_to(it, "USEABLE_START_TIME = {}\n", oem_epoch(*s.useable_start, s.time_scale));
    if (s.useable_stop)
      fmt::format_to(it, "USEABLE_STOP_TIME = {}\n", oem_epoch(*s.useable_stop, s.time_scale));
    fmt::format_to(it, "STOP_TIME = {}\n", epochs.back());
    out += "META_STOP\n\n";
    for (const auto& c : s.comments) fmt::format_to(it, "COMMENT {}\n", c);
    for (std::size_t i = 0; i < s.samples.size(); ++i) {
      const Vec6& x = s.samples[i].state;
      out += epochs[i];
      for (int c = 0; c < 6; ++c) fmt::format_to(it, " {}", km(x[c]));
      out += "\n";
    }
  }
  return out;
}

void write_oem(const std::string& path, const StateHistory& history) {
  const std::string text = format_oem(history);
  std::ofstream f(path);
  if (!f) throw Error(fmt::format("cannot write '{}'", path));
  f << text;
  if (!f) throw Error(fmt::format("writing '{}' failed", path));
}

// ------------------------------------------------------------------------------ reader
namespace {

struct Line {
  int number = 0;
  std::string text;  // trimmed
};

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

class Parser {
 public:
  Parser(std::string_view text, std::string source) : source_(std::move(source)) {
    std::size_t pos = 0;
    int n = 0;
    while (pos <= text.size()) {
      const std::size_t nl = text.find('\n', pos);
      const std::string_view raw =
          text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
      ++n;
      const std::string t = trim(raw);
      if (!t.empty()) lines_.push_back({n, t});
      if (nl == std::string_view::npos) break;
      pos = nl + 1;
    }
  }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", source_, line, what));
  }
  [[noreturn]] void fail_end(const std::string& what) const {
    throw InputError(fmt::format("{}: {} (end of file reached)", source_, what));
  }

  [[nodiscard]] bool done() const { return i_ >= lines_.size(); }
  [[nodiscard]] const Line& peek() const { return lines_[i_]; }
  void next() { ++i_; }

  static bool is_comment(const Line& l) {
    return l.text.rfind("COMMENT", 0) == 0 &&
           (l.text.size() == 7 || std::isspace(static_cast<unsigned char>(l.text[7])));
  }
  static std::string comment_text(const Line& l) {
    return trim(std::string_view(l.text).substr(7));
  }

  /// Splits "KEY = value"; false when the line has no '='.
  static bool key_value(const Line& l, std::string& key, std::string& value) {
    const auto eq = l.text.find('=');
    if (eq == std::string::npos) return false;
    key = trim(std::string_view(l.text).substr(0, eq));
    value = trim(std::string_view(l.text).substr(eq + 1));
    return true;
  }

  void comments(std::vector<std::string>& into) {
    while (!done() && is_comment(peek())) {
      into.push_back(comment_text(peek()));
      next();
    }
  }

  /// The next line must be `key = value`; returns the value.
  std::string expect(const std::string& key) {
    if (done()) fail_end(fmt::format("expected {}", key));
    std::string k, v;
    if (!key_value(peek(), k, v) || k != key)
      fail(peek().number, fmt::format("expected {} = ..., got '{}'", key, peek().text));
    if (v.empty()) fail(peek().number, fmt::format("{} has no value", key));
    next();
    return v;
  }
  /// `key = value` when the next line has that key.
  bool optional(const std::string& key, std::string& value) {
    if (done()) return false;
    std::string k, v;
    if (!key_value(peek(), k, v) || k != key) return false;
    if (v.empty()) fail(peek().number, fmt::format("{} has no value", key));
    value = v;
    next();
    return true;
  }

  [[nodiscard]] Epoch epoch(const std::string& text, TimeScale scale, int line) const {
    // YYYY-MM-DDThh:mm:ss[.d*] or YYYY-DDDThh:mm:ss[.d*], optionally ending in Z.
    std::string t = text;
    if (!t.empty() && t.back() == 'Z') t.pop_back();
    const auto bad = [&](const char* why) -> Epoch {
      fail(line, fmt::format("epoch '{}' is not valid ({}); expected YYYY-MM-DDThh:mm:ss[.fff] "
                             "or YYYY-DDDThh:mm:ss[.fff]",
                             text, why));
    };
    const auto digits = [&](std::size_t from, std::size_t n, int& out) {
      if (from + n > t.size()) return false;
      out = 0;
      for (std::size_t k = from; k < from + n; ++k) {
        if (!std::isdigit(static_cast<unsigned char>(t[k]))) return false;
        out = out * 10 + (t[k] - '0');
      }
      return true;
    };
    int year = 0, month = 0, day = 0, doy = 0, hh = 0, mm = 0, ss = 0;
    if (!digits(0, 4, year) || t.size() < 5 || t[4] != '-') return bad("year");
    std::size_t p = 5;
    const std::size_t tpos = t.find('T');
    if (tpos == 8) {
      if (!digits(5, 3, doy) || doy < 1 || doy > 366) return bad("day of year");
      p = 8;
    } else if (tpos == 10) {
      if (!digits(5, 2, month) || t[7] != '-' || !digits(8, 2, day)) return bad("date");
      if (month < 1 || month > 12 || day < 1 || day > 31) return bad("month or day out of range");
      p = 10;
    } else {
      return bad("no 'T' between date and time");
    }
    if (!digits(p + 1, 2, hh) || t.size() < p + 9 || t[p + 3] != ':' || !digits(p + 4, 2, mm) ||
        t[p + 6] != ':' || !digits(p + 7, 2, ss))
      return bad("time of day");
    if (hh > 23 || mm > 59 || ss > 60) return bad("time of day out of range");
    double frac = 0.0;
    std::size_t q = p + 9;
    if (q < t.size()) {
      if (t[q] != '.' || q + 1 >= t.size()) return bad("seconds");
      double scale10 = 0.1;
      for (std::size_t k = q + 1; k < t.size(); ++k) {
        if (!std::isdigit(static_cast<unsigned char>(t[k]))) return bad("seconds");
        frac += (t[k] - '0') * scale10;
        scale10 *= 0.1;
      }
    }
    if (doy > 0) {
      static const int kDays[12] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
      const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
      if (doy > (leap ? 366 : 365)) return bad("day of year out of range");
      int rest = doy;
      month = 1;
      for (int m = 0; m < 12; ++m) {
        const int len = kDays[m] + (m == 1 && leap ? 1 : 0);
        if (rest <= len) break;
        rest -= len;
        ++month;
      }
      day = rest;
    }
    try {
      return Epoch::from_calendar(year, month, day, hh, mm, ss + frac, scale);
    } catch (const InputError& e) {
      fail(line, fmt::format("epoch '{}': {}", text, e.what()));
    }
  }

  double number(const std::string& tok, int line, const char* what) const {
    double v = 0.0;
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (!tok.empty() && *b == '+') ++b;
    const auto r = std::from_chars(b, e, v);
    if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
      fail(line, fmt::format("{} '{}' is not a finite number", what, tok));
    return v;
  }

  StateHistory parse() {
    StateHistory h;
    h.originator.clear();
    if (done()) fail_end("empty OEM: expected CCSDS_OEM_VERS");
    const std::string ver = expect("CCSDS_OEM_VERS");
    if (ver != "1.0" && ver != "2.0" && ver != "3.0")
      fail(lines_[i_ - 1].number, fmt::format("CCSDS_OEM_VERS '{}' is not 1.0, 2.0 or 3.0", ver));
    comments(h.comments);
    std::string ignored;
    optional("CLASSIFICATION", ignored);
    (void)expect("CREATION_DATE");
    h.originator = expect("ORIGINATOR");
    optional("MESSAGE_ID", ignored);
    if (done()) fail_end("expected META_START: an OEM holds at least one segment");
    while (!done()) h.segments.push_back(segment());
    return h;
  }

  StateSegment segment() {
    StateSegment s;
    s.comments.clear();
    if (peek().text != "META_START")
      fail(peek().number, fmt::format("expected META_START, got '{}'", peek().text));
    next();
    std::vector<std::string> meta_comments;
    comments(meta_comments);
    s.object_name = expect("OBJECT_NAME");
    s.object_id = expect("OBJECT_ID");
    s.center_name = expect("CENTER_NAME");
    s.ref_frame = expect("REF_FRAME");
    std::string v;
    optional("REF_FRAME_EPOCH", v);
    const int ts_line = done() ? 0 : peek().number;
    const std::string ts = expect("TIME_SYSTEM");
    if (ts == "UTC")
      s.time_scale = TimeScale::UTC;
    else if (ts == "TAI")
      s.time_scale = TimeScale::TAI;
    else if (ts == "TT")
      s.time_scale = TimeScale::TT;
    else if (ts == "TDB")
      s.time_scale = TimeScale::TDB;
    else
      fail(ts_line, fmt::format("TIME_SYSTEM '{}' is not supported (UTC, TAI, TT or TDB)", ts));
    const int start_line = done() ? 0 : peek().number;
    const Epoch start = epoch(expect("START_TIME"), s.time_scale, start_line);
    if (!done() && optional("USEABLE_START_TIME", v))
      s.useable_start = epoch(v, s.time_scale, lines_[i_ - 1].number);
    if (!done() && optional("USEABLE_STOP_TIME", v))
      s.useable_stop = epoch(v, s.time_scale, lines_[i_ - 1].number);
    const int stop_line = done() ? 0 : peek().number;
    const Epoch stop = epoch(expect("STOP_TIME"), s.time_scale, stop_line);
    if (stop < start) fail(stop_line, "STOP_TIME is before START_TIME");
    optional("INTERPOLATION", v);
    optional("INTERPOLATION_DEGREE", v);
    if (done()) fail_end("expected META_STOP");
    if (peek().text != "META_STOP") {
      std::string k, val;
      if (key_value(peek(), k, val))
        fail(peek().number, fmt::format("keyword {} is not allowed here (expected META_STOP; META "
                                        "keywords go in the order of CCSDS 502.0-B-3 table 5-3)",
                                        k));
      fail(peek().number, fmt::format("expected META_STOP, got '{}'", peek().text));
    }
    next();
    s.comments = meta_comments;
    comments(s.comments);
    while (!done() && peek().text != "META_START") {
      const Line& l = peek();
      if (l.text == "COVARIANCE_START") {
        while (!done() && peek().text != "COVARIANCE_STOP") next();
        if (done()) fail_end("COVARIANCE_START without COVARIANCE_STOP");
        next();
        continue;
      }
      if (is_comment(l)) fail(l.number, "COMMENT is allowed only before the first ephemeris line");
      std::istringstream in(l.text);
      std::vector<std::string> tok;
      for (std::string t; in >> t;) tok.push_back(t);
      if (tok.size() != 7 && tok.size() != 10)
        fail(l.number, fmt::format("an ephemeris line holds an epoch and 6 (or 9) numbers, got {} "
                                   "fields: '{}'",
                                   tok.size(), l.text));
      StateSample smp;
      smp.epoch = epoch(tok[0], s.time_scale, l.number);
      static constexpr const char* kWhat[6] = {"X [km]",       "Y [km]",       "Z [km]",
                                               "X_DOT [km/s]", "Y_DOT [km/s]", "Z_DOT [km/s]"};
      for (int c = 0; c < 6; ++c) smp.state[c] = 1000.0 * number(tok[c + 1], l.number, kWhat[c]);
      for (std::size_t c = 7; c < tok.size(); ++c) (void)number(tok[c], l.number, "acceleration");
      if (!s.samples.empty() && !(smp.epoch > s.samples.back().epoch))
        fail(l.number, fmt::format("epoch {} does not increase within the segment", tok[0]));
      if (smp.epoch < start - 5e-7 || smp.epoch > stop + 5e-7)
        fail(l.number, fmt::format("epoch {} is outside START_TIME..STOP_TIME", tok[0]));
      s.samples.push_back(smp);
      next();
    }
    if (s.samples.empty()) fail(lines_[i_ - 1].number, "the segment has no ephemeris lines");
    return s;
  }

 private:
  std::string source_;
  std::vector<Line> lines_;
  std::size_t i_ = 0;
};

}  // namespace

StateHistory parse_oem(std::string_view text, const std::string& source) {
  return Parser(text, source).parse();
}

StateHistory read_oem(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(fmt::format("OEM '{}': cannot be read", path));
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_oem(ss.str(), path);
}

}  // namespace targetkit::io
