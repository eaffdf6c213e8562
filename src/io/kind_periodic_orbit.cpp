// Problem kind `periodic_orbit`: a CR3BP Lyapunov, halo or distant retrograde orbit by
// differential correction (and continuation to the requested member). Keys:
// docs/scenarios.md#periodic_orbit.
#include <fmt/format.h>

#include <cmath>
#include <memory>

#include "kinds.hpp"
#include "oem_export.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/io/kind_specs.hpp"
#include "targetkit/propagation/cr3bp_families.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"

namespace targetkit::io {

namespace {

using propagation::FixedQuantity;

class PeriodicOrbitRun final : public ProblemRun {
 public:
  explicit PeriodicOrbitRun(PeriodicOrbitSpec s) : s_(std::move(s)) {}

  RunOutput solve(const RunContext& ctx) override {
    RunOutput out;
    auto& r = out.result;
    const double mu = s_.system.mu;
    const std::string family = propagation::to_string(s_.request.family);
    if (ctx.progress)
      ctx.progress(fmt::format("correcting {} orbit ({} = {}, occurrence {})", family, s_.fixed_key,
                               s_.request.value, s_.request.occurrence));
    const propagation::FamilyMemberReport rep = propagation::family_member_report(mu, s_.request);
    if (!rep.found) {
      r.status = SolveStatus::NotConverged;
      r.message = rep.message;
      return out;
    }
    const propagation::PeriodicOrbit& orbit = rep.orbit;
    r.status = SolveStatus::Converged;
    r.iterations = orbit.iterations;
    r.message =
        fmt::format("symmetric periodic orbit corrected to max |F| = {:.3e}", orbit.residual);
    // Iteration 0 is the final correction's guess (docs/results.md).
    for (std::size_t k = 0; k < orbit.history.size(); ++k) {
      r.history.push_back({static_cast<int>(k),
                           orbit.history[k].residual,
                           orbit.history[k].step_norm,
                           k == 0 ? "guess" : "",
                           {}});
    }
    if (orbit.history.empty()) {  // a member the continuation's own corrector converged
      r.history.push_back({orbit.iterations, orbit.residual, 0.0, "final corrector residual", {}});
    }
    const double L = s_.system.length_m, T = s_.system.time_s, V = L / T;

    // One period sampled in the rotating frame.
    const propagation::PeriodicOrbitSamples& smp = rep.samples;
    auto& traj = r.trajectory;
    traj.columns = {"t_s",    "x_m",  "y_m",  "z_m",  "vx_mps", "vy_mps",
                    "vz_mps", "x_nd", "y_nd", "z_nd", "t_nd",   "jacobi"};
    for (std::size_t i = 0; i < smp.t.size(); ++i) {
      const double tt = smp.t[i];
      const Vec6& xx = smp.x[i];
      traj.rows.push_back({tt * T, xx[0] * L, xx[1] * L, xx[2] * L, xx[3] * V, xx[4] * V, xx[5] * V,
                           xx[0], xx[1], xx[2], tt, smp.jacobi[i]});
    }
    const double closure = smp.closure;
    const Vec6& x_half = smp.half_period_state;
    const double r2_min = smp.min_secondary_distance;

    auto vec = [](const Vec6& v) {
      return nlohmann::json::array({v[0], v[1], v[2], v[3], v[4], v[5]});
    };
    out.block["system"] = {
        {"name", std::string(s_.system.name)}, {"mu", mu}, {"length_m", L}, {"time_s", T}};
    out.block["family"] = family;
    if (s_.request.family != propagation::OrbitFamily::Dro)
      out.block["libration_point"] =
          s_.request.point == propagation::LibrationPoint::L1 ? "L1" : "L2";
    if (s_.request.family == propagation::OrbitFamily::Halo)
      out.block["branch"] =
          s_.request.branch == propagation::HaloBranch::Northern ? "northern" : "southern";
    out.block["fixed"] = {
        {"key", s_.fixed_key}, {"value", s_.request.value}, {"occurrence", s_.request.occurrence}};
    out.block["half_period_state_nd"] = vec(x_half);
    out.block["min_secondary_distance_km"] = r2_min * L / 1000.0;
    out.block["initial_state_nd"] = vec(orbit.x0);
    Vec6 dim;
    dim << orbit.x0.head<3>() * L, orbit.x0.tail<3>() * V;
    out.block["initial_state_si"] = vec(dim);
    out.block["period_nd"] = orbit.period;
    out.block["period_s"] = orbit.period * T;
    out.block["period_days"] = orbit.period * T / 86400.0;
    out.block["jacobi_constant"] = orbit.jacobi;
    out.block["stability_index"] = orbit.stability_index;
    out.block["corrector_residual"] = orbit.residual;
    out.block["closure_error_nd"] = closure;
    nlohmann::json eig = nlohmann::json::array();
    for (const auto& l : rep.eigenvalues) eig.push_back({l.real(), l.imag()});
    out.block["monodromy_eigenvalues"] = eig;
    out.summary.push_back(
        fmt::format("x0 = [{:.12f}, {:.12f}, {:.12f}, {:.12f}, {:.12f}, {:.12f}] (nondimensional)",
                    orbit.x0[0], orbit.x0[1], orbit.x0[2], orbit.x0[3], orbit.x0[4], orbit.x0[5]));
    out.summary.push_back(fmt::format(
        "period {:.12f} T* = {:.6f} days; Jacobi constant {:.12f}; stability index {:.6g}",
        orbit.period, orbit.period * T / 86400.0, orbit.jacobi, orbit.stability_index));
    out.summary.push_back(
        fmt::format("closest approach to the second primary {:.1f} km", r2_min * L / 1000.0));
    attach_ephemeris(out, [&] {
      return cr3bp_earth_history(
          table_samples(r.trajectory, s_.epoch), {}, {mu, L, T}, std::string(s_.system.name),
          s_.epoch, {"targetkit periodic_orbit: one period of the " + family + " orbit"});
    });
    return out;
  }

 private:
  PeriodicOrbitSpec s_;
};

}  // namespace

PeriodicOrbitSpec parse_periodic_orbit(const ScenarioNode& root, const Epoch& epoch) {
  using propagation::OrbitFamily;
  PeriodicOrbitSpec s;
  auto& q = s.request;
  s.epoch = epoch;
  s.system = dynamics::cr3bp_system(root.string("system", {"earth-moon"}));
  const std::string family = root.string("family", {"lyapunov", "halo", "dro"});
  q.family = family == "halo"  ? OrbitFamily::Halo
             : family == "dro" ? OrbitFamily::Dro
                               : OrbitFamily::Lyapunov;
  if (q.family != OrbitFamily::Dro) {
    q.point = root.string("libration_point", {"L1", "L2"}) == "L1"
                  ? propagation::LibrationPoint::L1
                  : propagation::LibrationPoint::L2;
  }
  if (q.family == OrbitFamily::Halo) {
    q.branch = root.string_or("branch", "northern", {"northern", "southern"}) == "northern"
                   ? propagation::HaloBranch::Northern
                   : propagation::HaloBranch::Southern;
  }
  int given = 0;
  for (const char* k : {"x0_nd", "z0_nd", "jacobi_constant", "period_nd"}) {
    given += root.has(k) ? 1 : 0;
  }
  if (given != 1) {
    root.fail("", fmt::format("give exactly one of x0_nd, z0_nd (halo only), jacobi_constant or "
                              "period_nd to select the family member ({} given)",
                              given));
  }
  if (root.has("x0_nd")) {
    q.fixed = FixedQuantity::X0;
    s.fixed_key = "x0_nd";
    q.value = root.number("x0_nd", Range{-2.0, 2.0, false, false});
  } else if (root.has("z0_nd")) {
    if (q.family != OrbitFamily::Halo) {
      root.fail("z0_nd", "z0_nd selects a member of a halo family only");
    }
    q.fixed = FixedQuantity::Z0;
    s.fixed_key = "z0_nd";
    q.value = root.number("z0_nd", Range{-1.0, 1.0, false, false});
  } else if (root.has("period_nd")) {
    q.fixed = FixedQuantity::Period;
    s.fixed_key = "period_nd";
    q.value = root.number("period_nd", Range{0.0, 100.0, true, false});
  } else {
    q.fixed = FixedQuantity::Jacobi;
    s.fixed_key = "jacobi_constant";
    q.value = root.number("jacobi_constant", Range{0.0, 10.0, true, false});
  }
  q.occurrence = root.integer_or("occurrence", q.occurrence, 1, 1000);
  q.samples = root.integer_or("samples", q.samples, 10, 100000);
  q.corrector.tolerance =
      root.number_or("tolerance_nd", q.corrector.tolerance, Range{1e-14, 1e-4, false, false});
  return s;
}

namespace {

std::unique_ptr<ProblemRun> load_periodic_orbit(const ScenarioNode& root, const Epoch& epoch) {
  return std::make_unique<PeriodicOrbitRun>(parse_periodic_orbit(root, epoch));
}

}  // namespace

KindHandler kind_periodic_orbit() {
  return {"periodic_orbit", "CR3BP Lyapunov, halo or DRO by differential correction",
          &load_periodic_orbit};
}

}  // namespace targetkit::io
