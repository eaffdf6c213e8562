/// @file Piecewise Chebyshev interpolation of an ephemeris (Newhall 1989).
#include "targetkit/ephemeris/chebyshev_ephemeris.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"

namespace targetkit {
namespace {

constexpr int kN = ChebyshevEphemeris::kCoefficients;

std::size_t index(int segment, int body, int component) {
  return ((static_cast<std::size_t>(segment) * 2 + static_cast<std::size_t>(body)) * 6 +
          static_cast<std::size_t>(component)) *
         kN;
}

}  // namespace

ChebyshevEphemeris::ChebyshevEphemeris(const Ephemeris& source, const Epoch& start,
                                       const Epoch& end, double segment_s) {
  t0_ = start.tdb_seconds();
  t1_ = end.tdb_seconds();
  if (!std::isfinite(t0_) || !std::isfinite(t1_) || !(t1_ > t0_))
    throw InputError("ChebyshevEphemeris: end must be after start, got a span of " +
                     message_number(t1_ - t0_) + " s");
  if (t1_ - t0_ > 200.0 * 365.25 * 86400.0)
    throw InputError("ChebyshevEphemeris: span must be at most 200 years, got " +
                     message_number((t1_ - t0_) / (365.25 * 86400.0)) + " years");
  if (!std::isfinite(segment_s) || segment_s < 3600.0 || segment_s > 8.0 * 86400.0)
    throw InputError("ChebyshevEphemeris: segment_s must be in [3600, 691200] s, got " +
                     message_number(segment_s));
  segment_s_ = segment_s;
  segments_ = static_cast<int>(std::ceil((t1_ - t0_) / segment_s_));
  if (segments_ < 1) segments_ = 1;
  coef_.assign(static_cast<std::size_t>(segments_) * 2 * 6 * kN, 0.0);

  double nodes[kN];
  for (int k = 0; k < kN; ++k) nodes[k] = std::cos(constants::kPi * (k + 0.5) / kN);
  Vec6 samples[2][kN];
  for (int s = 0; s < segments_; ++s) {
    const double a = t0_ + s * segment_s_;
    for (int k = 0; k < kN; ++k) {
      const Epoch t = Epoch::from_tdb_seconds(a + 0.5 * segment_s_ * (nodes[k] + 1.0));
      samples[0][k] = source.state(Body::Moon, Body::Earth, t);
      samples[1][k] = source.state(Body::Sun, Body::Earth, t);
    }
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 6; ++c)
        for (int j = 0; j < kN; ++j) {
          double sum = 0.0;
          for (int k = 0; k < kN; ++k)
            sum += samples[b][k](c) * std::cos(constants::kPi * j * (k + 0.5) / kN);
          coef_[index(s, b, c) + static_cast<std::size_t>(j)] = 2.0 * sum / kN;
        }
  }
  char head[64];
  std::snprintf(head, sizeof head, "Chebyshev fit (%d x %.3g d segments) of ", segments_,
                segment_s_ / 86400.0);
  name_ = std::string(head) + source.name();
}

Vec6 ChebyshevEphemeris::geocentric(int which, double t) const {
  int s = static_cast<int>(std::floor((t - t0_) / segment_s_));
  if (s < 0) s = 0;
  if (s >= segments_) s = segments_ - 1;
  const double a = t0_ + s * segment_s_;
  const double x = 2.0 * (t - a) / segment_s_ - 1.0;
  Vec6 out;
  for (int c = 0; c < 6; ++c) {
    const double* cf = &coef_[index(s, which, c)];
    // Clenshaw: f(x) = sum' c_j T_j(x) (first coefficient halved).
    double b1 = 0.0, b2 = 0.0;
    for (int j = kN - 1; j >= 1; --j) {
      const double b0 = 2.0 * x * b1 - b2 + cf[j];
      b2 = b1;
      b1 = b0;
    }
    out(c) = x * b1 - b2 + 0.5 * cf[0];
  }
  return out;
}

Vec6 ChebyshevEphemeris::state(Body target, Body center, const Epoch& epoch) const {
  const double t = epoch.tdb_seconds();
  if (!(t >= t0_ && t <= t1_))
    throw InputError("ChebyshevEphemeris: epoch TDB seconds " + message_number(t) +
                     " outside the fitted span [" + message_number(t0_) + ", " +
                     message_number(t1_) + "]");
  if (target == center) return Vec6::Zero();
  const bool need_moon = target == Body::Moon || center == Body::Moon;
  const bool need_sun = target == Body::Sun || center == Body::Sun;
  Vec6 moon = need_moon ? geocentric(0, t) : Vec6::Zero();
  Vec6 sun = need_sun ? geocentric(1, t) : Vec6::Zero();
  auto geo = [&](Body b) -> Vec6 {
    switch (b) {
      case Body::Earth:
        return Vec6::Zero();
      case Body::Moon:
        return moon;
      case Body::Sun:
        return sun;
    }
    return Vec6::Zero();
  };
  return geo(target) - geo(center);
}

}  // namespace targetkit
