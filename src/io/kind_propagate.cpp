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
#include "targetkit/ephemeris/hermite_cache.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/propagation/chosen_model.hpp"

namespace targetkit::io {

namespace {

class PropagateRun final : public ProblemRun {
 public:
  explicit PropagateRun(PropagateSpec spec) : s_(std::move(spec)) {}

  RunOutput solve(const RunContext& /*ctx*/) override {
    RunOutput out;
    auto& r = out.result;
    const auto& m = s_.model;
    const bool cr3bp = m.type == propagation::ModelType::Cr3bp;
    // A CR3BP given by mu alone has no l*, t*: its rows stay nondimensional, and say so.
    const bool nd = cr3bp && s_.cr3bp_system.empty();
    const auto sys = cr3bp && !nd ? dynamics::cr3bp_system(s_.cr3bp_system)
                                  : dynamics::Cr3bpSystem{"custom", m.cr3bp_mu, 1.0, 1.0};
    const double ls = cr3bp ? sys.length_m : 1.0, ts = cr3bp ? sys.time_s : 1.0, vs = ls / ts;
    const double t0 = m.type == propagation::ModelType::Ephemeris ? s_.epoch.tdb_seconds() : 0.0;
    const auto run = propagation::propagate_chosen_model_uniform(
        m, t0, s_.x0, t0 + s_.duration, s_.samples + 1, s_.integrator, s_.stm, s_.events);
    const auto& stats = run.run.stats;
    const double duration = run.t_end - t0;
    if (!s_.events.empty()) {
      nlohmann::json ev = nlohmann::json::array();
      for (const auto& o : run.events) {
        const double t = (o.t - t0) * ts;
        if (nd) {  // a CR3BP given by mu alone: nondimensional, and no epoch
          ev.push_back({{"name", o.name},
                        {"t_nd", t},
                        {"position_nd", {o.x[0], o.x[1], o.x[2]}},
                        {"velocity_nd", {o.x[3], o.x[4], o.x[5]}},
                        {"radius_nd", o.x.head<3>().norm()},
                        {"increasing", o.increasing}});
          continue;
        }
        ev.push_back({{"name", o.name},
                      {"t_s", t},
                      {"epoch", format_epoch(s_.epoch + t, TimeScale::TDB, 6)},
                      {"position_m", {o.x[0] * ls, o.x[1] * ls, o.x[2] * ls}},
                      {"velocity_mps", {o.x[3] * vs, o.x[4] * vs, o.x[5] * vs}},
                      {"radius_m", o.x.head<3>().norm() * ls},
                      {"increasing", o.increasing}});
      }
      out.block["events"] = ev;
    }
    auto& traj = r.trajectory;
    traj.columns = nd ? std::vector<std::string>{"t_nd",  "x_nd",  "y_nd",  "z_nd",
                                                 "vx_nd", "vy_nd", "vz_nd", "r_nd"}
                      : std::vector<std::string>{"t_s",    "x_m",    "y_m",    "z_m",
                                                 "vx_mps", "vy_mps", "vz_mps", "r_m"};
    traj.rows.reserve(run.run.t.size());
    for (std::size_t i = 0; i < run.run.t.size(); ++i) {
      const Vec6& xx = run.run.x[i];
      traj.rows.push_back({(run.run.t[i] - t0) * ts, xx[0] * ls, xx[1] * ls, xx[2] * ls, xx[3] * vs,
                           xx[4] * vs, xx[5] * vs, xx.head<3>().norm() * ls});
    }
    const Mat6 phi = s_.stm ? run.run.final_stm : Mat6(Mat6::Identity());
    if (cr3bp) {
      out.block["jacobi_initial"] = dynamics::Cr3bp(m.cr3bp_mu).jacobi_constant(s_.x0);
      // The system the rows are in (the figures draw the primaries and L1..L5 from it).
      out.block["system"] = {{"name", sys.name}, {"mu", sys.mu}};
      if (!nd) {
        out.block["system"]["length_m"] = sys.length_m;
        out.block["system"]["time_s"] = sys.time_s;
      }
    }
    const auto& last = r.trajectory.rows.back();
    const std::string tu = nd ? "nd" : "s", lu = nd ? "nd" : "m", vu = nd ? "nd" : "mps";
    r.status = SolveStatus::Converged;
    r.iterations = 0;
    r.message = fmt::format("propagated {} {} in {} steps ({} rejected, {} evaluations)",
                            duration * ts, tu, stats.steps, stats.rejected, stats.evaluations);
    nlohmann::json fin = {{"t_" + tu, last[0]},
                          {"position_" + lu, {last[1], last[2], last[3]}},
                          {"velocity_" + vu, {last[4], last[5], last[6]}}};
    out.block["model"] = to_string(m.type);
    if (m.ephemeris) out.block["ephemeris"] = m.ephemeris->name();
    out.block["central_body"] = std::string(to_string(m.central));
    out.block["final_state"] = fin;
    if (!nd) out.block["final_epoch"] = format_epoch(s_.epoch + duration * ts, TimeScale::TDB, 3);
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
    if (!cr3bp) {
      attach_ephemeris(out, [&] {
        return inertial_history(samples, r.maneuvers, m.central, "ICRF",
                                {"targetkit propagate: " + to_string(m.type) + " model"});
      });
    } else {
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

}  // namespace

PropagateSpec parse_propagate(const ScenarioNode& root, const Epoch& epoch) {
  PropagateSpec s;
  s.epoch = epoch;
  auto& m = s.model;
  const auto model = root.child("model");
  m.type =
      propagation::model_type_from_string(model.string("type", {"two_body", "ephemeris", "cr3bp"}));
  const bool cr3bp = m.type == propagation::ModelType::Cr3bp;
  const bool ephemeris = m.type == propagation::ModelType::Ephemeris;
  if (cr3bp) {
    if (model.has("system")) {
      s.cr3bp_system = model.string("system", {"earth-moon"});
      m.cr3bp_mu = dynamics::cr3bp_system(s.cr3bp_system).mu;
    } else {
      m.cr3bp_mu = model.number("mu", Range{0.0, 0.5, true, false});
    }
  } else {
    m.central = parse_body(model.string("central_body", {"earth", "moon"}));
    m.j2 = model.boolean_or("j2", false);
    if (ephemeris) {
      if (model.has("third_bodies")) {
        for (const auto& name : model.strings("third_bodies", {"sun", "earth", "moon"})) {
          const Body b = parse_body(name);
          if (b == m.central) {
            model.fail("third_bodies", fmt::format("'{}' is the central body; list only the "
                                                   "other bodies",
                                                   name));
          }
          m.third_bodies.push_back(b);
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
    require_outside_body(st, "position_km", s.x0.head<3>(), m.central);
    s.duration = root.number("duration_s", Range{0.0, 1e10, true, false});
    if (ephemeris) {
      m.ephemeris = read_ephemeris(model, s.epoch, s.duration);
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
        m.ephemeris = std::make_shared<HermiteEphemerisCache>(m.ephemeris, t0, t1, step);
      }
    }
  }
  s.stm = root.boolean_or("stm", false);
  if (root.has("events")) {
    for (const auto& e : root.children("events")) {
      propagation::EventChoice ev;
      const std::string type =
          cr3bp ? e.string("type", {"y_crossing"})
                : e.string("type", {"periapsis", "apoapsis", "altitude", "y_crossing"});
      for (const auto t : {propagation::EventType::Periapsis, propagation::EventType::Apoapsis,
                           propagation::EventType::Altitude, propagation::EventType::YCrossing}) {
        if (type == propagation::to_string(t)) ev.type = t;
      }
      if (ev.type == propagation::EventType::Altitude)
        ev.altitude_m = e.number("altitude_km", Range{-1e3, 1e7, false, false}) * 1000.0;
      ev.terminal = e.boolean_or("terminal", false);
      s.events.push_back(ev);
    }
  }
  s.samples = root.integer_or("samples", s.samples, 1, 100000);
  if (auto integ = root.child_opt("integrator")) {
    s.integrator.rel_tol =
        integ->number_or("rel_tol", s.integrator.rel_tol, Range{1e-15, 1e-3, false, false});
    s.integrator.abs_tol =
        integ->number_or("abs_tol", s.integrator.abs_tol, Range{1e-18, 1.0, false, false});
  }
  return s;
}

namespace {

std::unique_ptr<ProblemRun> load_propagate(const ScenarioNode& root, const Epoch& epoch) {
  return std::make_unique<PropagateRun>(parse_propagate(root, epoch));
}

}  // namespace

KindHandler kind_propagate() {
  return {"propagate", "propagate a state (and optionally its STM) in a chosen model",
          &load_propagate};
}

}  // namespace targetkit::io
