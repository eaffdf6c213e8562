#pragma once
/// @file Selecting an ephemeris by the name used in scenario files.
#include <memory>
#include <string_view>

#include "targetkit/ephemeris/ephemeris.hpp"

namespace targetkit {

/// "analytic" -> AnalyticEphemeris; "spk:PATH" -> SpkEphemeris reading the JPL SPK kernel at
/// PATH (as given: a scenario resolves it against its own directory first).
/// @throws InputError for an unknown name, an empty path, or as SpkEphemeris (missing file,
/// not an SPK kernel).
std::unique_ptr<Ephemeris> make_ephemeris(std::string_view model);

}  // namespace targetkit
