#pragma once
/// @file A piecewise cubic Hermite cache of another ephemeris over a time span, so that the
/// many right-hand-side evaluations of a targeting run do not re-evaluate the analytic lunar
/// and solar series. Nodes every `step` seconds hold the Moon and Sun states relative to the
/// Earth; other pairs are differences of those. Outside the span it defers to the source.
/// With 1800 s nodes the Moon position differs from ERFA Moon98 by well under a centimetre
/// (interpolation error h^4 |x''''| / 384, |x''''| ~ r n^4).
#include <memory>
#include <string>
#include <vector>

#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

class HermiteEphemerisCache final : public Ephemeris {
 public:
  /// @throws InputError if source is null, t1 <= t0 or step <= 0 (TDB seconds since J2000).
  HermiteEphemerisCache(std::shared_ptr<const Ephemeris> source, double t0, double t1,
                        double step = 900.0);
  [[nodiscard]] Vec6 state(Body target, Body center, const Epoch& epoch) const override;
  [[nodiscard]] const char* name() const override { return name_.c_str(); }

 private:
  [[nodiscard]] Vec6 wrt_earth(Body body, double t) const;
  std::shared_ptr<const Ephemeris> source_;
  double t0_, t1_, step_;
  std::vector<Vec6> moon_, sun_;
  std::string name_;
};

}  // namespace targetkit
