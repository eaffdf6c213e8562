#pragma once
// The landing tests' flight: Rea & Bishop's Table 1 state with the corrected east range,
// sampled every second.
#include "targetkit/sim/landing.hpp"

inline targetkit::sim::LandingConfig corrected_config() {
  targetkit::sim::LandingConfig c;
  c.initial.range_east_m = -11120.0;  // ERRATA.md: corrected Table 1 east range
  c.sample_interval_s = 1.0;
  return c;
}
