/// @file Writing SPK kernels of type 2 or 3 segments (DAF, little-endian IEEE).
#include "targetkit/ephemeris/spk_writer.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit {

namespace {

constexpr std::size_t kRecord = 1024;
constexpr std::size_t kWordsPerRecord = 128;
// The FTP validation string of a DAF file record (DAF Required Reading, "File record").
constexpr char kFtp[] = "FTPSTR:\r:\n:\r\n:\r\0:\x81:\x10\xce:ENDFTP";

void put_double(std::vector<unsigned char>& b, std::size_t byte, double v) {
  std::uint64_t u = 0;
  std::memcpy(&u, &v, 8);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap64(u);
  std::memcpy(b.data() + byte, &u, 8);
}
void put_int(std::vector<unsigned char>& b, std::size_t byte, std::int32_t v) {
  std::uint32_t u = 0;
  std::memcpy(&u, &v, 4);
  if constexpr (std::endian::native == std::endian::big) u = __builtin_bswap32(u);
  std::memcpy(b.data() + byte, &u, 4);
}
void put_text(std::vector<unsigned char>& b, std::size_t byte, const std::string& s,
              std::size_t width) {
  for (std::size_t i = 0; i < width; ++i) b[byte + i] = i < s.size() ? s[i] : ' ';
}

/// Chebyshev coefficients (first coefficient not halved: f = sum c_k T_k) of the position
/// components [km] (type 2) or position and velocity components [km, km/s] (type 3) over
/// [mid - radius, mid + radius].
void fit_interval(const SpkFitSegment& s, double mid, double radius, std::vector<double>& out) {
  const int n = s.degree + 1;
  const int comps = s.type == 3 ? 6 : 3;
  std::vector<Vec6> f(static_cast<std::size_t>(n));
  std::vector<double> node(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    node[k] = std::cos(constants::kPi * (k + 0.5) / n);
    const Vec6 x = s.state(mid + radius * node[k]);
    if (!x.allFinite())
      throw InputError(
          fmt::format("SPK writer: segment {} wrt {}: the state at {:.3f} s is not "
                      "finite",
                      s.target, s.center, mid + radius * node[k]));
    f[k] = x / 1000.0;
  }
  for (int c = 0; c < comps; ++c)
    for (int j = 0; j < n; ++j) {
      double sum = 0.0;
      for (int k = 0; k < n; ++k) sum += f[k][c] * std::cos(constants::kPi * j * (k + 0.5) / n);
      out.push_back((j == 0 ? 1.0 : 2.0) * sum / n);
    }
}

}  // namespace

void write_spk(const std::string& path, const std::vector<SpkFitSegment>& segments,
               const std::string& internal_name) {
  if (segments.empty()) throw InputError("SPK writer: no segment to write");
  if (segments.size() > 25)
    throw InputError(fmt::format("SPK writer: at most 25 segments (one summary record), got {}",
                                 segments.size()));
  // Layout: record 1 file record, 2 summaries, 3 names, data from record 4.
  std::vector<std::vector<double>> arrays;
  for (const auto& s : segments) {
    if (!(s.end_tdb_s > s.start_tdb_s) || !std::isfinite(s.start_tdb_s) ||
        !std::isfinite(s.end_tdb_s))
      throw InputError(fmt::format("SPK writer: segment {} wrt {}: end must be after start",
                                   s.target, s.center));
    if (!(s.interval_s > 0.0))
      throw InputError(fmt::format("SPK writer: segment {} wrt {}: interval_s must be > 0, got {}",
                                   s.target, s.center, s.interval_s));
    if (s.degree < 1 || s.degree > 30)
      throw InputError(
          fmt::format("SPK writer: segment {} wrt {}: degree must be in [1, 30], got "
                      "{}",
                      s.target, s.center, s.degree));
    if (s.name.size() > 40)
      throw InputError(
          fmt::format("SPK writer: segment name '{}' is longer than 40 characters", s.name));
    if (!s.state) throw InputError("SPK writer: segment without a state function");
    if (s.type != 2 && s.type != 3)
      throw InputError(fmt::format("SPK writer: segment {} wrt {}: type must be 2 or 3, got {}",
                                   s.target, s.center, s.type));
    const int records = static_cast<int>(std::ceil((s.end_tdb_s - s.start_tdb_s) / s.interval_s));
    const int rsize = 2 + (s.type == 3 ? 6 : 3) * (s.degree + 1);
    std::vector<double> a;
    a.reserve(static_cast<std::size_t>(records) * rsize + 4);
    for (int i = 0; i < records; ++i) {
      const double radius = 0.5 * s.interval_s;
      const double mid = s.start_tdb_s + (i + 0.5) * s.interval_s;
      a.push_back(mid);
      a.push_back(radius);
      fit_interval(s, mid, radius, a);
    }
    a.push_back(s.start_tdb_s);
    a.push_back(s.interval_s);
    a.push_back(rsize);
    a.push_back(records);
    arrays.push_back(std::move(a));
  }
  std::size_t total_words = 3 * kWordsPerRecord;
  for (const auto& a : arrays) total_words += a.size();
  const std::size_t records = (total_words + kWordsPerRecord - 1) / kWordsPerRecord;
  std::vector<unsigned char> b(records * kRecord, 0);
  // File record.
  put_text(b, 0, "DAF/SPK ", 8);
  put_int(b, 8, 2);
  put_int(b, 12, 6);
  put_text(b, 16, internal_name.substr(0, 60), 60);
  put_int(b, 76, 2);                                           // FWARD
  put_int(b, 80, 2);                                           // BWARD
  put_int(b, 84, static_cast<std::int32_t>(total_words + 1));  // FREE
  put_text(b, 88, "LTL-IEEE", 8);
  std::memcpy(b.data() + 699, kFtp, 28);
  // Summary record (NEXT = 0, PREV = 0, NSUM) and name record.
  const std::size_t sum0 = kRecord, names0 = 2 * kRecord;
  put_double(b, sum0, 0.0);
  put_double(b, sum0 + 8, 0.0);
  put_double(b, sum0 + 16, static_cast<double>(segments.size()));
  std::size_t address = 3 * kWordsPerRecord + 1;  // 1-based word address of record 4
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const auto& s = segments[k];
    const std::size_t w = sum0 + 24 + k * 40;
    put_double(b, w, s.start_tdb_s);
    put_double(b, w + 8, s.end_tdb_s);
    put_int(b, w + 16, s.target);
    put_int(b, w + 20, s.center);
    put_int(b, w + 24, 1);  // J2000
    put_int(b, w + 28, s.type);
    put_int(b, w + 32, static_cast<std::int32_t>(address));
    put_int(b, w + 36, static_cast<std::int32_t>(address + arrays[k].size() - 1));
    put_text(b, names0 + k * 40,
             s.name.empty() ? fmt::format("{} WRT {}", s.target, s.center) : s.name, 40);
    for (std::size_t i = 0; i < arrays[k].size(); ++i)
      put_double(b, (address - 1 + i) * 8, arrays[k][i]);
    address += arrays[k].size();
  }
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error(fmt::format("SPK writer: cannot write '{}'", path));
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  if (!f) throw Error(fmt::format("SPK writer: writing '{}' failed", path));
}

void write_spk_from_ephemeris(const std::string& path, const Ephemeris& source, double start,
                              double end, int type) {
  const double k = constants::kGmMoon / (constants::kGmEarth + constants::kGmMoon);
  const Ephemeris* eph = &source;
  auto moon = [eph](double t) {
    return eph->state(Body::Moon, Body::Earth, Epoch::from_tdb_seconds(t));
  };
  auto earth = [eph](double t) {
    return eph->state(Body::Earth, Body::Sun, Epoch::from_tdb_seconds(t));
  };
  std::vector<SpkFitSegment> segs(3);
  segs[0] = {3,
             10,
             start,
             end,
             8.0 * 86400.0,
             12,
             [=](double t) { return Vec6(earth(t) + k * moon(t)); },
             "EARTH-MOON BARYCENTER WRT SUN",
             type};
  segs[1] = {399,
             3,
             start,
             end,
             2.0 * 86400.0,
             14,
             [=](double t) { return Vec6(-k * moon(t)); },
             "EARTH WRT EARTH-MOON BARYCENTER",
             type};
  segs[2] = {301,
             3,
             start,
             end,
             2.0 * 86400.0,
             14,
             [=](double t) { return Vec6((1.0 - k) * moon(t)); },
             "MOON WRT EARTH-MOON BARYCENTER",
             type};
  write_spk(path, segs, std::string("TARGETKIT FIT OF ") + source.name());
}

}  // namespace targetkit
