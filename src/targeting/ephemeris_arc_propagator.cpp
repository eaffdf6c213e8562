#include "targetkit/targeting/ephemeris_arc_propagator.hpp"

#include <fmt/format.h>

#include <utility>

#include "targetkit/core/error.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"

namespace targetkit::targeting {

dynamics::EphemerisModelOptions sun_earth_moon_options(Body central, bool sun) {
  if (central != Body::Earth && central != Body::Moon)
    throw InputError("the Sun-Earth-Moon ephemeris model is centred on the Earth or the Moon");
  dynamics::EphemerisModelOptions mo;
  mo.central = central;
  mo.third_bodies = {central == Body::Earth ? Body::Moon : Body::Earth};
  if (sun) mo.third_bodies.push_back(Body::Sun);
  return mo;
}

std::shared_ptr<const ArcPropagator> make_ephemeris_propagator(
    std::shared_ptr<const Ephemeris> ephemeris, Body central, bool sun,
    const propagation::IntegratorOptions& integrator) {
  if (!ephemeris) throw InputError("ephemeris model: the ephemeris is null");
  const dynamics::EphemerisModelOptions mo = sun_earth_moon_options(central, sun);
  const std::string desc = fmt::format(
      "Sun-Earth-Moon point-mass ephemeris model, centre {}, third bodies {}{} ({})",
      to_string(central), to_string(mo.third_bodies[0]), sun ? " sun" : "", ephemeris->name());
  // The model keeps a raw pointer to the ephemeris; the deleter's copy of the shared pointer
  // keeps the ephemeris alive as long as the propagator.
  auto* prop = new ModelArcPropagator<dynamics::EphemerisModel>(
      dynamics::EphemerisModel(ephemeris.get(), mo), integrator, desc);
  return {prop, [ephemeris = std::move(ephemeris)](const ArcPropagator* p) { delete p; }};
}

}  // namespace targetkit::targeting
