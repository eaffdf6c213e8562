// model.ephemeris: analytic or spk:PATH.
#include "ephemeris_choice.hpp"

#include <fmt/format.h>

#include "targetkit/core/error.hpp"
#include "targetkit/ephemeris/factory.hpp"

namespace targetkit::io {

std::shared_ptr<const Ephemeris> read_ephemeris(const ScenarioNode& model, const Epoch& epoch,
                                                double span_s) {
  std::string name = model.string_or("ephemeris", "analytic");
  if (name != "analytic" && name.rfind("spk:", 0) != 0) {
    model.fail("ephemeris", fmt::format("'{}' is not known: expected 'analytic' or 'spk:PATH' (a "
                                        "JPL SPK kernel, e.g. spk:de440s.bsp)",
                                        name));
  }
  if (name.rfind("spk:", 0) == 0 && name.size() > 4)
    name = "spk:" + model.relative_file("ephemeris", name.substr(4));
  try {
    std::shared_ptr<const Ephemeris> eph = make_ephemeris(name);
    for (const Epoch& t : {epoch, epoch + span_s}) {
      (void)eph->state(Body::Moon, Body::Earth, t);
      (void)eph->state(Body::Sun, Body::Earth, t);
    }
    return eph;
  } catch (const InputError& e) {
    model.fail("ephemeris", e.what());
  }
}

double read_cache_step(const ScenarioNode& model, double default_step) {
  const double step =
      model.number_or("ephemeris_cache_step_s", default_step, Range::closed(0.0, 86400.0));
  if (step != 0.0 && step < 60.0) {
    model.fail(
        "ephemeris_cache_step_s",
        fmt::format("expected 0 (no cache) or a spacing in [60, 86400] s, found {:g}", step));
  }
  return step;
}

}  // namespace targetkit::io
