#pragma once
// The list of problem kinds. Each kind's adapter lives in src/io/kind_<name>.cpp and defines
// one factory function declared here.
#include <string_view>
#include <vector>

#include "targetkit/core/body.hpp"
#include "targetkit/core/types.hpp"
#include "targetkit/io/problem_kind.hpp"

namespace targetkit::io {

KindHandler kind_propagate();
KindHandler kind_periodic_orbit();
KindHandler kind_powered_descent();
KindHandler kind_landing_simulation();
KindHandler kind_landing_monte_carlo();
KindHandler kind_two_level_targeter();
KindHandler kind_multiburn_optimization();

/// Reads a state mapping's optional `frame` (default ICRF): any name core's parse_frame reads
/// as ICRF axes (ICRF, J2000, EME2000, GCRF, any case). @throws InputError at the key otherwise.
void read_inertial_frame(const ScenarioNode& state);

/// @throws InputError at `key` when the position `r_m` is on or inside `body` (|r| <= the
/// body's radius, body_data(body).radius).
void require_outside_body(const ScenarioNode& state, std::string_view key, const Vec3& r_m,
                          Body body);

using KindFactory = KindHandler (*)();
inline std::vector<KindFactory> all_kind_factories() {
  return {&kind_propagate,
          &kind_periodic_orbit,
          &kind_powered_descent,
          &kind_landing_simulation,
          &kind_landing_monte_carlo,
          &kind_two_level_targeter,
          &kind_multiburn_optimization};
}

}  // namespace targetkit::io
