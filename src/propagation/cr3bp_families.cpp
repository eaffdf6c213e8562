// Named CR3BP families (Lyapunov, halo, DRO): built-in initial guesses, the halo bifurcation,
// and continuation to a requested member. Method: docs/methods-closed-forms.md.
#include "targetkit/propagation/cr3bp_families.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"

namespace targetkit::propagation {
namespace {

using dynamics::Cr3bp;

void check_mu(double mu, const char* who) {
  if (!(mu > 0.0 && mu <= 0.5)) {
    throw InputError(fmt::format("{}: mu must be in (0, 0.5], got {}", who, mu));
  }
}

void check_occurrence(int occurrence, const char* who) {
  if (occurrence < 1) {
    throw InputError(fmt::format(
        "{}: occurrence must be >= 1 (the n-th passage of the value along the family), got {}", who,
        occurrence));
  }
}

double libration_x(double mu, LibrationPoint point) {
  return Cr3bp(mu).libration_point(static_cast<int>(point)).x();
}

/// Side of the libration point on which the built-in walks place x0: towards P1 for L1 and
/// away from P2 for L2 (both keep the crossings away from the primaries).
int walk_side(LibrationPoint point) { return point == LibrationPoint::L1 ? -1 : 1; }

ContinuationOptions walk_options(const CorrectorOptions& c) {
  ContinuationOptions o;
  o.step = 2e-3;
  o.max_step = 1e-2;
  o.corrector = c;
  return o;
}

/// Trace of the out-of-plane block (z, vz) of a planar orbit's monodromy matrix, minus 2.
double vertical_trace_excess(const PeriodicOrbit& o) {
  return o.monodromy(2, 2) + o.monodromy(5, 5) - 2.0;
}

}  // namespace

PeriodicOrbitGuess lyapunov_linear_guess(double mu, LibrationPoint point, double x0) {
  check_mu(mu, "lyapunov_linear_guess");
  const Cr3bp model(mu);
  const Vec3 lp = model.libration_point(static_cast<int>(point));
  Cr3bp::State s = Cr3bp::State::Zero();
  s.head<3>() = lp;
  Cr3bp::State f;
  Cr3bp::Jacobian a;
  model.derivative_and_jacobian(0.0, s, f, a);
  const double uxx = a(3, 0), uyy = a(4, 1);
  const double b = 4.0 - uxx - uyy;
  const double w2 = 0.5 * (b + std::sqrt(b * b - 4.0 * uxx * uyy));
  const double w = std::sqrt(w2);
  const double k = (w2 + uxx) / (2.0 * w);
  const double ax = x0 - lp.x();
  PeriodicOrbitGuess g;
  g.x0 = Vec6::Zero();
  g.x0[0] = x0;
  g.x0[4] = -k * w * ax;
  g.period = constants::kTwoPi / w;
  return g;
}

PeriodicOrbit correct_lyapunov(double mu, LibrationPoint point, FixedQuantity fixed, double value,
                               const std::optional<PeriodicOrbitGuess>& guess,
                               const CorrectorOptions& options, int occurrence) {
  constexpr const char* kWho = "correct_lyapunov";
  check_mu(mu, kWho);
  check_occurrence(occurrence, kWho);
  if (fixed == FixedQuantity::Z0) {
    throw InputError(
        fmt::format("{}: fixed must be X0, Jacobi or Period for a planar orbit, got Z0", kWho));
  }
  const double xl = libration_x(mu, point);
  if (fixed == FixedQuantity::X0 && value == xl) {
    throw InputError(
        fmt::format("{}: x0 must differ from the libration point x = {} (zero amplitude), got {}",
                    kWho, xl, value));
  }
  if (guess) return correct_symmetric_orbit(mu, *guess, fixed, value, true, options);
  const int side = fixed == FixedQuantity::X0 ? (value > xl ? 1 : -1) : -1;
  const double x_small = xl + side * 1e-3;
  const PeriodicOrbit small = correct_symmetric_orbit(mu, lyapunov_linear_guess(mu, point, x_small),
                                                      FixedQuantity::X0, x_small, true, options);
  if (fixed == FixedQuantity::X0 && std::abs(value - xl) <= 1e-3 && occurrence == 1) {
    return correct_symmetric_orbit(mu, lyapunov_linear_guess(mu, point, value), fixed, value, true,
                                   options);
  }
  return continue_to(mu, small, true, MemberTarget{fixed, value, occurrence},
                     walk_options(options));
}

PeriodicOrbit halo_bifurcation(double mu, LibrationPoint point, const CorrectorOptions& options) {
  constexpr const char* kWho = "halo_bifurcation";
  check_mu(mu, kWho);
  CorrectorOptions copt = options;
  copt.compute_monodromy = true;
  const double xl = libration_x(mu, point);
  const int side = walk_side(point);
  const double x_small = xl + side * 1e-3;
  PeriodicOrbit prev = correct_symmetric_orbit(mu, lyapunov_linear_guess(mu, point, x_small),
                                               FixedQuantity::X0, x_small, true, copt);
  double h_prev = vertical_trace_excess(prev);
  ContinuationOptions cont = walk_options(copt);
  cont.members = 1;
  cont.direction = side;
  cont.max_step = cont.step;
  for (int k = 0; k < 400; ++k) {
    const PeriodicOrbit next = continue_family(mu, prev, true, cont).back();
    const double h = vertical_trace_excess(next);
    if (h * h_prev <= 0.0) {
      // Bisection in x0 on the sign of the trace excess.
      double xa = prev.x0[0], xb = next.x0[0], ha = h_prev;
      PeriodicOrbit pa = prev, pb = next;
      for (int it = 0; it < 60 && std::abs(xb - xa) > 1e-10; ++it) {
        const double xm = 0.5 * (xa + xb);
        const double w = (xm - pa.x0[0]) / (pb.x0[0] - pa.x0[0]);
        PeriodicOrbitGuess g{pa.x0 + w * (pb.x0 - pa.x0), pa.period + w * (pb.period - pa.period)};
        const PeriodicOrbit pm = correct_symmetric_orbit(mu, g, FixedQuantity::X0, xm, true, copt);
        const double hm = vertical_trace_excess(pm);
        if (hm * ha <= 0.0) {
          xb = xm;
          pb = pm;
        } else {
          xa = xm;
          ha = hm;
          pa = pm;
        }
      }
      return std::abs(vertical_trace_excess(pa)) < std::abs(vertical_trace_excess(pb)) ? pa : pb;
    }
    prev = next;
    h_prev = h;
  }
  throw NumericalError(fmt::format(
      "{}: no halo bifurcation found along the first 400 members of the L{} Lyapunov family", kWho,
      static_cast<int>(point)));
}

PeriodicOrbit correct_halo(double mu, LibrationPoint point, HaloBranch branch, FixedQuantity fixed,
                           double value, const std::optional<PeriodicOrbitGuess>& guess,
                           const CorrectorOptions& options, int occurrence) {
  constexpr const char* kWho = "correct_halo";
  check_mu(mu, kWho);
  check_occurrence(occurrence, kWho);
  const double zsign = branch == HaloBranch::Northern ? 1.0 : -1.0;
  if (fixed == FixedQuantity::Z0 && !(value * zsign > 0.0)) {
    throw InputError(fmt::format("{}: z0 must be {} 0 on the {} branch, got {}", kWho,
                                 zsign > 0 ? ">" : "<", zsign > 0 ? "northern" : "southern",
                                 value));
  }
  if (guess) return correct_symmetric_orbit(mu, *guess, fixed, value, false, options);

  // From the bifurcating Lyapunov orbit: natural continuation in z0 out to |z0| = 0.02,
  // secant predictor, then pseudo-arclength continuation to the target.
  const PeriodicOrbit bif = halo_bifurcation(mu, point, options);
  CorrectorOptions copt = options;
  copt.compute_monodromy = false;
  const double z_target_natural = 0.02;
  const bool natural_only =
      fixed == FixedQuantity::Z0 && std::abs(value) <= z_target_natural && occurrence == 1;
  const double z_end = natural_only ? value : zsign * z_target_natural;
  PeriodicOrbitGuess g{bif.x0, bif.period};
  PeriodicOrbit a{}, b{};
  bool have_a = false;
  const int n_steps = 8;
  for (int k = 1; k <= n_steps; ++k) {
    const double z = zsign * 1e-3 + (z_end - zsign * 1e-3) * (k - 1) / (n_steps - 1);
    if (have_a) {
      // Secant predictor from the last two members (or the bifurcation orbit).
      const double za = a.x0[2], zb = b.x0[2];
      const double w = (z - zb) / (zb - za);
      g.x0 = b.x0 + w * (b.x0 - a.x0);
      g.period = b.period + w * (b.period - a.period);
    }
    g.x0[2] = z;
    const PeriodicOrbit m = correct_symmetric_orbit(mu, g, FixedQuantity::Z0, z, false, copt);
    if (k == 1) {
      a = bif;
      b = m;
    } else {
      a = b;
      b = m;
    }
    have_a = true;
    g = {m.x0, m.period};
  }
  if (natural_only) {
    return correct_symmetric_orbit(mu, {b.x0, b.period}, fixed, value, false, options);
  }
  ContinuationOptions cont = walk_options(options);
  return continue_to(mu, b, false, MemberTarget{fixed, value, occurrence}, cont);
}

PeriodicOrbit correct_dro(double mu, FixedQuantity fixed, double value,
                          const std::optional<PeriodicOrbitGuess>& guess,
                          const CorrectorOptions& options, int occurrence) {
  constexpr const char* kWho = "correct_dro";
  check_mu(mu, kWho);
  check_occurrence(occurrence, kWho);
  if (fixed == FixedQuantity::Z0) {
    throw InputError(
        fmt::format("{}: fixed must be X0, Jacobi or Period for a planar orbit, got Z0", kWho));
  }
  if (fixed == FixedQuantity::X0 && !(value > 1.0 - mu)) {
    throw InputError(
        fmt::format("{}: x0 must be > 1 - mu = {} (the crossing beyond the second primary), got {}",
                    kWho, 1.0 - mu, value));
  }
  if (guess) return correct_symmetric_orbit(mu, *guess, fixed, value, true, options);
  const double d = 0.03;
  PeriodicOrbitGuess g;
  g.x0 = Vec6::Zero();
  g.x0[0] = 1.0 - mu + d;
  g.x0[4] = -(std::sqrt(mu / d) + d);
  g.period = constants::kTwoPi / (std::sqrt(mu / (d * d * d)) + 1.0);
  PeriodicOrbit start = correct_symmetric_orbit(mu, g, FixedQuantity::X0, g.x0[0], true, options);
  if (fixed == FixedQuantity::X0 && value == start.x0[0] && occurrence == 1) return start;
  return continue_to(mu, start, true, MemberTarget{fixed, value, occurrence},
                     walk_options(options));
}

std::string to_string(OrbitFamily family) {
  switch (family) {
    case OrbitFamily::Lyapunov:
      return "lyapunov";
    case OrbitFamily::Halo:
      return "halo";
    case OrbitFamily::Dro:
      return "dro";
  }
  return "lyapunov";
}

FamilyMemberReport family_member_report(double mu, const FamilyMemberRequest& q) {
  FamilyMemberReport r;
  try {
    switch (q.family) {
      case OrbitFamily::Lyapunov:
        r.orbit = correct_lyapunov(mu, q.point, q.fixed, q.value, std::nullopt, q.corrector,
                                   q.occurrence);
        break;
      case OrbitFamily::Halo:
        r.orbit = correct_halo(mu, q.point, q.branch, q.fixed, q.value, std::nullopt, q.corrector,
                               q.occurrence);
        break;
      case OrbitFamily::Dro:
        r.orbit = correct_dro(mu, q.fixed, q.value, std::nullopt, q.corrector, q.occurrence);
        break;
    }
  } catch (const NumericalError& e) {
    r.message = e.what();
    return r;
  }
  r.found = true;
  r.samples = sample_periodic_orbit(mu, r.orbit, q.samples);
  r.eigenvalues = monodromy_eigenvalues(r.orbit.monodromy);
  return r;
}

}  // namespace targetkit::propagation
