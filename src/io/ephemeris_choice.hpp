#pragma once
// The `model.ephemeris` key of a scenario: "analytic" (default) or "spk:PATH" (a JPL SPK kernel,
// PATH relative to the scenario file). Private to io.
#include <memory>

#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/io/scenario.hpp"

namespace targetkit::io {

/// Reads `model.ephemeris` and builds the ephemeris, checking that it gives the Moon and the Sun
/// relative to the Earth at `epoch` and at `epoch + span_s` (so that a kernel without a body or
/// not covering the flight is bad input at load, named with the key).
/// @throws InputError naming the file, line and key.
std::shared_ptr<const Ephemeris> read_ephemeris(const ScenarioNode& model, const Epoch& epoch,
                                                double span_s);

/// Reads `model.ephemeris_cache_step_s`, the node spacing of the Hermite cache of the ephemeris
/// (ephemeris/hermite_cache.hpp): 0 (no cache) or [60, 86400] s; `default_step` when absent.
/// A spacing below a minute only costs memory and time, and a denormal one never ends.
/// @throws InputError naming the file, line and key.
double read_cache_step(const ScenarioNode& model, double default_step);

}  // namespace targetkit::io
