// Problem kind `propagate`: a state propagated in a chosen model for a duration, optionally
// with its state transition matrix. Scenario keys: docs/scenarios.md#propagate.
#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "ephemeris_choice.hpp"
#include "kinds.hpp"
#include "oem_export.hpp"
#include "targetkit/core/body.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/dynamics/ephemeris_model.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"
#include "targetkit/propagation/events.hpp"
#include "targetkit/propagation/propagator.hpp"
#include "targetkit/propagation/sampling.hpp"

namespace targetkit::io {

namespace {

using propagation::IntegratorOptions;

/// An event requested in the scenario (located on the dense output, 1e-9 relative in time).
struct EventSpec {
  std::string type;  // periapsis | apoapsis | altitude | y_crossing
  double altitude_m = 0.0;
  bool terminal = false;
};

struct PropagateSpec {
  std::vector<EventSpec> events;
  std::string model;  // two_body | ephemeris | cr3bp
  Body central = Body::Earth;
  bool j2 = false;
  std::vector<Body> third_bodies;
  std::shared_ptr<const Ephemeris> ephemeris;  // for the ephemeris model (cached when asked)
  std::string cr3bp_system;
  double cr3bp_mu = 0.0;
  Epoch epoch;
  Vec6 x0 = Vec6::Zero();  // SI (or nondimensional for cr3bp)
  double duration = 0.0;   // s (or nondimensional for cr3bp)
  bool stm = false;
  int samples = 200;
  IntegratorOptions integrator;
};

/// Propagates once over the whole duration and records `samples` + 1 uniformly spaced states
/// from the integrator's dense output (the step sequence does not depend on `samples`); returns
/// the final STM.
template <class Model>
Mat6 run_samples(const Model& model, double t0, const PropagateSpec& s, double length_scale,
                 double time_scale, double vel_scale, SolveResult& result,
                 propagation::IntegrationStats& stats, bool nondimensional = false) {
  auto& traj = result.trajectory;
  // A CR3BP given by mu alone has no l*, t*: its rows stay nondimensional, and say so.
  traj.columns = nondimensional ? std::vector<std::string>{"t_nd",  "x_nd",  "y_nd",  "z_nd",
                                                           "vx_nd", "vy_nd", "vz_nd", "r_nd"}
                                : std::vector<std::string>{"t_s",    "x_m",    "y_m",    "z_m",
                                                           "vx_mps", "vy_mps", "vz_mps", "r_m"};
  const auto run = propagation::propagate_uniform(
      model, t0, typename Model::State(s.x0), t0 + s.duration, s.samples + 1, s.integrator, s.stm);
  traj.rows.reserve(run.samples.size());
  for (const auto& p : run.samples) {
    const Vec6& xx = p.x;
    traj.rows.push_back({(p.t - t0) * time_scale, xx[0] * length_scale, xx[1] * length_scale,
                         xx[2] * length_scale, xx[3] * vel_scale, xx[4] * vel_scale,
                         xx[5] * vel_scale, xx.head<3>().norm() * length_scale});
  }
  stats.steps += run.final.stats.steps;
  stats.rejected += run.final.stats.rejected;
  stats.evaluations += run.final.stats.evaluations;
  return s.stm ? Mat6(run.final.stm) : Mat6(Mat6::Identity());
}

/// Locates the requested events over the whole duration; shortens `s.duration` at a terminal one.
template <class Model>
nlohmann::json run_events(const Model& model, double t0, PropagateSpec& s, double body_radius,
                          double length_scale, double time_scale, const Epoch& epoch) {
  using State = typename Model::State;
  std::vector<propagation::Event<Model>> events;
  for (const auto& e : s.events) {
    propagation::Event<Model> ev;
    ev.name = e.type;
    ev.terminal = e.terminal;
    if (e.type == "periapsis" || e.type == "apoapsis") {
      ev.g = [](double, const State& x) { return x.template head<3>().dot(x.template tail<3>()); };
      ev.direction = e.type == "periapsis" ? propagation::EventDirection::Increasing
                                           : propagation::EventDirection::Decreasing;
    } else if (e.type == "altitude") {
      const double r = (body_radius + e.altitude_m) / length_scale;
      ev.g = [r](double, const State& x) { return x.template head<3>().norm() - r; };
      ev.name = fmt::format("altitude {:.3f} km", e.altitude_m / 1000.0);
    } else {
      ev.g = [](double, const State& x) { return x[1]; };
    }
    events.push_back(ev);
  }
  propagation::EventOptions eo;
  eo.interior_checks = 4;
  auto r = propagation::propagate_with_events(model, t0, State(s.x0), t0 + s.duration, events,
                                              s.integrator, false, eo);
  nlohmann::json out = nlohmann::json::array();
  for (const auto& o : r.occurrences) {
    const double ts = (o.t - t0) * time_scale;
    const double vs = length_scale / time_scale;
    out.push_back(
        {{"name", events[o.index].name},
         {"t_s", ts},
         {"epoch", format_epoch(epoch + ts, TimeScale::TDB, 6)},
         {"position_m", {o.x[0] * length_scale, o.x[1] * length_scale, o.x[2] * length_scale}},
         {"velocity_mps", {o.x[3] * vs, o.x[4] * vs, o.x[5] * vs}},
         {"radius_m", o.x.template head<3>().norm() * length_scale},
         {"increasing", o.increasing}});
  }
  if (r.terminated) s.duration = r.t_final - t0;
  return out;
}

class PropagateRun final : public ProblemRun {
 public:
  explicit PropagateRun(PropagateSpec spec) : s_(std::move(spec)) {}

  RunOutput solve(const RunContext& /*ctx*/) override {
    RunOutput out;
    auto& r = out.result;
    propagation::IntegrationStats stats;
    Mat6 phi = Mat6::Identity();
    double ls = 1.0, ts = 1.0;
    if (s_.model == "cr3bp") {
      const auto sys = s_.cr3bp_system.empty()
                           ? dynamics::Cr3bpSystem{"custom", s_.cr3bp_mu, 1.0, 1.0}
                           : dynamics::cr3bp_system(s_.cr3bp_system);
      ls = sys.length_m;
      ts = sys.time_s;
      dynamics::Cr3bp model(sys.mu);
      if (!s_.events.empty())
        out.block["events"] = run_events(model, 0.0, s_, 0.0, ls, ts, s_.epoch);
      phi = run_samples(model, 0.0, s_, ls, ts, ls / ts, r, stats, s_.cr3bp_system.empty());
      out.block["jacobi_initial"] = model.jacobi_constant(s_.x0);
      // The system the rows are in (the figures draw the primaries and L1..L5 from it).
      out.block["system"] = {{"name", sys.name}, {"mu", sys.mu}};
      if (!s_.cr3bp_system.empty()) {
        out.block["system"]["length_m"] = sys.length_m;
        out.block["system"]["time_s"] = sys.time_s;
      }
    } else if (s_.model == "two_body") {
      const auto& b = body_data(s_.central);
      const dynamics::TwoBody model =
          s_.j2 ? dynamics::TwoBody(b.gm, b.j2, b.radius) : dynamics::TwoBody(b.gm);
      if (!s_.events.empty())
        out.block["events"] = run_events(model, 0.0, s_, b.radius, 1.0, 1.0, s_.epoch);
      phi = run_samples(model, 0.0, s_, 1.0, 1.0, 1.0, r, stats);
    } else {
      dynamics::EphemerisModelOptions o;
      o.central = s_.central;
      o.third_bodies = s_.third_bodies;
      o.central_j2 = s_.j2;
      dynamics::EphemerisModel model(s_.ephemeris.get(), o);
      if (!s_.events.empty()) {
        out.block["events"] = run_events(model, s_.epoch.tdb_seconds(), s_,
                                         body_data(s_.central).radius, 1.0, 1.0, s_.epoch);
      }
      phi = run_samples(model, s_.epoch.tdb_seconds(), s_, 1.0, 1.0, 1.0, r, stats);
    }
    const auto& last = r.trajectory.rows.back();
    // A CR3BP given by mu alone is propagated and reported nondimensional (no l*, t*).
    const bool nd = s_.model == "cr3bp" && s_.cr3bp_system.empty();
    const std::string tu = nd ? "nd" : "s", lu = nd ? "nd" : "m", vu = nd ? "nd" : "mps";
    r.status = SolveStatus::Converged;
    r.iterations = 0;
    r.message = fmt::format("propagated {} {} in {} steps ({} rejected, {} evaluations)",
                            s_.duration * ts, tu, stats.steps, stats.rejected, stats.evaluations);
    nlohmann::json fin = {{"t_" + tu, last[0]},
                          {"position_" + lu, {last[1], last[2], last[3]}},
                          {"velocity_" + vu, {last[4], last[5], last[6]}}};
    out.block["model"] = s_.model;
    if (s_.ephemeris) out.block["ephemeris"] = s_.ephemeris->name();
    out.block["central_body"] = std::string(to_string(s_.central));
    out.block["final_state"] = fin;
    if (!nd)
      out.block["final_epoch"] = format_epoch(s_.epoch + s_.duration * ts, TimeScale::TDB, 3);
    out.block["integrator"] = {{"rel_tol", s_.integrator.rel_tol},
                               {"abs_tol", s_.integrator.abs_tol},
                               {"steps", stats.steps},
                               {"rejected_steps", stats.rejected},
                               {"evaluations", stats.evaluations}};
    if (s_.stm) {
      nlohmann::json rows = nlohmann::json::array();
      for (int i = 0; i < 6; ++i) {
        nlohmann::json row = nlohmann::json::array();
        for (int j = 0; j < 6; ++j) row.push_back(phi(i, j));
        rows.push_back(row);
      }
      out.block["stm"] = rows;
      out.block["stm_determinant"] = phi.determinant();
    }
    out.summary.push_back(fmt::format("final position [{}]: {:.6f} {:.6f} {:.6f}", nd ? "nd" : "m",
                                      last[1], last[2], last[3]));
    out.summary.push_back(fmt::format("final velocity [{}]: {:.9f} {:.9f} {:.9f}",
                                      nd ? "nd" : "m/s", last[4], last[5], last[6]));
    if (nd) {
      out.no_ephemeris_reason = "a CR3BP given by mu alone has no l*, t* (name a model.system)";
      return out;
    }
    const auto samples = table_samples(r.trajectory, s_.epoch);
    if (s_.model != "cr3bp") {
      attach_ephemeris(out, [&] {
        return inertial_history(samples, r.maneuvers, s_.central, "ICRF",
                                {"targetkit propagate: " + s_.model + " model"});
      });
    } else {
      const auto sys = dynamics::cr3bp_system(s_.cr3bp_system);
      attach_ephemeris(out, [&] {
        return cr3bp_earth_history(samples, r.maneuvers, {sys.mu, sys.length_m, sys.time_s},
                                   s_.cr3bp_system, s_.epoch, {"targetkit propagate: cr3bp model"});
      });
    }
    return out;
  }

 private:
  PropagateSpec s_;
};

std::unique_ptr<ProblemRun> load_propagate(const ScenarioNode& root, const Epoch& epoch) {
  PropagateSpec s;
  s.epoch = epoch;
  const auto model = root.child("model");
  s.model = model.string("type", {"two_body", "ephemeris", "cr3bp"});
  const bool cr3bp = s.model == "cr3bp";
  if (cr3bp) {
    if (model.has("system")) {
      s.cr3bp_system = model.string("system", {"earth-moon"});
    } else {
      s.cr3bp_mu = model.number("mu", Range{0.0, 0.5, true, false});
    }
  } else {
    s.central = parse_body(model.string("central_body", {"earth", "moon"}));
    s.j2 = model.boolean_or("j2", false);
    if (s.model == "ephemeris") {
      if (model.has("third_bodies")) {
        for (const auto& name : model.strings("third_bodies", {"sun", "earth", "moon"})) {
          const Body b = parse_body(name);
          if (b == s.central) {
            model.fail("third_bodies", fmt::format("'{}' is the central body; list only the "
                                                   "other bodies",
                                                   name));
          }
          s.third_bodies.push_back(b);
        }
      }
    }
  }
  const auto st = root.child("initial_state");
  if (cr3bp) {
    st.accept({"frame"});
    if (st.has("frame")) (void)st.string("frame", {"rotating"});
    s.x0.head<3>() = st.vec3("position_nd");
    s.x0.tail<3>() = st.vec3("velocity_nd");
    s.duration = root.number("duration_nd", Range::positive());
  } else {
    read_inertial_frame(st);
    s.x0.head<3>() = st.vec3("position_km") * 1000.0;
    s.x0.tail<3>() = st.vec3("velocity_kmps") * 1000.0;
    require_outside_body(st, "position_km", s.x0.head<3>(), s.central);
    s.duration = root.number("duration_s", Range{0.0, 1e10, true, false});
    if (s.model == "ephemeris") {
      s.ephemeris = read_ephemeris(model, s.epoch, s.duration);
      const double step = read_cache_step(model, HermiteEphemerisCache::kDefaultStep);
      if (step > 0.0) {
        // The cache spans the flight and a day on either side (for the integrator's trial
        // steps); its node count is bounded, as every allocation sized from input.
        constexpr double kMargin = 86400.0;
        constexpr double kMaxNodes = 1e6;
        const double t0 = s.epoch.tdb_seconds() - kMargin;
        const double t1 = s.epoch.tdb_seconds() + s.duration + kMargin;
        if ((t1 - t0) / step > kMaxNodes) {
          model.fail("ephemeris_cache_step_s",
                     fmt::format("a cache over {:.0f} days at {:g} s spacing would hold more than "
                                 "{:.0e} nodes; give a larger spacing, or 0 for no cache",
                                 (t1 - t0) / 86400.0, step, kMaxNodes));
        }
        s.ephemeris = std::make_shared<HermiteEphemerisCache>(s.ephemeris, t0, t1, step);
      }
    }
  }
  s.stm = root.boolean_or("stm", false);
  if (root.has("events")) {
    for (const auto& e : root.children("events")) {
      EventSpec ev;
      ev.type = cr3bp ? e.string("type", {"y_crossing"})
                      : e.string("type", {"periapsis", "apoapsis", "altitude", "y_crossing"});
      if (ev.type == "altitude")
        ev.altitude_m = e.number("altitude_km", Range{-1e3, 1e7, false, false}) * 1000.0;
      ev.terminal = e.boolean_or("terminal", false);
      s.events.push_back(ev);
    }
  }
  s.samples = root.integer_or("samples", 200, 1, 100000);
  if (auto integ = root.child_opt("integrator")) {
    s.integrator.rel_tol = integ->number_or("rel_tol", 1e-12, Range{1e-15, 1e-3, false, false});
    s.integrator.abs_tol = integ->number_or("abs_tol", 1e-12, Range{1e-18, 1.0, false, false});
  }
  return std::make_unique<PropagateRun>(s);
}

}  // namespace

KindHandler kind_propagate() {
  return {"propagate", "propagate a state (and optionally its STM) in a chosen model",
          &load_propagate};
}

}  // namespace targetkit::io
