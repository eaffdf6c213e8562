#pragma once
/// @file JPL SPK ephemeris kernels (e.g. DE440, de440s.bsp): the DAF file architecture with SPK
/// segments of type 2 (Chebyshev position; velocity its derivative) and type 3 (Chebyshev
/// position and velocity), in the J2000 frame (frame code 1; ICRF axes for the DE kernels),
/// km, km/s and TDB seconds past J2000 (format: NAIF "DAF Required Reading" and "SPK Required
/// Reading"). A state between two bodies chains the segments through their centers, e.g. the
/// Moon relative to the Earth as Moon@EMB - Earth@EMB, the Earth relative to the Sun through
/// the Earth-Moon barycentre and the solar-system barycentre.
#include <string>
#include <vector>

#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

/// NAIF integer codes of the bodies a DE kernel holds.
namespace naif {
inline constexpr int kSolarSystemBarycenter = 0;
inline constexpr int kEarthMoonBarycenter = 3;
inline constexpr int kSun = 10;
inline constexpr int kMercury = 199;
inline constexpr int kVenus = 299;
inline constexpr int kMoon = 301;
inline constexpr int kEarth = 399;
inline constexpr int kMars = 499;
/// The NAIF code of a Targetkit body (Sun 10, Earth 399, Moon 301).
int id(Body body);
/// A readable name for a NAIF code ("earth", "moon", "mars barycenter", ...; else the number).
std::string name(int naif_id);
}  // namespace naif

/// One segment (DAF array) of an SPK file.
struct SpkSegment {
  std::string name;                           ///< the segment's DAF name
  int target = 0;                             ///< NAIF code of the body
  int center = 0;                             ///< NAIF code of the body it is given relative to
  int frame = 0;                              ///< 1 = J2000
  int type = 0;                               ///< 2 or 3
  double start_tdb_s = 0.0, end_tdb_s = 0.0;  ///< coverage, TDB seconds past J2000
  // Type 2/3 directory (from the segment's last four words).
  double init_s = 0.0, interval_s = 0.0;
  int record_size = 0, records = 0, coefficients = 0;
  std::size_t data_offset = 0;  ///< index of the first record in SpkEphemeris's coefficient store
};

class SpkEphemeris final : public Ephemeris {
 public:
  /// Reads the kernel at `path` (little- or big-endian IEEE) into memory.
  /// @throws InputError naming the path when the file is missing or unreadable, is not a DAF/SPK
  /// file, is truncated, or holds a segment of a type other than 2 or 3 or a frame other than
  /// J2000 for a body that is used (such segments are listed and skipped otherwise).
  explicit SpkEphemeris(const std::string& path);

  /// State [m, m/s] of `target` relative to `center` at `epoch`, ICRF axes. No allocation.
  /// @throws InputError when a body is not in the kernel or the epoch is outside its coverage.
  [[nodiscard]] Vec6 state(Body target, Body center, const Epoch& epoch) const override;
  [[nodiscard]] const char* name() const override { return name_.c_str(); }

  /// State [m, m/s] of NAIF body `target` relative to NAIF body `center` (planets, barycentres
  /// included) at `tdb_s` seconds past J2000 TDB. No allocation.
  /// @throws InputError as state().
  [[nodiscard]] Vec6 state_naif(int target, int center, double tdb_s) const;

  /// The segments read, in file order.
  [[nodiscard]] const std::vector<SpkSegment>& segments() const { return segments_; }
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  /// The segment giving `body` relative to its center at t (the last such segment in the file
  /// covering t), or nullptr when none covers t; `known` says whether the body has any segment.
  const SpkSegment* find(int body, double t, bool& known) const;
  /// State [km, km/s] from one segment at t.
  [[nodiscard]] Vec6 evaluate(const SpkSegment& s, double t) const;

  std::string path_, name_;
  std::vector<SpkSegment> segments_;
  std::vector<double> data_;  // every used segment's records, concatenated
};

}  // namespace targetkit
