#include "targetkit/targeting/kepler_arc_propagator.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/gravity.hpp"
#include "targetkit/propagation/kepler.hpp"

namespace targetkit::targeting {

KeplerArcPropagator::KeplerArcPropagator(double gm) : gm_(gm) {
  if (!(gm > 0.0) || !std::isfinite(gm)) {
    throw InputError(fmt::format("Kepler arc propagator: gm must be > 0 and finite, got {}", gm));
  }
}

ArcEnd KeplerArcPropagator::propagate(double t0, const Vec6& x0, double t1, bool with_stm) const {
  ArcEnd end;
  if (with_stm) {
    const auto r = propagation::kepler_propagate_with_stm(gm_, x0, t1 - t0);
    end.x = r.x;
    end.stm = r.stm;
  } else {
    end.x = propagation::kepler_propagate(gm_, x0, t1 - t0);
  }
  return end;
}

Vec6 KeplerArcPropagator::derivative(double /*t*/, const Vec6& x) const {
  Vec6 d;
  d << x.tail<3>(), dynamics::point_mass_acceleration(gm_, x.head<3>());
  return d;
}

std::string KeplerArcPropagator::description() const {
  return fmt::format("two-body closed form (Kepler, gm {:.9g} m^3/s^2)", gm_);
}

}  // namespace targetkit::targeting
