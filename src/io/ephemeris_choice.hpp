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

}  // namespace targetkit::io
