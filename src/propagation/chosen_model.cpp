// Propagation in a force model chosen at run time (propagation/chosen_model.hpp).
#include "targetkit/propagation/chosen_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <type_traits>

#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/propagation/events.hpp"
#include "targetkit/propagation/sampling.hpp"

namespace targetkit::propagation {

std::string to_string(ModelType type) {
  switch (type) {
    case ModelType::TwoBody:
      return "two_body";
    case ModelType::Ephemeris:
      return "ephemeris";
    case ModelType::Cr3bp:
      return "cr3bp";
  }
  return "two_body";
}

ModelType model_type_from_string(const std::string& text) {
  for (const ModelType t : {ModelType::TwoBody, ModelType::Ephemeris, ModelType::Cr3bp}) {
    if (text == to_string(t)) return t;
  }
  throw InputError("model: '" + text + "' is not known: expected two_body, ephemeris or cr3bp");
}

namespace {

/// The states (and STMs) of a sampled propagation as a ChosenModelPropagation.
template <class Sampled>
ChosenModelPropagation to_chosen(const Sampled& r, bool with_stm) {
  ChosenModelPropagation out;
  out.t.reserve(r.samples.size());
  out.x.reserve(r.samples.size());
  if (with_stm) out.stm.reserve(r.samples.size());
  for (const auto& s : r.samples) {
    out.t.push_back(s.t);
    out.x.push_back(s.x);
    if (with_stm) out.stm.push_back(s.stm);
  }
  out.final_state = r.final.x;
  out.final_stm = r.final.stm;
  out.stats = r.final.stats;
  return out;
}

void require_earth_or_moon(Body b) {
  if (b != Body::Earth && b != Body::Moon) {
    throw InputError("central_body: expected earth or moon, got " + std::string(to_string(b)));
  }
}

/// Builds the chosen model (the one place its construction lives) and calls f(model).
template <class F>
auto with_model(const ModelChoice& m, F&& f) {
  switch (m.type) {
    case ModelType::Cr3bp:
      return f(dynamics::Cr3bp(m.cr3bp_mu));
    case ModelType::TwoBody: {
      require_earth_or_moon(m.central);
      if (!m.third_bodies.empty()) {
        throw InputError("third_bodies: the two_body model has none (use the ephemeris model)");
      }
      const auto& b = body_data(m.central);
      const dynamics::TwoBody model =
          m.j2 ? dynamics::TwoBody(b.gm, b.j2, b.radius) : dynamics::TwoBody(b.gm);
      return f(model);
    }
    case ModelType::Ephemeris: {
      dynamics::EphemerisModelOptions o;
      o.central = m.central;
      o.third_bodies = m.third_bodies;
      o.central_j2 = m.j2;
      const dynamics::EphemerisModel model(m.ephemeris.get(), o);
      return f(model);
    }
  }
  throw InputError("model: unknown model type");
}

/// The event functions of the requested events in `model` (a central body of `radius` m).
template <class Model>
std::vector<Event<Model>> event_functions(const std::vector<EventChoice>& events, ModelType type,
                                          double radius) {
  using State = typename Model::State;
  std::vector<Event<Model>> out;
  out.reserve(events.size());
  for (const auto& e : events) {
    if (type == ModelType::Cr3bp && e.type != EventType::YCrossing) {
      throw InputError("events: a " + to_string(e.type) +
                       " event needs a central body; the cr3bp model has y_crossing only");
    }
    Event<Model> ev;
    ev.name = to_string(e.type);
    ev.terminal = e.terminal;
    switch (e.type) {
      case EventType::Periapsis:
      case EventType::Apoapsis:
        ev.g = [](double, const State& x) {
          return x.template head<3>().dot(x.template tail<3>());
        };
        ev.direction = e.type == EventType::Periapsis ? EventDirection::Increasing
                                                      : EventDirection::Decreasing;
        break;
      case EventType::Altitude: {
        if (!std::isfinite(e.altitude_m) || !(radius + e.altitude_m > 0.0)) {
          throw InputError("events: altitude " + message_number(e.altitude_m) +
                           " m is not above the central body's centre");
        }
        const double r = radius + e.altitude_m;
        ev.g = [r](double, const State& x) { return x.template head<3>().norm() - r; };
        ev.name = fmt::format("altitude {:.3f} km", e.altitude_m / 1000.0);
        break;
      }
      case EventType::YCrossing:
        ev.g = [](double, const State& x) { return x[1]; };
        break;
    }
    out.push_back(std::move(ev));
  }
  return out;
}

}  // namespace

std::string to_string(EventType type) {
  switch (type) {
    case EventType::Periapsis:
      return "periapsis";
    case EventType::Apoapsis:
      return "apoapsis";
    case EventType::Altitude:
      return "altitude";
    case EventType::YCrossing:
      return "y_crossing";
  }
  return "periapsis";
}

ChosenModelPropagation propagate_chosen_model(const ModelChoice& m, double t0, const Vec6& x0,
                                              double t1, const std::vector<double>& times,
                                              const IntegratorOptions& options, bool with_stm) {
  return with_model(m, [&](const auto& model) {
    return to_chosen(propagate_sampled(model, t0, x0, t1, times, options, with_stm), with_stm);
  });
}

UniformChosenPropagation propagate_chosen_model_uniform(const ModelChoice& m, double t0,
                                                        const Vec6& x0, double t1, int count,
                                                        const IntegratorOptions& options,
                                                        bool with_stm,
                                                        const std::vector<EventChoice>& events) {
  return with_model(m, [&](const auto& model) {
    using Model = std::decay_t<decltype(model)>;
    UniformChosenPropagation out;
    out.t_end = t1;
    if (!events.empty()) {
      const double radius = m.type == ModelType::Cr3bp ? 0.0 : body_data(m.central).radius;
      const auto fns = event_functions<Model>(events, m.type, radius);
      EventOptions eo;
      eo.interior_checks = 4;  // two crossings inside one step are still seen
      const auto r = propagate_with_events(model, t0, x0, t1, fns, options, false, eo);
      out.events.reserve(r.occurrences.size());
      for (const auto& o : r.occurrences) {
        const auto i = static_cast<std::size_t>(o.index);
        out.events.push_back({i, fns[i].name, o.t, o.x, o.increasing});
      }
      out.terminated = r.terminated;
      if (r.terminated) out.t_end = r.t_final;
    }
    out.run =
        to_chosen(propagate_uniform(model, t0, x0, out.t_end, count, options, with_stm), with_stm);
    return out;
  });
}

}  // namespace targetkit::propagation
