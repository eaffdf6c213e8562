// Propagation in a force model chosen at run time (propagation/chosen_model.hpp).
#include "targetkit/propagation/chosen_model.hpp"

#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/two_body.hpp"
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

template <class Model>
ChosenModelPropagation run(const Model& model, double t0, const Vec6& x0, double t1,
                           const std::vector<double>& times, const IntegratorOptions& options,
                           bool with_stm) {
  const auto r = propagate_sampled(model, t0, x0, t1, times, options, with_stm);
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

}  // namespace

ChosenModelPropagation propagate_chosen_model(const ModelChoice& m, double t0, const Vec6& x0,
                                              double t1, const std::vector<double>& times,
                                              const IntegratorOptions& options, bool with_stm) {
  switch (m.type) {
    case ModelType::Cr3bp:
      return run(dynamics::Cr3bp(m.cr3bp_mu), t0, x0, t1, times, options, with_stm);
    case ModelType::TwoBody: {
      require_earth_or_moon(m.central);
      if (!m.third_bodies.empty()) {
        throw InputError("third_bodies: the two_body model has none (use the ephemeris model)");
      }
      const auto& b = body_data(m.central);
      const dynamics::TwoBody model =
          m.j2 ? dynamics::TwoBody(b.gm, b.j2, b.radius) : dynamics::TwoBody(b.gm);
      return run(model, t0, x0, t1, times, options, with_stm);
    }
    case ModelType::Ephemeris: {
      dynamics::EphemerisModelOptions o;
      o.central = m.central;
      o.third_bodies = m.third_bodies;
      o.central_j2 = m.j2;
      const dynamics::EphemerisModel model(m.ephemeris.get(), o);
      return run(model, t0, x0, t1, times, options, with_stm);
    }
  }
  throw InputError("model: unknown model type");
}

}  // namespace targetkit::propagation
