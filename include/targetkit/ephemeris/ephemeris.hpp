#pragma once
/// @file The Ephemeris interface: position and velocity of one body relative to another,
/// in ICRF (axes of J2000 / GCRS to the accuracy that matters here), SI units.
#include "targetkit/core/body.hpp"
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit {

class Ephemeris {
 public:
  virtual ~Ephemeris() = default;
  /// State [m, m/s] of `target` relative to `center` at `epoch`, ICRF axes.
  /// Must not allocate (it is called inside propagation steps).
  [[nodiscard]] virtual Vec6 state(Body target, Body center, const Epoch& epoch) const = 0;
  /// Position [m] of `target` relative to `center`; default takes state().head<3>().
  [[nodiscard]] virtual Vec3 position(Body target, Body center, const Epoch& epoch) const {
    return state(target, center, epoch).head<3>();
  }
  /// Positions of `count` targets relative to one `center` at one epoch, out[i] bit for bit
  /// position(targets[i], center, epoch): what a dynamics model asks for at every right-hand
  /// side, so that an ephemeris can evaluate the centre once (default: position() for each).
  virtual void positions(const Body* targets, int count, Body center, const Epoch& epoch,
                         Vec3* out) const {
    for (int i = 0; i < count; ++i) out[i] = position(targets[i], center, epoch);
  }
  /// Short description for result files, e.g. "analytic (ERFA Moon98 + Epv00)".
  [[nodiscard]] virtual const char* name() const = 0;
};

}  // namespace targetkit
