#pragma once
/// @file States (and STMs) at requested times from one propagation, through the DOP853
/// 7th-order dense output (no extra steps are forced at the sample times).
#include <cmath>
#include <string>
#include <vector>

#include "targetkit/core/error.hpp"
#include "targetkit/propagation/drive.hpp"

namespace targetkit::propagation {

/// One sample of a trajectory.
template <class Model>
struct TrajectorySample {
  double t = 0.0;
  typename Model::State x;
  typename Model::Jacobian stm;  ///< Phi(t, t0); zero when propagated without the STM
};

/// Samples plus the final state of the propagation.
template <class Model>
struct SampledPropagation {
  std::vector<TrajectorySample<Model>> samples;
  PropagationResult<Model> final;
};

/// Propagates from t0 to t1 and returns the states at `times`, which must be finite, lie in
/// [min(t0,t1), max(t0,t1)] and be ordered from t0 towards t1 (repeats allowed).
/// Samples at t0 are x0 (and I); samples inside a step come from the dense output.
/// @throws InputError naming the first bad time; see propagate() for the rest.
template <class Model>
SampledPropagation<Model> propagate_sampled(const Model& model, double t0,
                                            const typename Model::State& x0, double t1,
                                            const std::vector<double>& times,
                                            const IntegratorOptions& options = {},
                                            bool with_stm = true) {
  detail::check_times(t0, t1);
  const double dir = t1 >= t0 ? 1.0 : -1.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double ti = times[i];
    const bool inside = std::isfinite(ti) && (ti - t0) * dir >= 0.0 && (t1 - ti) * dir >= 0.0;
    if (!inside) {
      throw InputError("propagate_sampled: times[" + std::to_string(i) +
                       "] must lie between t0 = " + message_number(t0) +
                       " and t1 = " + message_number(t1) + ", got " + message_number(ti));
    }
    if (i > 0 && (ti - times[i - 1]) * dir < 0.0) {
      throw InputError("propagate_sampled: times must be ordered from t0 towards t1; times[" +
                       std::to_string(i) + "] = " + message_number(ti) + " comes after " +
                       message_number(times[i - 1]));
    }
  }
  SampledPropagation<Model> out;
  out.samples.resize(times.size());
  std::size_t next = 0;
  while (next < times.size() && times[next] == t0) {
    out.samples[next].t = t0;
    out.samples[next].x = x0;
    if (with_stm) {
      out.samples[next].stm.setIdentity();
    } else {
      out.samples[next].stm.setZero();
    }
    ++next;
  }
  auto on_step = [&](const auto& integ) {
    const double tc = integ.t_current();
    while (next < times.size() && (tc - times[next]) * dir >= 0.0) {
      auto& s = out.samples[next];
      s.t = times[next];
      if (times[next] == tc) {
        detail::unpack<Model>(integ.y_current(), s.x, s.stm);
      } else {
        detail::unpack<Model>(integ.dense()(times[next]), s.x, s.stm);
      }
      ++next;
    }
    return true;
  };
  out.final = detail::drive(model, t0, x0, t1, options, with_stm, on_step);
  return out;
}

/// `count` >= 2 uniformly spaced samples from t0 to t1 inclusive.
/// @throws InputError unless count >= 2.
template <class Model>
SampledPropagation<Model> propagate_uniform(const Model& model, double t0,
                                            const typename Model::State& x0, double t1, int count,
                                            const IntegratorOptions& options = {},
                                            bool with_stm = true) {
  if (count < 2) {
    throw InputError("propagate_uniform: count must be >= 2, got " + std::to_string(count));
  }
  std::vector<double> times(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) {
    times[static_cast<std::size_t>(i)] = t0 + (t1 - t0) * (static_cast<double>(i) / (count - 1));
  }
  times.back() = t1;
  return propagate_sampled(model, t0, x0, t1, times, options, with_stm);
}

}  // namespace targetkit::propagation
