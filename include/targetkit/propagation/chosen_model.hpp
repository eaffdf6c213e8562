#pragma once
/// @file Propagation in a force model chosen at run time (two-body with optional J2, the
/// Sun-Earth-Moon point-mass ephemeris model, the CR3BP): the models of the `propagate`
/// problem kind, for callers that pick one by value (the Python module's propagate()). One
/// propagation with samples from the DOP853 dense output (propagate_sampled), optionally with
/// events located on the way (propagate_chosen_model_uniform: the `propagate` kind's one entry).
#include <memory>
#include <string>
#include <vector>

#include "targetkit/core/body.hpp"
#include "targetkit/core/types.hpp"
#include "targetkit/ephemeris/ephemeris.hpp"
#include "targetkit/propagation/integrator.hpp"

namespace targetkit::propagation {

/// The force models a ModelChoice can name.
enum class ModelType {
  TwoBody,    ///< point mass of `central` (+ its J2 about ICRF z); SI, inertial axes, seconds
  Ephemeris,  ///< dynamics::EphemerisModel: `central` + `third_bodies` from `ephemeris`; SI, ICRF
  Cr3bp       ///< dynamics::Cr3bp with mass ratio `cr3bp_mu`; nondimensional, rotating frame
};
/// "two_body", "ephemeris", "cr3bp".
std::string to_string(ModelType type);
/// @throws InputError naming the valid spellings.
ModelType model_type_from_string(const std::string& text);

/// A force model by value.
struct ModelChoice {
  ModelType type = ModelType::TwoBody;
  Body central = Body::Earth;      ///< TwoBody, Ephemeris: Earth or Moon (body_data GM, radius)
  bool j2 = false;                 ///< TwoBody, Ephemeris: add the central body's J2
  std::vector<Body> third_bodies;  ///< Ephemeris: the other bodies (Sun, Earth, Moon)
  /// Ephemeris: the source of the third bodies' positions (kept alive by this value).
  std::shared_ptr<const Ephemeris> ephemeris;
  double cr3bp_mu = 0.0;  ///< Cr3bp: m2 / (m1 + m2), in (0, 0.5]
};

/// States (and STMs) at the requested times of one propagation, and its end.
struct ChosenModelPropagation {
  std::vector<double> t;  ///< the requested times (model time: see propagate_chosen_model)
  std::vector<Vec6> x;    ///< state at each time (model units and frame)
  std::vector<Mat6> stm;  ///< Phi(t, t0) at each time; empty without the STM
  Vec6 final_state = Vec6::Zero();
  Mat6 final_stm = Mat6::Zero();  ///< Phi(t1, t0); zero without the STM
  IntegrationStats stats;
};

/// Propagates x0 at t0 to t1 in the chosen model and returns the states at `times` (ordered
/// from t0 towards t1, inside [t0, t1]; see propagate_sampled). Model time is seconds for
/// TwoBody (any origin), TDB seconds since J2000 for Ephemeris (Epoch::tdb_seconds()), and
/// nondimensional for Cr3bp. With `with_stm` also Phi(t, t0).
/// @throws InputError for an invalid choice (a central body other than Earth or Moon, a third
/// body equal to the central one, no ephemeris for third bodies, mu outside (0, 0.5]), bad
/// times or options; NumericalError if the integrator fails.
ChosenModelPropagation propagate_chosen_model(const ModelChoice& model, double t0, const Vec6& x0,
                                              double t1, const std::vector<double>& times,
                                              const IntegratorOptions& options = {},
                                              bool with_stm = false);

/// The events a chosen-model propagation can locate (on the dense output, to 1e-9 relative in
/// time; propagation/events.hpp).
enum class EventType {
  Periapsis,  ///< r.v goes from < 0 to >= 0 (TwoBody, Ephemeris: about the central body)
  Apoapsis,   ///< r.v goes from > 0 to <= 0 (TwoBody, Ephemeris)
  Altitude,   ///< |r| = central body radius + altitude_m, either way (TwoBody, Ephemeris)
  YCrossing   ///< y = 0, either way (any model; the CR3BP's x-z plane crossing)
};
/// "periapsis", "apoapsis", "altitude", "y_crossing".
std::string to_string(EventType type);

/// One requested event.
struct EventChoice {
  EventType type = EventType::Periapsis;
  double altitude_m = 0.0;  ///< Altitude: above the central body's radius (body_data), m
  bool terminal = false;    ///< stop the propagation at its first occurrence
};

/// One located event.
struct EventHit {
  std::size_t index = 0;  ///< position in the requested list
  std::string name;       ///< to_string(type); altitude: "altitude 120.000 km"
  double t = 0.0;         ///< model time
  Vec6 x = Vec6::Zero();  ///< model units and frame
  bool increasing = false;
};

/// A uniformly sampled propagation and the events located on it.
struct UniformChosenPropagation {
  ChosenModelPropagation run;    ///< `count` samples from t0 to t_end inclusive
  std::vector<EventHit> events;  ///< in time order
  bool terminated = false;       ///< a terminal event ended the propagation
  double t_end = 0.0;            ///< t1, or the terminal event's time
};

/// Locates `events` from t0 towards t1 (when any are requested), ends the propagation at the
/// first terminal one, then samples `count` >= 2 uniformly spaced states (and STMs with
/// `with_stm`) from t0 to the end in one propagation, so that the steps do not depend on
/// `count`. Model time and units as propagate_chosen_model.
/// @throws InputError as propagate_chosen_model, for count < 2, and for an apse or altitude
/// event in the CR3BP (no central body); NumericalError if the integrator fails.
UniformChosenPropagation propagate_chosen_model_uniform(
    const ModelChoice& model, double t0, const Vec6& x0, double t1, int count,
    const IntegratorOptions& options = {}, bool with_stm = false,
    const std::vector<EventChoice>& events = {});

}  // namespace targetkit::propagation
