/// @file JPL SPK kernel reader (DAF; segment types 2 and 3).
#include "targetkit/ephemeris/spk.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "targetkit/core/error.hpp"

namespace targetkit {

namespace naif {

int id(Body body) {
  switch (body) {
    case Body::Sun:
      return kSun;
    case Body::Earth:
      return kEarth;
    case Body::Moon:
      return kMoon;
  }
  return -1;
}

std::string name(int code) {
  switch (code) {
    case 0:
      return "solar system barycenter";
    case 1:
      return "mercury barycenter";
    case 2:
      return "venus barycenter";
    case 3:
      return "earth-moon barycenter";
    case 4:
      return "mars barycenter";
    case 5:
      return "jupiter barycenter";
    case 6:
      return "saturn barycenter";
    case 7:
      return "uranus barycenter";
    case 8:
      return "neptune barycenter";
    case 9:
      return "pluto barycenter";
    case 10:
      return "sun";
    case 199:
      return "mercury";
    case 299:
      return "venus";
    case 301:
      return "moon";
    case 399:
      return "earth";
    case 499:
      return "mars";
    default:
      return std::to_string(code);
  }
}

}  // namespace naif

namespace {

constexpr std::size_t kRecord = 1024;

/// Bytes of one file with the byte order of its doubles and integers.
struct DafBytes {
  std::vector<unsigned char> bytes;
  bool swap = false;

  [[nodiscard]] double word(std::size_t index) const {  // 0-based double index
    std::uint64_t u = 0;
    std::memcpy(&u, bytes.data() + index * 8, 8);
    if (swap) u = __builtin_bswap64(u);
    double d = 0.0;
    std::memcpy(&d, &u, 8);
    return d;
  }
  [[nodiscard]] std::int32_t int32(std::size_t byte) const {
    std::uint32_t u = 0;
    std::memcpy(&u, bytes.data() + byte, 4);
    if (swap) u = __builtin_bswap32(u);
    std::int32_t i = 0;
    std::memcpy(&i, &u, 4);
    return i;
  }
};

std::string quoted(const std::string& path) { return "spk '" + path + "'"; }

}  // namespace

SpkEphemeris::SpkEphemeris(const std::string& path) : path_(path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    throw InputError(fmt::format("{}: cannot be opened: {}", quoted(path), std::strerror(errno)));
  }
  DafBytes daf;
  daf.bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
  if (daf.bytes.size() < kRecord) {
    throw InputError(
        fmt::format("{}: not a JPL SPK kernel ({} bytes, shorter than a DAF file "
                    "record of 1024 bytes)",
                    quoted(path), daf.bytes.size()));
  }
  const std::string idword(reinterpret_cast<const char*>(daf.bytes.data()), 8);
  if (idword != "DAF/SPK " && idword != "NAIF/DAF") {
    std::string shown;
    for (char c : idword) shown += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    throw InputError(
        fmt::format("{}: not a JPL SPK kernel (the file starts with '{}', expected "
                    "'DAF/SPK')",
                    quoted(path), shown));
  }
  const std::string fmt_word(reinterpret_cast<const char*>(daf.bytes.data()) + 88, 8);
  const bool little_host = std::endian::native == std::endian::little;
  if (fmt_word == "LTL-IEEE") {
    daf.swap = !little_host;
  } else if (fmt_word == "BIG-IEEE") {
    daf.swap = little_host;
  } else {
    // Old NAIF/DAF files carry no format word: take the order that gives ND = 2.
    daf.swap = false;
    if (daf.int32(8) != 2) daf.swap = true;
  }
  const int nd = daf.int32(8), ni = daf.int32(12);
  if (nd != 2 || ni != 6) {
    throw InputError(
        fmt::format("{}: not a JPL SPK kernel (DAF summary format ND = {}, NI = {}; "
                    "an SPK has ND = 2, NI = 6)",
                    quoted(path), nd, ni));
  }
  const int fward = daf.int32(76);
  const std::size_t words = daf.bytes.size() / 8;
  const std::size_t summary_words = static_cast<std::size_t>(nd) + (ni + 1) / 2;
  std::string ifname(reinterpret_cast<const char*>(daf.bytes.data()) + 16, 60);
  ifname.erase(ifname.find_last_not_of(" \0", std::string::npos, 2) + 1);

  int record = fward;
  int guard = 0;
  while (record > 0) {
    if (++guard > 100000 || static_cast<std::size_t>(record) * kRecord > daf.bytes.size()) {
      throw InputError(
          fmt::format("{}: truncated or damaged (summary record {} lies beyond the "
                      "end of the file)",
                      quoted(path), record));
    }
    const std::size_t base = static_cast<std::size_t>(record - 1) * 128;
    const int next = static_cast<int>(daf.word(base));
    const int count = static_cast<int>(daf.word(base + 2));
    if (count < 0 || static_cast<std::size_t>(count) * summary_words + 3 > 128) {
      throw InputError(
          fmt::format("{}: damaged summary record {} ({} summaries)", quoted(path), record, count));
    }
    const std::size_t names = static_cast<std::size_t>(record) * kRecord;  // next record
    for (int k = 0; k < count; ++k) {
      const std::size_t w = base + 3 + static_cast<std::size_t>(k) * summary_words;
      SpkSegment s;
      s.start_tdb_s = daf.word(w);
      s.end_tdb_s = daf.word(w + 1);
      const std::size_t ib = (w + 2) * 8;
      s.target = daf.int32(ib);
      s.center = daf.int32(ib + 4);
      s.frame = daf.int32(ib + 8);
      s.type = daf.int32(ib + 12);
      const std::int32_t a0 = daf.int32(ib + 16), a1 = daf.int32(ib + 20);
      if (names + kRecord <= daf.bytes.size()) {
        const std::size_t nc = summary_words * 8;
        s.name.assign(reinterpret_cast<const char*>(daf.bytes.data()) + names +
                          static_cast<std::size_t>(k) * nc,
                      nc);
        s.name.erase(s.name.find_last_not_of(" \0", std::string::npos, 2) + 1);
      }
      if (a0 < 1 || a1 < a0 || static_cast<std::size_t>(a1) > words) {
        throw InputError(
            fmt::format("{}: truncated or damaged (segment {} wrt {} addresses "
                        "{}..{}, the file holds {} words)",
                        quoted(path), s.target, s.center, a0, a1, words));
      }
      if (s.type == 2 || s.type == 3) {
        const std::size_t end = static_cast<std::size_t>(a1) - 1;  // 0-based last word
        s.init_s = daf.word(end - 3);
        s.interval_s = daf.word(end - 2);
        s.record_size = static_cast<int>(daf.word(end - 1));
        s.records = static_cast<int>(daf.word(end));
        const int comps = s.type == 2 ? 3 : 6;
        s.coefficients = (s.record_size - 2) / comps;
        const std::size_t len = static_cast<std::size_t>(s.record_size) * s.records;
        if (!(s.interval_s > 0.0) || s.records < 1 || s.coefficients < 1 ||
            s.record_size != 2 + comps * s.coefficients ||
            len + 4 != static_cast<std::size_t>(a1) - static_cast<std::size_t>(a0) + 1) {
          throw InputError(fmt::format(
              "{}: damaged type {} segment {} wrt {} (record size {}, "
              "{} records, {} words)",
              quoted(path), s.type, s.target, s.center, s.record_size, s.records, a1 - a0 + 1));
        }
        s.data_offset = data_.size();
        data_.reserve(data_.size() + len);
        for (std::size_t i = 0; i < len; ++i) data_.push_back(daf.word(a0 - 1 + i));
      }
      segments_.push_back(std::move(s));
    }
    record = next;
  }
  if (segments_.empty())
    throw InputError(fmt::format("{}: the kernel holds no segment", quoted(path)));
  name_ = fmt::format("JPL SPK {} ({})", path, ifname.empty() ? "no internal name" : ifname);
}

const SpkSegment* SpkEphemeris::find(int body, double t, bool& known) const {
  known = false;
  for (auto it = segments_.rbegin(); it != segments_.rend(); ++it) {  // later segments first
    if (it->target != body) continue;
    known = true;
    if (t >= it->start_tdb_s && t <= it->end_tdb_s) return &*it;
  }
  return nullptr;
}

Vec6 SpkEphemeris::evaluate(const SpkSegment& s, double t) const {
  if (s.type != 2 && s.type != 3)
    throw InputError(
        fmt::format("{}: segment {} of {} wrt {} has SPK type {}; only types 2 and 3 "
                    "are supported",
                    quoted(path_), s.name, s.target, s.center, s.type));
  if (s.frame != 1)
    throw InputError(
        fmt::format("{}: segment {} of {} wrt {} is in frame {}; only J2000 (1) is "
                    "supported",
                    quoted(path_), s.name, s.target, s.center, s.frame));
  int i = static_cast<int>(std::floor((t - s.init_s) / s.interval_s));
  i = std::clamp(i, 0, s.records - 1);
  const double* rec = data_.data() + s.data_offset + static_cast<std::size_t>(i) * s.record_size;
  const double mid = rec[0], radius = rec[1];
  const double x = (t - mid) / radius;
  const int n = s.coefficients;
  Vec6 out = Vec6::Zero();
  const int comps = s.type == 2 ? 3 : 6;
  for (int c = 0; c < comps; ++c) {
    const double* cf = rec + 2 + static_cast<std::ptrdiff_t>(c) * n;
    // sum c_k T_k(x) and its derivative, by the three-term recurrences.
    double t0 = 1.0, t1 = x, d0 = 0.0, d1 = 1.0;
    double value = cf[0], deriv = 0.0;
    if (n > 1) {
      value += cf[1] * t1;
      deriv += cf[1] * d1;
    }
    for (int k = 2; k < n; ++k) {
      const double t2 = 2.0 * x * t1 - t0;
      const double d2 = 2.0 * t1 + 2.0 * x * d1 - d0;
      value += cf[k] * t2;
      deriv += cf[k] * d2;
      t0 = t1;
      t1 = t2;
      d0 = d1;
      d1 = d2;
    }
    out[c] = value;
    if (comps == 3) out[c + 3] = deriv / radius;
  }
  return out;  // km, km/s
}

Vec6 SpkEphemeris::state_naif(int target, int center, double t) const {
  if (!std::isfinite(t)) throw InputError(quoted(path_) + ": epoch is not finite");
  if (target == center) return Vec6::Zero();
  constexpr int kDepth = 12;
  struct Chain {
    std::array<int, kDepth> body{};
    std::array<Vec6, kDepth> to_body{};  // state of the start body relative to body[k], km
    int size = 0;
  };
  auto build = [&](int start, Chain& ch) {
    ch.body[0] = start;
    ch.to_body[0] = Vec6::Zero();
    ch.size = 1;
    int b = start;
    while (ch.size < kDepth) {
      bool known = false;
      const SpkSegment* s = find(b, t, known);
      if (!s) {
        if (known) {
          double lo = 1e300, hi = -1e300;
          for (const auto& g : segments_)
            if (g.target == b) {
              lo = std::min(lo, g.start_tdb_s);
              hi = std::max(hi, g.end_tdb_s);
            }
          throw InputError(fmt::format(
              "{}: epoch {:.3f} s TDB past J2000 is outside the kernel's coverage of {} ({}), "
              "[{:.3f}, {:.3f}] s (days {:.3f} to {:.3f} from J2000)",
              quoted(path_), t, naif::name(b), b, lo, hi, lo / 86400.0, hi / 86400.0));
        }
        return;  // b is a root (e.g. the solar-system barycentre)
      }
      ch.to_body[ch.size] = ch.to_body[ch.size - 1] + evaluate(*s, t);
      ch.body[ch.size] = s->center;
      ++ch.size;
      b = s->center;
    }
  };
  auto in_kernel = [&](int b) {
    for (const auto& g : segments_)
      if (g.target == b || g.center == b) return true;
    return false;
  };
  for (int b : {target, center}) {
    if (!in_kernel(b)) {
      std::string held;
      for (const auto& g : segments_) {
        const std::string e = fmt::format("{} wrt {}", g.target, g.center);
        if (held.find(e) == std::string::npos) held += (held.empty() ? "" : ", ") + e;
      }
      throw InputError(fmt::format("{}: body {} ({}) is not in the kernel (it holds {})",
                                   quoted(path_), naif::name(b), b, held));
    }
  }
  Chain a, c;
  build(target, a);
  build(center, c);
  for (int i = 0; i < a.size; ++i)
    for (int j = 0; j < c.size; ++j)
      if (a.body[i] == c.body[j]) return (a.to_body[i] - c.to_body[j]) * 1000.0;
  throw InputError(fmt::format("{}: no chain of segments connects {} ({}) and {} ({})",
                               quoted(path_), naif::name(target), target, naif::name(center),
                               center));
}

Vec6 SpkEphemeris::state(Body target, Body center, const Epoch& epoch) const {
  return state_naif(naif::id(target), naif::id(center), epoch.tdb_seconds());
}

}  // namespace targetkit
