// OPBURN's solution report: burns and intermediate orbits in SI, the trajectory samples with
// the primer magnitude, switching function and Hamiltonian, the per-stage reports and the
// assembly of the final result.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "multiburn_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/gravity.hpp"
#include "targetkit/optimal/coast_arc.hpp"
#include "targetkit/optimal/primer_thrust_model.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace targetkit::optimal::detail {
namespace {

// Burns and intermediate orbits of the trajectory at alpha (SI report).
void report(const Setup& s, const MultiburnProblem& p, const Evaluation& ev,
            std::vector<BurnReport>& burns, std::vector<OrbitReport>& orbits, double& total) {
  burns.clear();
  orbits.clear();
  total = 0.0;
  const double c_si = p.isp_s * p.g0;
  for (int i = 1; i <= s.n; ++i) {
    const ArcState& a = ev.z[2 * i - 1];
    const ArcState& b = ev.z[2 * i];
    BurnReport r;
    r.ignition_s = ev.t[2 * i - 1] * s.tu;
    r.cutoff_s = ev.t[2 * i] * s.tu;
    r.duration_s = r.cutoff_s - r.ignition_s;
    r.propellant_kg = (a[12] - b[12]) * p.mass_kg;
    r.dv_mps = c_si * std::log(a[12] / b[12]);
    r.inclination_change_deg =
        (inclination_rad(b.head<6>()) - inclination_rad(a.head<6>())) * constants::kRadToDeg;
    r.start_direction = a.segment<3>(6).normalized();
    total += r.dv_mps;
    burns.push_back(r);
  }
  for (int i = 1; i < s.n; ++i) {
    const Vec6 x = ev.z[2 * i].head<6>();
    const double rn = x.head<3>().norm(), v2 = x.tail<3>().squaredNorm();
    const double a = 1.0 / (2.0 / rn - v2);
    const Vec3 evec = (v2 - 1.0 / rn) * x.head<3>() - x.head<3>().dot(x.tail<3>()) * x.tail<3>();
    const double e = evec.norm();
    OrbitReport o;
    o.perigee_altitude_km = (a * (1.0 - e) * s.du - p.body_radius_m) / 1000.0;
    o.apogee_altitude_km = (a * (1.0 + e) * s.du - p.body_radius_m) / 1000.0;
    o.inclination_deg = inclination_rad(x) * constants::kRadToDeg;
    orbits.push_back(o);
  }
}

std::vector<TrajectorySample> sample(const Setup& s, const ModelOptions& m,
                                     const MultiburnProblem& p, const Evaluation& ev, int per_arc) {
  const int n = s.n;
  struct Raw {
    double t;
    ArcState z;
    bool burn;
    int arc;
    Vec3 g;  // gravity of the arc model at the point
  };
  std::vector<Raw> raw;
  for (int k = 0; k <= 2 * n; ++k) {
    const double tau = ev.t[k + 1] - ev.t[k];
    const bool burn = k % 2 == 1;
    if (!burn && tau < 0.0) continue;  // a negative coast is not flown: time only increases
    const ArcState& z0 = ev.z[k];
    if (burn && m.model == ArcModel::Omega) {
      const int segs = std::max(1, m.omega_segments);
      const bool corrected = segs > 1;
      const double ts = tau / segs;
      ArcState zs = z0;
      const int per_seg = std::max(2, per_arc / segs);
      for (int q = 0; q < segs; ++q) {
        for (int jj = (q == 0 ? 0 : 1); jj <= per_seg; ++jj) {
          const double dt = ts * jj / per_seg;
          const ArcState z = jj == 0 ? zs : detail::omega_segment(s, zs, dt, corrected).z;
          // Field of the arc model at the sample: inverse square on corrected segments,
          // -w^2 R with w from the segment start otherwise.
          const Vec3 R = z.head<3>();
          const double w = corrected ? 0.0 : schuler_frequency(1.0, zs.head<3>());
          const Vec3 g = corrected ? Vec3(-R / std::pow(R.norm(), 3)) : Vec3(-w * w * R);
          raw.push_back({ev.t[k] + q * ts + dt, z, true, k, g});
        }
        zs = detail::omega_segment(s, zs, ts, corrected).z;
      }
      continue;
    }
    if (burn) {
      const PrimerThrustModel model(1.0, s.thrust, s.c);
      propagation::IntegratorOptions io;
      io.rel_tol = io.abs_tol = m.integration_tolerance;
      ArcState z = z0;
      for (int jj = 0; jj <= per_arc; ++jj) {
        if (jj > 0) z = propagation::propagate(model, 0.0, z, tau / per_arc, io, false).x;
        raw.push_back({ev.t[k] + tau * jj / per_arc, z, true, k,
                       dynamics::point_mass_acceleration(1.0, z.head<3>())});
      }
      continue;
    }
    for (int jj = 0; jj <= per_arc; ++jj) {
      const double dt = tau * jj / per_arc;
      const ArcState z = jj == 0 ? z0 : kepler_coast_arc(1.0, z0, dt, false).z;
      raw.push_back(
          {ev.t[k] + dt, z, false, k, dynamics::point_mass_acceleration(1.0, z.head<3>())});
    }
  }
  // Mass multiplier lambda_m(t) = int_t^tf T p/m^2 dt over the burns, lambda0 from the
  // modified switching function at the last cutoff (eq 43). The samples of one burn are equally
  // spaced; each interval is integrated with the cubic through its four nearest samples (error
  // O(h^4); a trapezoid left ~5e-5 of S at the switches of the 600 s GEO burns), the trapezoid
  // when a burn has fewer than four samples.
  auto integrand = [&](const Raw& r) {
    return s.thrust * r.z.segment<3>(6).norm() / (r.z[12] * r.z[12]);
  };
  std::vector<double> inc(raw.size(), 0.0);  // integral over [t_i, t_i+1]
  for (std::size_t i0 = 0; i0 < raw.size();) {
    std::size_t i1 = i0;
    while (i1 + 1 < raw.size() && raw[i1 + 1].burn && raw[i0].burn &&
           raw[i1 + 1].arc == raw[i0].arc) {
      ++i1;
    }
    if (raw[i0].burn && i1 > i0) {
      const std::size_t nint = i1 - i0;  // intervals
      std::vector<double> f(nint + 1);
      for (std::size_t q = 0; q <= nint; ++q) f[q] = integrand(raw[i0 + q]);
      const double h = (raw[i1].t - raw[i0].t) / static_cast<double>(nint);
      for (std::size_t q = 0; q < nint; ++q) {
        double v;
        if (nint < 3) {
          v = 0.5 * h * (f[q] + f[q + 1]);
        } else if (q == 0) {
          v = h / 24.0 * (9.0 * f[0] + 19.0 * f[1] - 5.0 * f[2] + f[3]);
        } else if (q == nint - 1) {
          v = h / 24.0 * (9.0 * f[nint] + 19.0 * f[nint - 1] - 5.0 * f[nint - 2] + f[nint - 3]);
        } else {
          v = h / 24.0 * (-f[q - 1] + 13.0 * f[q] + 13.0 * f[q + 1] - f[q + 2]);
        }
        inc[i0 + q] = v;
      }
    }
    i0 = i1 + 1;
  }
  std::vector<double> lm(raw.size(), 0.0);
  for (int i = static_cast<int>(raw.size()) - 2; i >= 0; --i) lm[i] = lm[i + 1] + inc[i];
  const ArcState& zl = ev.z[2 * n];
  const Vec3 gc = -zl.head<3>() / std::pow(zl.head<3>().norm(), 3);
  const double lambda0 = s.c * zl.segment<3>(6).norm() / zl[12] +
                         (s.c / s.thrust) * zl.segment<3>(6).dot(ev.g_burn_end[n - 1] - gc);
  std::vector<TrajectorySample> out;
  out.reserve(raw.size());
  const double vu = s.du / s.tu;
  for (std::size_t i = 0; i < raw.size(); ++i) {
    const Raw& r = raw[i];
    TrajectorySample ts;
    ts.t_s = r.t * s.tu;
    ts.x << r.z.head<3>() * s.du, r.z.segment<3>(3) * vu;
    ts.mass_kg = r.z[12] * p.mass_kg;
    const double pm = r.z.segment<3>(6).norm();
    ts.primer_magnitude = pm;
    const double S = s.c * pm / r.z[12] + lm[i] - lambda0;
    ts.switching_function = S / lambda0;
    const double h = r.z.segment<3>(6).dot(r.g) - r.z.segment<3>(9).dot(r.z.segment<3>(3));
    ts.hamiltonian = h + (r.burn ? (s.thrust / s.c) * S : 0.0);
    ts.thrusting = r.burn;
    out.push_back(ts);
  }
  return out;
}

// "initial coast", "burn 2", "coast 1" (after burn 1), "final coast".
std::string arc_name(int k, int n) {
  if (k == 0) return "initial coast";
  if (k == 2 * n) return "final coast";
  return fmt::format("{} {}", k % 2 ? "burn" : "coast", (k + 1) / 2);
}

}  // namespace

StageReport make_stage_report(Stage st, const Setup& s, const MultiburnProblem& p,
                              const Evaluation& ev, const VecX& alpha) {
  StageReport r;
  r.stage = st;
  for (double t : ev.t) r.switch_times_s.push_back(t * s.tu);
  // The paper's costate units: length = body radius, time = sqrt(radius^3/mu); Pdot scales by
  // the ratio of the time units. Solutions are normalized |lambda| = 1 (eq 31); the estimate is
  // shown as Figure 1 builds it, |P(t1)| = 1.
  Vec6 lam = alpha.head<6>();
  lam.tail<3>() *= std::pow(s.body_radius, 1.5);
  r.costate_canonical = alpha.head<6>();
  if (st == Stage::CostateEstimate) {
    r.costate = lam / ev.z[1].segment<3>(6).norm();
  } else {
    r.costate = lam.normalized();
  }
  report(s, p, ev, r.burns, r.intermediate_orbits, r.total_dv_mps);
  r.max_boundary_error = ev.f.cwiseAbs().maxCoeff();
  return r;
}

// The final stage's solution as the result: burns, orbits, samples, negative coasts, the
// lowest point flown, maneuvers, the final-state constraints and the trajectory table.
void assemble_result(const Setup& s, const MultiburnProblem& problem,
                     const MultiburnOptions& options, const ModelOptions& last_model,
                     const Evaluation& last_ev, MultiburnResult& result) {
  const int n = s.n;
  const StageReport& fin = result.stages.back();
  result.switch_times_s = fin.switch_times_s;
  result.costate = fin.costate;
  result.burns = fin.burns;
  result.intermediate_orbits = fin.intermediate_orbits;
  result.total_dv_mps = fin.total_dv_mps;
  try {
    result.samples = sample(s, last_model, problem, last_ev, options.samples_per_arc);
  } catch (const Error&) {
    result.samples.clear();
  }
  // Coasts the optimum runs backwards, and the lowest point of the arcs actually flown.
  result.min_radius_m = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2 * n; ++k) {
    const double tau = last_ev.t[k + 1] - last_ev.t[k];
    if (k % 2 == 0 && tau < 0.0) {
      result.negative_coasts.push_back({k, arc_name(k, n), tau * s.tu});
      continue;
    }
    if (k % 2 == 0) {
      double r = std::numeric_limits<double>::infinity();
      try {
        r = propagation::kepler_min_radius(1.0, last_ev.z[k].head<6>(), tau) * s.du;
      } catch (const Error&) {
        // Kepler's equation failed on this arc (extreme hyperbola): the arc has no minimum.
      }
      if (r < result.min_radius_m) {
        result.min_radius_m = r;
        result.min_radius_arc = arc_name(k, n);
      }
    }
  }
  for (const auto& smp : result.samples) {
    if (!smp.thrusting) continue;
    if (const double r = smp.x.head<3>().norm(); r < result.min_radius_m) {
      result.min_radius_m = r;
      // The burn holding the sample: the last ignition at or before it.
      int burn = 1;
      for (int i = 1; i <= n; ++i) {
        if (smp.t_s >= last_ev.t[2 * i - 1] * s.tu) burn = i;
      }
      result.min_radius_arc = arc_name(2 * burn - 1, n);
    }
  }
  for (const auto& c : result.negative_coasts) {
    result.solve.message += fmt::format(
        "; the optimum has a negative {} ({:.1f} s, left out of the trajectory samples): {}",
        c.name, c.duration_s,
        c.arc == 0       ? "the first burn starts before the initial state's epoch, on its orbit"
        : c.arc == 2 * n ? "the target state lies that long before the last cutoff, on the orbit "
                           "after it"
                         : "the burns on either side of it overlap in time");
  }
  // Generic maneuvers and the final-state constraints.
  for (std::size_t i = 0; i < result.burns.size(); ++i) {
    const auto& b = result.burns[i];
    ManeuverRecord mr;
    mr.name = fmt::format("burn {}", i + 1);
    mr.start_s = b.ignition_s;
    mr.duration_s = b.duration_s;
    mr.dv_mps = b.dv_mps;
    mr.dv_vector = b.dv_mps * b.start_direction;
    mr.propellant_kg = b.propellant_kg;
    result.solve.maneuvers.push_back(mr);
  }
  const ArcState& zf = last_ev.z[2 * n + 1];
  const double vu = s.du / s.tu;
  const double pos_err = (zf.head<3>() - s.xf.head<3>()).norm() * s.du;
  const double vel_err = (zf.segment<3>(3) - s.xf.tail<3>()).norm() * vu;
  result.solve.constraints.push_back({"final_position_error_m", pos_err, 0.0, 1.0, pos_err < 1.0});
  result.solve.constraints.push_back(
      {"final_velocity_error_mps", vel_err, 0.0, 1e-3, vel_err < 1e-3});
  if (std::isfinite(result.min_radius_m)) {
    // The flown trajectory stays above the surface (the body radius).
    result.solve.constraints.push_back(
        {"minimum_radius_m", result.min_radius_m, problem.body_radius_m, 0.0,
         result.min_radius_m >= problem.body_radius_m, "lower_bound"});
  }
  TrajectoryTable tab;
  tab.columns = {"t_s",
                 "x_m",
                 "y_m",
                 "z_m",
                 "vx_mps",
                 "vy_mps",
                 "vz_mps",
                 "altitude_km",
                 "mass_kg",
                 "primer_magnitude",
                 "switching_function",
                 "thrusting"};
  for (const auto& smp : result.samples) {
    tab.rows.push_back({smp.t_s, smp.x[0], smp.x[1], smp.x[2], smp.x[3], smp.x[4], smp.x[5],
                        (smp.x.head<3>().norm() - problem.body_radius_m) / 1000.0, smp.mass_kg,
                        smp.primer_magnitude, smp.switching_function, smp.thrusting ? 1.0 : 0.0});
  }
  result.solve.trajectory = std::move(tab);
}

}  // namespace targetkit::optimal::detail
