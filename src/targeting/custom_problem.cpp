#include "targetkit/targeting/custom_problem.hpp"

#include <fmt/format.h>

#include <memory>

#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/dynamics/two_body.hpp"
#include "targetkit/ephemeris/hermite_cache.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/ephemeris_arc_propagator.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"

namespace targetkit::targeting {
namespace {

std::shared_ptr<const ArcPropagator> make_propagator(const CustomProblemSpec& spec,
                                                     std::string& description) {
  using Type = CustomModelSpec::Type;
  const CustomModelSpec& m = spec.model;
  if (m.type == Type::Ephemeris) {
    if (!m.ephemeris) throw InputError("custom problem: the ephemeris model has no ephemeris");
    std::shared_ptr<const Ephemeris> eph = m.ephemeris;
    if (m.ephemeris_cache_step_s > 0.0 && !spec.points.empty()) {
      eph = std::make_shared<HermiteEphemerisCache>(eph, spec.points.front().t - 2.0 * 86400.0,
                                                    spec.points.back().t + 2.0 * 86400.0,
                                                    m.ephemeris_cache_step_s);
    }
    auto prop = make_ephemeris_propagator(eph, m.central, m.sun, m.integrator);
    description = prop->description();
    return prop;
  }
  if (m.type == Type::Cr3bp) {
    description = fmt::format("CR3BP {} (mu = {}), rotating frame, nondimensional", m.system.name,
                              m.system.mu);
    return std::make_shared<ModelArcPropagator<dynamics::Cr3bp>>(dynamics::Cr3bp(m.system.mu),
                                                                 m.integrator, description);
  }
  const BodyData& b = body_data(m.central);
  if (m.type == Type::TwoBodyJ2) {
    description = fmt::format("two-body {} + J2 ({:.8e}), inertial", b.name, b.j2);
    return std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(
        dynamics::TwoBody(b.gm, b.j2, b.radius), m.integrator, description);
  }
  description = fmt::format("two-body {}, inertial", b.name);
  return std::make_shared<ModelArcPropagator<dynamics::TwoBody>>(dynamics::TwoBody(b.gm),
                                                                 m.integrator, description);
}

// The central body of apse and altitude constraints: the origin for two-body models, P2 (at
// rest in the rotating frame) for the CR3BP; its radius in the model's units.
BodyTrack central_track(const CustomModelSpec& m, double& radius, std::string& name) {
  BodyTrack t;
  if (m.type == CustomModelSpec::Type::Cr3bp) {
    const double x2 = 1.0 - m.system.mu;
    t.state = [x2](double) {
      Vec6 s = Vec6::Zero();
      s[0] = x2;
      return s;
    };
    radius = body_data(Body::Moon).radius / m.system.length_m;
    name = "p2";
    return t;
  }
  radius = body_data(m.central).radius;
  name = std::string(to_string(m.central));
  return t;
}

}  // namespace

TwoLevelTargeter make_custom_targeter(const CustomProblemSpec& spec, std::string* description) {
  std::string desc;
  const auto prop = make_propagator(spec, desc);
  if (description) *description = desc;
  TwoLevelTargeter tlt(prop, spec.targeter);
  double radius = 0.0;
  std::string body;
  const BodyTrack track = central_track(spec.model, radius, body);
  // Row scale of the altitude constraint: 1000 km, or 0.01 l* in the CR3BP.
  const double scale = spec.model.type == CustomModelSpec::Type::Cr3bp ? 1e-2 : 1e6;
  using Type = CustomConstraintSpec::Type;
  for (const auto& c : spec.constraints) {
    switch (c.type) {
      case Type::FixedVelocity:
        tlt.add_constraint(
            std::make_shared<FixedVelocity>(c.point, c.velocity, c.outgoing, c.tolerance));
        break;
      case Type::Apse:
        tlt.add_constraint(std::make_shared<ApseConstraint>(c.point, track, body, c.tolerance));
        break;
      case Type::MinimumAltitude:
        // The row is F = (|r|² - r_min² - ψ²) / (2 scale²): a distance tolerance δ becomes
        // r_min δ / scale².
        tlt.add_constraint(
            std::make_shared<MinimumAltitude>(c.point, track, body, radius, c.value, scale,
                                              (radius + c.value) * c.tolerance / (scale * scale)));
        break;
      case Type::DeltaVSum:
        tlt.add_constraint(std::make_shared<DeltaVSumLimit>(c.value, c.tolerance));
        break;
      case Type::Propellant:
        tlt.add_constraint(std::make_shared<PropellantBudget>(c.value, c.tolerance));
        break;
      case Type::EpochBounds: {
        // The file's bounds count from the scenario's epoch, patch-point epochs from time_origin.
        const auto shift = [&](std::optional<double> b) {
          if (b) *b += spec.model.time_origin;
          return b;
        };
        tlt.add_constraint(
            std::make_shared<EpochBounds>(c.point, shift(c.lower), shift(c.upper), c.tolerance));
      } break;
      case Type::EntryInterface: {
        if (spec.model.type != CustomModelSpec::Type::Ephemeris)
          throw InputError(
              "custom problem: the entry_interface constraint needs the ephemeris model (the "
              "Earth's rotation is read at the patch point's TDB epoch)");
        // The Earth's state relative to the propagation origin, on the model's ephemeris.
        tlt.add_constraint(std::make_shared<EntryInterfaceConstraint>(
            c.point, c.entry,
            ephemeris_track(spec.model.ephemeris, spec.model.central, Body::Earth)));
        break;
      }
    }
  }
  return tlt;
}

CustomSolution solve_custom_problem(const CustomProblemSpec& spec) {
  CustomSolution out;
  const TwoLevelTargeter tlt = make_custom_targeter(spec, &out.model_description);
  out.propagator = tlt.propagator_ptr();
  out.solved = tlt.solve(spec.points);
  if (out.solved.result.status != SolveStatus::Converged) return out;
  out.reflight = fly_continuously(*out.propagator, out.solved.points);
  if (spec.polish.enabled) {
    const auto make = [&spec](const propagation::IntegratorOptions& io, double tol) {
      CustomProblemSpec tight = spec;
      tight.model.integrator = io;
      tight.targeter.level1.position_tolerance = tol;
      tight.targeter.velocity_tolerance = tol;
      for (auto& c : tight.constraints) {
        if (c.type == CustomConstraintSpec::Type::FixedVelocity) c.tolerance = tol;
      }
      return make_custom_targeter(tight);
    };
    out.polish = polish_until_reflight_closes(make, out.solved.points, spec.polish);
  }
  return out;
}

void dimensionalize_cr3bp_records(std::vector<ConstraintRecord>& records,
                                  const dynamics::Cr3bpSystem& sys, double mass_unit_kg) {
  const double l = sys.length_m, v = sys.velocity_mps();
  for (auto& c : records) {
    const auto ends_with = [&](std::string_view suffix) {
      return c.name.size() > suffix.size() &&
             c.name.compare(c.name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    double k = 1.0;
    if (ends_with("_mps"))
      k = v;
    else if (ends_with("_m2ps"))
      k = l * v;
    else if (ends_with("_km"))
      k = l;
    else if (ends_with("_kg"))
      k = mass_unit_kg;
    else if (ends_with("_s"))
      k = sys.time_s;
    c.achieved *= k;
    c.target *= k;
    c.tolerance *= k;
  }
}

SolveResult custom_problem_report(const CustomProblemSpec& spec, const CustomSolution& sol,
                                  double epoch_tdb_s, int samples_per_arc) {
  SolveResult r = sol.solved.result;
  const auto& prop = sol.propagator;
  if (!prop) throw InputError("custom problem report: the solution has no propagator (not solved)");
  const bool cr3bp = spec.model.type == CustomModelSpec::Type::Cr3bp;
  if (cr3bp) dimensionalize_cr3bp_records(r.constraints, spec.model.system, spec.mass_unit_kg);
  const double l = cr3bp ? spec.model.system.length_m : 1.0;
  const double ts = cr3bp ? spec.model.system.time_s : 1.0;
  const double v = l / ts;
  const auto& pts = sol.solved.points;
  const double t0 = spec.model.time_origin;
  // Exhaust velocity of the impulsive bookkeeping in m/s (the targeter's is in model units).
  const double c = spec.targeter.impulsive_isp_s * constants::kG0 * v;
  const double mu_kg = spec.mass_unit_kg;
  for (const auto& p : pts) {
    if (!p.maneuver && !p.burn) continue;
    ManeuverRecord m;
    m.name = p.name;
    m.start_epoch = Epoch::from_tdb_seconds(epoch_tdb_s + (p.t - t0) * ts);
    m.start_s = (p.t - t0) * ts;
    m.dv_frame = cr3bp ? "rotating" : "ICRF";
    if (p.burn) {
      const Burn& b = *p.burn;
      Vec3 dir = b.controls == BurnControls::Direction
                     ? Vec3(b.direction.normalized())
                     : dynamics::FiniteThrustAngles<dynamics::Cr3bp>::direction_in_axes(
                           b.angles[1], b.angles[2]);
      if (b.axes.axes == dynamics::ThrustAxes::Vnb) {
        dir = vnb_to_icrf_matrix(make_state(p.r - b.axes.vnb_center, p.v_plus)) * dir;
      }
      m.duration_s = b.duration * ts;
      m.propellant_kg = b.propellant() * mu_kg;
      m.dv_mps = b.delta_v(p.mass) * v;
      m.direction = dir;
      m.dv_vector = m.dv_mps * dir;
      m.engine = b.engine;
    } else {
      const Vec3 dv = delta_v(p) * v;
      m.dv_vector = dv;
      m.dv_mps = dv.norm();
      if (c > 0.0 && p.mass_minus > 0.0)
        m.propellant_kg = p.mass_minus * mu_kg * (1.0 - std::exp(-m.dv_mps / c));
    }
    r.maneuvers.push_back(m);
  }
  auto& tab = r.trajectory;
  tab.columns = {"t_s",    "arc",    "x_m",    "y_m",     "z_m",
                 "vx_mps", "vy_mps", "vz_mps", "mass_kg", "thrusting"};
  for (const PatchSample& ps : sample_patch_points(*prop, pts, samples_per_arc)) {
    std::vector<double> row = {(ps.sample.t - t0) * ts, static_cast<double>(ps.arc)};
    for (int k = 0; k < 3; ++k) row.push_back(ps.sample.x[k] * l);
    for (int k = 3; k < 6; ++k) row.push_back(ps.sample.x[k] * v);
    row.push_back(ps.sample.mass * mu_kg);
    row.push_back(ps.sample.thrusting ? 1.0 : 0.0);
    tab.rows.push_back(std::move(row));
  }
  return r;
}

}  // namespace targetkit::targeting
