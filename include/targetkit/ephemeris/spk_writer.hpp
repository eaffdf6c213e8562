#pragma once
/// @file Writing JPL SPK kernels of type 2 (Chebyshev position) or type 3 (Chebyshev position
/// and velocity) segments fitted to any
/// Ephemeris, e.g. to fly the analytic ephemeris through the SPK reader, or to build test
/// kernels (no DE kernel ships with Debian). Format: NAIF "DAF Required Reading" and "SPK
/// Required Reading"; little-endian IEEE, frame J2000 (code 1).
#include <functional>
#include <string>
#include <vector>

#include "targetkit/core/types.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

/// One segment to write: `state(t)` [m, m/s] of NAIF body `target` relative to `center` for t in
/// TDB seconds past J2000, fitted over [start, end] by Chebyshev polynomials of `degree` on
/// intervals of `interval_s` seconds (interpolation at the Chebyshev nodes of the first kind);
/// type 2 holds the positions (the velocity is their derivative), type 3 also the velocities.
struct SpkFitSegment {
  int target = 0;
  int center = 0;
  double start_tdb_s = 0.0, end_tdb_s = 0.0;
  double interval_s = 4.0 * 86400.0;
  int degree = 13;
  std::function<Vec6(double)> state;
  std::string name;  ///< DAF segment name (at most 40 characters)
  int type = 2;      ///< SPK segment type: 2 or 3
};

/// Fits every segment and writes the kernel to `path`.
/// @throws InputError for an empty segment list or more than 25 segments, end <= start, a
/// non-positive interval, a degree outside [1, 30], a type other than 2 or 3, a name longer
/// than 40 characters, a non-finite state; Error when the file cannot be written.
void write_spk(const std::string& path, const std::vector<SpkFitSegment>& segments,
               const std::string& internal_name = "TARGETKIT SPK");

/// A kernel of `source` over [start, end] (TDB seconds past J2000) laid out as the DE kernels
/// are: the Earth-Moon barycentre (3) relative to the Sun (10), 8-day intervals, degree 12; the
/// Earth (399) and the Moon (301) relative to the barycentre, 2-day intervals, degree 14; the
/// barycentre placed with the GM ratio of constants.hpp (DE440). Segment type 2 or 3.
/// @throws as write_spk.
void write_spk_from_ephemeris(const std::string& path, const Ephemeris& source, double start,
                              double end, int type = 2);

}  // namespace targetkit
