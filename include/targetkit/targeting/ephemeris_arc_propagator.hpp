#pragma once
/// @file The Sun-Earth-Moon point-mass ephemeris model as an arc propagator, shared by the
/// Orion TEI case (tei.hpp) and user-posed problems (custom_problem.hpp): centred on the Earth
/// or the Moon, the other of the two and optionally the Sun as third bodies, ICRF axes, SI
/// units, patch-point epochs in TDB seconds since J2000.
#include <memory>

#include "targetkit/core/body.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/propagation/integrator.hpp"
#include "targetkit/targeting/arc_propagator.hpp"

namespace targetkit::targeting {

/// Model options: `central` (Earth or Moon), the other of the two, and the Sun when `sun`.
/// @throws InputError for another central body.
dynamics::EphemerisModelOptions sun_earth_moon_options(Body central, bool sun);

/// The propagator of that model on `ephemeris` (kept alive by the propagator), described as
/// "Sun-Earth-Moon point-mass ephemeris model, centre ..., third bodies ... (ephemeris name)".
/// @throws InputError for a null ephemeris, another central body or invalid integrator options.
std::shared_ptr<const ArcPropagator> make_ephemeris_propagator(
    std::shared_ptr<const Ephemeris> ephemeris, Body central, bool sun,
    const propagation::IntegratorOptions& integrator);

}  // namespace targetkit::targeting
