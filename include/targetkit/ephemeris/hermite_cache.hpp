#pragma once
/// @file A piecewise cubic Hermite cache of another ephemeris over a time span, so that the
/// many right-hand-side evaluations of a targeting run do not re-evaluate the analytic lunar
/// and solar series. Nodes hold the Moon and Sun states relative to the Earth (other pairs are
/// differences of those); the Moon has nodes every `step` seconds, the slowly moving Sun every
/// `sun_step` seconds. Nodes are evaluated lazily, on the first query of an interval that
/// needs them, so a long span costs nothing until it is used. Outside the span the cache
/// defers to the source.
///
/// Measured against the analytic source (ERFA Moon98 + Epv00) at off-node epochs over 22 days
/// in 2024 (tests/ephemeris/test_hermite_cache.cpp, docs/frames.md "Ephemeris cache"):
/// Moon, 900 s nodes: position < 1 mm; velocity within 3.2 mm/s, which is Moon98's own velocity
/// error (the cache follows the derivative of Moon98's position series, see below).
/// Sun, 2700 s nodes: position < 2 cm (Epv00's round-off floor at 1 AU), velocity < 1e-5 m/s.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

class HermiteEphemerisCache final : public Ephemeris {
 public:
  /// Default spacing of the Sun's nodes [s]. Its interpolation error (h^4 |x''''| / 384, 0.07 mm
  /// at 2700 s, 3 mm at 7200 s) is below Epv00's own round-off noise (~1 cm at 1 AU) for any
  /// spacing up to ~2 h. Among those, 2700 s is one with which the Orion Level II Jacobian
  /// check (tests/targeting, Level I tolerance 0.3 mm, at the round-off floor of the Moon-centred
  /// return arc) passes; that check changes outcome with ~1 cm changes of the Sun (docs/frames.md).
  static constexpr double kDefaultSunStep = 2700.0;
  /// Default spacing of the Moon's nodes [s] (position error < 1 mm, see above); the default of
  /// every model option that caches the ephemeris.
  static constexpr double kDefaultStep = 900.0;

  /// Cache of `source` over [t0, t1] (TDB seconds since J2000; t1 is rounded up to a whole
  /// number of Moon steps), Moon nodes every `step` s, Sun nodes every `sun_step` s. Moon node
  /// velocities are a five-point central difference (60 s) of the source positions, so that
  /// the interpolant follows Moon98's position series (whose own velocity omits ~3 mm/s); Sun
  /// node velocities are the source's (Epv00's velocity is the derivative of its position to
  /// < 1e-6 m/s). Construction evaluates nothing; state() fills nodes on first use,
  /// thread-safely and without allocation, and gives bit-identical values whatever the order
  /// of queries.
  /// @throws InputError if source is null, t1 <= t0 (or either is not finite), or step or
  /// sun_step is not > 0.
  HermiteEphemerisCache(std::shared_ptr<const Ephemeris> source, double t0, double t1,
                        double step = kDefaultStep, double sun_step = kDefaultSunStep);

  /// State [m, m/s] of `target` relative to `center`, ICRF axes; interpolated inside the span,
  /// from the source outside it. No allocation. Thread-safe.
  /// @throws InputError (from the source) when the epoch is not finite.
  [[nodiscard]] Vec6 state(Body target, Body center, const Epoch& epoch) const override;
  /// The position of state() (the same interpolant, bit for bit) without its velocity: what
  /// the dynamics models ask for at every right-hand side.
  [[nodiscard]] Vec3 position(Body target, Body center, const Epoch& epoch) const override;
  /// position() of each target, the centre interpolated once.
  void positions(const Body* targets, int count, Body center, const Epoch& epoch,
                 Vec3* out) const override;
  [[nodiscard]] const char* name() const override { return name_.c_str(); }

  /// Evaluates every node now (what the cache did eagerly before lazy evaluation). Optional:
  /// the values are the same as those filled on demand.
  void fill_all() const;
  /// Number of nodes evaluated so far (Moon + Sun), for diagnostics and tests.
  [[nodiscard]] std::size_t evaluated_nodes() const;
  /// Number of nodes in the span (Moon + Sun).
  [[nodiscard]] std::size_t total_nodes() const { return moon_.nodes.size() + sun_.nodes.size(); }

 private:
  // Nodes of one body at t0 + i * step. ready[i]: 0 empty, 1 being written, 2 valid.
  struct Track {
    Body body = Body::Moon;
    double step = 0.0;
    bool finite_difference_velocity = false;
    mutable std::vector<Vec6> nodes;  // filled on demand by the const state()
    std::unique_ptr<std::atomic<std::uint8_t>[]> ready;
  };
  void init_track(Track& track, Body body, double step, bool fd_velocity);
  [[nodiscard]] Vec6 evaluate_node(const Track& track, std::size_t i) const;
  [[nodiscard]] Vec6 node(const Track& track, std::size_t i) const;
  /// The Hermite interpolant on the interval holding t: its position, and its velocity when
  /// `velocity` is not null.
  [[nodiscard]] Vec3 interpolate(const Track& track, double t, Vec3* velocity) const;
  [[nodiscard]] Vec3 wrt_earth(Body body, double t, Vec3* velocity) const;

  std::shared_ptr<const Ephemeris> source_;
  double t0_, t1_;
  Track moon_, sun_;
  std::string name_;
};

}  // namespace targetkit
