#include "targetkit/targeting/arc_propagator.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "targetkit/core/error.hpp"

namespace targetkit::targeting {

ArcEnd ArcPropagator::propagate_burn(double /*t0*/, const Vec6& /*x0*/, double /*m0*/,
                                     const Burn& burn, double /*t1*/, bool /*with_stm*/) const {
  throw InputError(fmt::format(
      "finite burn with engine '{}': the arc propagator '{}' has no finite-burn model (use a "
      "numerically integrated model)",
      burn.engine, description()));
}

std::vector<std::pair<double, Vec6>> ArcPropagator::sample(double t0, const Vec6& x0, double t1,
                                                           int count) const {
  if (count < 2) {
    throw InputError("sample: count must be >= 2, got " + std::to_string(count));
  }
  std::vector<std::pair<double, Vec6>> out;
  out.reserve(static_cast<std::size_t>(count));
  out.emplace_back(t0, x0);
  Vec6 x = x0;
  double t = t0;
  for (int i = 1; i < count; ++i) {
    const double tn = t0 + (t1 - t0) * static_cast<double>(i) / static_cast<double>(count - 1);
    x = propagate(t, x, tn, false).x;
    t = tn;
    out.emplace_back(t, x);
  }
  return out;
}

std::vector<ArcSample> ArcPropagator::sample_arc(double t0, const Vec6& x0, double m0,
                                                 const Burn* burn, double t1, int count) const {
  if (count < 2) {
    throw InputError("sample_arc: count must be >= 2, got " + std::to_string(count));
  }
  // Sample times as offsets from t0, so that the burn pieces add up to the burn duration to
  // the rounding of seconds, not of absolute TDB seconds (~1e-7 s at 7.7e8 s, which would move
  // the mass at the burn end by ~1e-6 kg for a 10 kg/s engine).
  std::vector<double> taus;
  for (int i = 0; i < count; ++i) {
    taus.push_back((t1 - t0) * static_cast<double>(i) / static_cast<double>(count - 1));
  }
  const double duration = burn ? burn->duration : 0.0;
  if (burn) {
    // At least 20 samples inside the burn, and the burn end itself.
    for (int i = 1; i < 20; ++i) taus.push_back(duration * i / 20.0);
    taus.push_back(duration);
    std::sort(taus.begin(), taus.end());
    taus.erase(std::unique(taus.begin(), taus.end()), taus.end());
  }
  std::vector<ArcSample> out;
  out.reserve(taus.size());
  out.push_back({t0, x0, m0, false});
  Vec6 x = x0;
  double m = m0;
  for (std::size_t i = 1; i < taus.size(); ++i) {
    const double ta = t0 + taus[i - 1], tn = t0 + taus[i];
    if (burn && taus[i - 1] < duration) {
      // The direction is constant in its axes, so the burn restarts from each sample; every
      // piece ends at a sample (the burn end is one).
      Burn piece = *burn;
      piece.duration = std::min(taus[i], duration) - taus[i - 1];
      const ArcEnd e = propagate_burn(ta, x, m, piece, ta + piece.duration, false);
      x = e.x;
      m = e.mass;
      out.push_back({tn, x, m, true});
    } else {
      x = propagate(ta, x, tn, false).x;
      out.push_back({tn, x, m, false});
    }
  }
  return out;
}

}  // namespace targetkit::targeting
