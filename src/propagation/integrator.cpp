// Validation of integrator options.
#include "targetkit/propagation/integrator.hpp"

#include <cmath>
#include <string>

namespace targetkit::propagation {
namespace {}  // namespace

void validate(const IntegratorOptions& o) {
  if (!(o.rel_tol > 0.0) || !std::isfinite(o.rel_tol)) {
    throw InputError("IntegratorOptions.rel_tol must be finite and > 0, got " +
                     message_number(o.rel_tol));
  }
  if (!(o.abs_tol >= 0.0) || !std::isfinite(o.abs_tol)) {
    throw InputError("IntegratorOptions.abs_tol must be finite and >= 0, got " +
                     message_number(o.abs_tol));
  }
  if (!(o.initial_step >= 0.0) || !std::isfinite(o.initial_step)) {
    throw InputError("IntegratorOptions.initial_step must be finite and >= 0 (0: automatic), got " +
                     message_number(o.initial_step));
  }
  if (!(o.max_step >= 0.0) || std::isnan(o.max_step)) {
    throw InputError("IntegratorOptions.max_step must be >= 0 (0: no limit), got " +
                     message_number(o.max_step));
  }
  if (o.max_steps < 1) {
    throw InputError("IntegratorOptions.max_steps must be >= 1, got " +
                     std::to_string(o.max_steps));
  }
}

}  // namespace targetkit::propagation
