#include "targetkit/ephemeris/hermite_cache.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/error.hpp"

namespace targetkit {

HermiteEphemerisCache::HermiteEphemerisCache(std::shared_ptr<const Ephemeris> source, double t0,
                                             double t1, double step)
    : source_(std::move(source)), t0_(t0), t1_(t1), step_(step) {
  if (!source_) throw InputError("ephemeris cache: source ephemeris is null");
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1)) {
    throw InputError(
        fmt::format("ephemeris cache: need t1 > t0 (finite), got t0 = {}, t1 = {}", t0, t1));
  }
  if (!(step > 0.0))
    throw InputError(fmt::format("ephemeris cache: step must be > 0 s, got {}", step));
  const auto n = static_cast<std::size_t>(std::ceil((t1 - t0) / step)) + 1;
  t1_ = t0_ + static_cast<double>(n - 1) * step_;
  moon_.resize(n);
  sun_.resize(n);
  // Node velocities from a five-point central difference of the source positions (d = 60 s,
  // error ~ d^4 |x^(5)| / 30), so that the interpolant follows the source's position series
  // even where the source's own velocity is not its exact derivative.
  const double d = 60.0;
  auto node = [&](Body b, double t) {
    auto p = [&](double tt) {
      return source_->position(b, Body::Earth, Epoch::from_tdb_seconds(tt));
    };
    Vec6 x;
    x.head<3>() = p(t);
    x.tail<3>() = (-p(t + 2 * d) + 8.0 * p(t + d) - 8.0 * p(t - d) + p(t - 2 * d)) / (12.0 * d);
    return x;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t0_ + static_cast<double>(i) * step_;
    moon_[i] = node(Body::Moon, t);
    sun_[i] = node(Body::Sun, t);
  }
  name_ = std::string(source_->name()) + fmt::format(", cubic Hermite cache ({} s nodes)", step_);
}

Vec6 HermiteEphemerisCache::wrt_earth(Body body, double t) const {
  if (body == Body::Earth) return Vec6::Zero();
  const auto& nodes = body == Body::Moon ? moon_ : sun_;
  double u = (t - t0_) / step_;
  auto i = static_cast<std::size_t>(std::floor(u));
  if (i >= nodes.size() - 1) i = nodes.size() - 2;
  const double s = u - static_cast<double>(i);
  const Vec6& a = nodes[i];
  const Vec6& b = nodes[i + 1];
  const double h = step_;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  Vec6 out;
  out.head<3>() =
      h00 * a.head<3>() + h10 * h * a.tail<3>() + h01 * b.head<3>() + h11 * h * b.tail<3>();
  out.tail<3>() =
      (d00 * a.head<3>() + d01 * b.head<3>()) / h + d10 * a.tail<3>() + d11 * b.tail<3>();
  return out;
}

Vec6 HermiteEphemerisCache::state(Body target, Body center, const Epoch& epoch) const {
  const double t = epoch.tdb_seconds();
  if (!(t >= t0_ && t <= t1_)) return source_->state(target, center, epoch);
  if (target == center) return Vec6::Zero();
  return wrt_earth(target, t) - wrt_earth(center, t);
}

}  // namespace targetkit
