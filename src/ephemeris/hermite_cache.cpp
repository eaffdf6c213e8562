#include "targetkit/ephemeris/hermite_cache.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/error.hpp"

namespace targetkit {
namespace {

constexpr std::uint8_t kEmpty = 0, kWriting = 1, kReady = 2;

}  // namespace

HermiteEphemerisCache::HermiteEphemerisCache(std::shared_ptr<const Ephemeris> source, double t0,
                                             double t1, double step, double sun_step)
    : source_(std::move(source)), t0_(t0), t1_(t1) {
  if (!source_) throw InputError("ephemeris cache: source ephemeris is null");
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1)) {
    throw InputError(
        fmt::format("ephemeris cache: need t1 > t0 (finite), got t0 = {}, t1 = {}", t0, t1));
  }
  if (!(step > 0.0))
    throw InputError(fmt::format("ephemeris cache: step must be > 0 s, got {}", step));
  if (!(sun_step > 0.0))
    throw InputError(fmt::format("ephemeris cache: sun_step must be > 0 s, got {}", sun_step));
  init_track(moon_, Body::Moon, step, true);
  t1_ = t0_ + static_cast<double>(moon_.nodes.size() - 1) * step;
  init_track(sun_, Body::Sun, sun_step, false);
  name_ = std::string(source_->name()) +
          fmt::format(", cubic Hermite cache ({} s Moon / {} s Sun nodes)", step, sun_step);
}

void HermiteEphemerisCache::init_track(Track& track, Body body, double step, bool fd_velocity) {
  // At least two nodes, the last at or after t1.
  const auto n = static_cast<std::size_t>(std::ceil((t1_ - t0_) / step)) + 1;
  track.body = body;
  track.step = step;
  track.finite_difference_velocity = fd_velocity;
  track.nodes.assign(std::max<std::size_t>(n, 2), Vec6::Zero());
  track.ready = std::make_unique<std::atomic<std::uint8_t>[]>(track.nodes.size());
  for (std::size_t i = 0; i < track.nodes.size(); ++i) track.ready[i].store(kEmpty);
}

Vec6 HermiteEphemerisCache::evaluate_node(const Track& track, std::size_t i) const {
  const double t = t0_ + static_cast<double>(i) * track.step;
  if (!track.finite_difference_velocity) {
    return source_->state(track.body, Body::Earth, Epoch::from_tdb_seconds(t));
  }
  // Velocity from a five-point central difference of the source positions (d = 60 s, error
  // ~ d^4 |x^(5)| / 30), so that the interpolant follows the source's position series even
  // where the source's own velocity is not its exact derivative (Moon98: ~3 mm/s).
  const double d = 60.0;
  auto p = [&](double tt) {
    return source_->position(track.body, Body::Earth, Epoch::from_tdb_seconds(tt));
  };
  Vec6 x;
  x.head<3>() = p(t);
  x.tail<3>() = (-p(t + 2 * d) + 8.0 * p(t + d) - 8.0 * p(t - d) + p(t - 2 * d)) / (12.0 * d);
  return x;
}

Vec6 HermiteEphemerisCache::node(const Track& track, std::size_t i) const {
  // Lock-free fill on first use: whoever wins the empty -> writing exchange stores the value
  // and publishes it; a thread that loses the race uses its own (identical) evaluation.
  if (track.ready[i].load(std::memory_order_acquire) == kReady) return track.nodes[i];
  Vec6 x = evaluate_node(track, i);
  std::uint8_t expected = kEmpty;
  if (track.ready[i].compare_exchange_strong(expected, kWriting, std::memory_order_acq_rel)) {
    track.nodes[i] = x;  // mutable: filling a node changes no value the cache returns
    track.ready[i].store(kReady, std::memory_order_release);
  }
  return x;
}

Vec3 HermiteEphemerisCache::interpolate(const Track& track, double t, Vec3* velocity) const {
  const double h = track.step;
  const double u = (t - t0_) / h;
  auto i = static_cast<std::size_t>(std::floor(u));
  if (i >= track.nodes.size() - 1) i = track.nodes.size() - 2;
  const double s = u - static_cast<double>(i);
  const Vec6 a = node(track, i);
  const Vec6 b = node(track, i + 1);
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  if (velocity) {
    const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
                 d11 = 3 * s2 - 2 * s;
    *velocity = (d00 * a.head<3>() + d01 * b.head<3>()) / h + d10 * a.tail<3>() + d11 * b.tail<3>();
  }
  return h00 * a.head<3>() + h10 * h * a.tail<3>() + h01 * b.head<3>() + h11 * h * b.tail<3>();
}

Vec3 HermiteEphemerisCache::wrt_earth(Body body, double t, Vec3* velocity) const {
  switch (body) {
    case Body::Earth:
      break;
    case Body::Moon:
      return interpolate(moon_, t, velocity);
    case Body::Sun:
      return interpolate(sun_, t, velocity);
  }
  if (velocity) velocity->setZero();
  return Vec3::Zero();
}

Vec6 HermiteEphemerisCache::state(Body target, Body center, const Epoch& epoch) const {
  const double t = epoch.tdb_seconds();
  if (!(t >= t0_ && t <= t1_)) return source_->state(target, center, epoch);
  if (target == center) return Vec6::Zero();
  Vec3 vt, vc;
  const Vec3 rt = wrt_earth(target, t, &vt);
  const Vec3 rc = wrt_earth(center, t, &vc);
  Vec6 out;
  out << rt - rc, vt - vc;
  return out;
}

Vec3 HermiteEphemerisCache::position(Body target, Body center, const Epoch& epoch) const {
  const double t = epoch.tdb_seconds();
  if (!(t >= t0_ && t <= t1_)) return source_->position(target, center, epoch);
  if (target == center) return Vec3::Zero();
  return wrt_earth(target, t, nullptr) - wrt_earth(center, t, nullptr);
}

void HermiteEphemerisCache::positions(const Body* targets, int count, Body center,
                                      const Epoch& epoch, Vec3* out) const {
  const double t = epoch.tdb_seconds();
  if (!(t >= t0_ && t <= t1_)) {
    source_->positions(targets, count, center, epoch, out);
    return;
  }
  const Vec3 rc = wrt_earth(center, t, nullptr);
  for (int i = 0; i < count; ++i) {
    out[i] = targets[i] == center ? Vec3::Zero() : Vec3(wrt_earth(targets[i], t, nullptr) - rc);
  }
}

void HermiteEphemerisCache::fill_all() const {
  for (const Track* track : {&moon_, &sun_}) {
    for (std::size_t i = 0; i < track->nodes.size(); ++i) (void)node(*track, i);
  }
}

std::size_t HermiteEphemerisCache::evaluated_nodes() const {
  std::size_t n = 0;
  for (const Track* track : {&moon_, &sun_}) {
    for (std::size_t i = 0; i < track->nodes.size(); ++i)
      n += track->ready[i].load(std::memory_order_acquire) == kReady ? 1 : 0;
  }
  return n;
}

}  // namespace targetkit
