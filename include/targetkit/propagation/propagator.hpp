#pragma once
/// @file propagate(): state (and STM) of a dynamics model from t0 to t1 with DOP853.
#include <cmath>
#include <string>

#include "targetkit/core/error.hpp"
#include "targetkit/propagation/integrator.hpp"
#include "targetkit/propagation/variational.hpp"

namespace targetkit::propagation {

/// Final state, STM Phi(t1, t0) and counters of one propagation.
template <class Model>
struct PropagationResult {
  typename Model::State x;
  typename Model::Jacobian stm;  ///< Phi(t1, t0); zero when propagated without the STM
  IntegrationStats stats;
};

namespace detail {
inline void check_times(double t0, double t1) {
  if (!std::isfinite(t0))
    throw InputError("propagate: t0 must be finite, got " + message_number(t0));
  if (!std::isfinite(t1))
    throw InputError("propagate: t1 must be finite, got " + message_number(t1));
}
template <class State>
void check_state(const State& x0) {
  for (int i = 0; i < x0.size(); ++i) {
    if (!std::isfinite(x0[i])) {
      throw InputError("propagate: initial state component " + std::to_string(i) +
                       " must be finite, got " + message_number(x0[i]));
    }
  }
}
}  // namespace detail

/// Propagates x0 at t0 to t1 (t1 < t0 integrates backward) under `model`, ending exactly at
/// t1. With `with_stm` also integrates Phi(t, t0) (variational equations, Phi(t0,t0) = I).
/// Units and frame are the model's. Allocation-free.
/// @throws InputError for non-finite times/state or invalid options; NumericalError if the
/// integrator fails (step-size underflow, max_steps, non-finite derivative).
template <class Model>
PropagationResult<Model> propagate(const Model& model, double t0, const typename Model::State& x0,
                                   double t1, const IntegratorOptions& options = {},
                                   bool with_stm = true) {
  detail::check_times(t0, t1);
  detail::check_state(x0);
  PropagationResult<Model> out;
  if (with_stm) {
    using Sys = StmSystem<Model>;
    Sys sys{&model, options.stm_error_control};
    typename Sys::Y y = Sys::pack(x0, Model::Jacobian::Identity());
    Dop853<Sys> integrator(sys, options);
    integrator.integrate(t0, y, t1);
    out.x = y.col(0);
    out.stm = y.template rightCols<Model::kDim>();
    out.stats = integrator.stats();
  } else {
    using Sys = StateSystem<Model>;
    Sys sys{&model};
    typename Model::State y = x0;
    Dop853<Sys> integrator(sys, options);
    integrator.integrate(t0, y, t1);
    out.x = y;
    out.stm.setZero();
    out.stats = integrator.stats();
  }
  return out;
}

}  // namespace targetkit::propagation
