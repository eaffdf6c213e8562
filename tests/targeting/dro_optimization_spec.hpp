#pragma once
// The optimization settings of scenarios/earth-moon-dro-finite-burn-optimal.yaml (in SI, as the
// scenario), shared by the DRO optimization tests and benchmark.
#include "targetkit/targeting/optimization/dro_optimization.hpp"

namespace targetkit::targeting::test {

inline DroOptimizationSpec dro_optimization_spec() {
  DroOptimizationSpec s;
  s.options.objective = OptimizationObjective::Propellant;
  s.options.max_iterations = 500;
  s.options.tolerance = 1e-4;
  s.options.dual_tolerance = 1e-4;
  s.options.position_scale = 100e3;
  s.options.time_scale = 3600.0;
  s.options.level1_position_tolerance = 1e-5;
  return s;
}

}  // namespace targetkit::targeting::test
