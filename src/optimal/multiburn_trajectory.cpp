// OPBURN trajectory evaluation: closed-form coasts, omega or inverse-square thrust arcs, the
// 2n+7 boundary conditions and their Jacobian (NASA TN D-7882 eqs 2, 30, 31, 37, 39, 44), and
// the costate estimation of eqs 47-59 / Figure 1.
#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "multiburn_internal.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/gravity.hpp"
#include "targetkit/optimal/coast_arc.hpp"
#include "targetkit/optimal/primer_thrust_model.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace targetkit::optimal::detail {
namespace {

// Point-mass gravity and its gradient in OPBURN's units (GM = 1; dynamics/gravity.hpp).
Vec3 gravity(const Vec3& r) { return dynamics::point_mass_acceleration(1.0, r); }
Mat3 gravity_gradient(const Vec3& r) {
  Vec3 a;
  Mat3 g;
  dynamics::point_mass_acceleration_and_gradient(1.0, r, a, g);
  return g;
}

// Row gradient of h = P.G(R) - Pdot.V with respect to z.
Eigen::Matrix<double, 1, 13> transversality_gradient(const ArcState& z) {
  Eigen::Matrix<double, 1, 13> g = Eigen::Matrix<double, 1, 13>::Zero();
  const Vec3 R = z.segment<3>(0), V = z.segment<3>(3), P = z.segment<3>(6), D = z.segment<3>(9);
  g.segment<3>(0) = (gravity_gradient(R) * P).transpose();  // G_R symmetric
  g.segment<3>(3) = -D.transpose();
  g.segment<3>(6) = gravity(R).transpose();
  g.segment<3>(9) = -V.transpose();
  return g;
}

// Difference between the inverse-square and the omega field at z (mu = 1): rows V and Pdot of
// k = [0; g(R) + w^2 R; 0; (G(R) + w^2 I) P; 0], with dk/dz and dk/dw.
struct FieldDifference {
  ArcState k = ArcState::Zero();
  Mat13 dk_dz = Mat13::Zero();
  ArcState dk_dw = ArcState::Zero();
};
FieldDifference field_difference(const ArcState& z, double w) {
  FieldDifference d;
  const Vec3 R = z.segment<3>(0), P = z.segment<3>(6);
  const double r2 = R.squaredNorm(), r = std::sqrt(r2), r5 = r2 * r2 * r;
  const Mat3 G = gravity_gradient(R);
  const double w2 = w * w;
  d.k.segment<3>(3) = gravity(R) + w2 * R;
  d.k.segment<3>(9) = G * P + w2 * P;
  d.dk_dz.block<3, 3>(3, 0) = G + w2 * Mat3::Identity();
  // d(G(R) P)/dR = 3 ((R.P) I + R P^T + P R^T) / r^5 - 15 (R.P) R R^T / r^7
  const double rp = R.dot(P);
  d.dk_dz.block<3, 3>(9, 0) =
      (3.0 / r5) * (rp * Mat3::Identity() + R * P.transpose() + P * R.transpose()) -
      (15.0 * rp / (r5 * r2)) * (R * R.transpose());
  d.dk_dz.block<3, 3>(9, 6) = G + w2 * Mat3::Identity();
  d.dk_dw.segment<3>(3) = 2.0 * w * R;
  d.dk_dw.segment<3>(9) = 2.0 * w * P;
  return d;
}

double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace

double transversality(const ArcState& z) {
  return z.segment<3>(6).dot(gravity(z.segment<3>(0))) - z.segment<3>(9).dot(z.segment<3>(3));
}

Vec3 burn_direction(const BurnEstimate& b, const Vec6& x) {
  const Vec3 r = x.head<3>(), v = x.tail<3>();
  switch (b.direction) {
    case BurnDirection::Posigrade:
      return v.normalized();
    case BurnDirection::Retrograde:
      return -v.normalized();
    case BurnDirection::OrbitNormal:
      return r.cross(v).normalized();
    case BurnDirection::AntiNormal:
      return -r.cross(v).normalized();
    case BurnDirection::Vector:
      return b.vector.normalized();
  }
  return v.normalized();
}

Setup make_setup(const MultiburnProblem& p) {
  Setup s;
  s.n = static_cast<int>(p.burns.size());
  s.du = p.initial_state.head<3>().norm();
  s.tu = std::sqrt(s.du * s.du * s.du / p.mu);
  const double vu = s.du / s.tu;
  const double accel_unit = s.du / (s.tu * s.tu);
  s.thrust = p.thrust_N / p.mass_kg / accel_unit;
  s.c = p.isp_s * p.g0 / vu;
  s.x0 << p.initial_state.head<3>() / s.du, p.initial_state.tail<3>() / vu;
  s.xf << p.final_state.head<3>() / s.du, p.final_state.tail<3>() / vu;
  s.body_radius = p.body_radius_m / s.du;
  s.burns = p.burns;
  for (auto& b : s.burns) {
    b.ignition_s /= s.tu;
    b.cutoff_s /= s.tu;
  }
  s.constrained_arcs = p.nonnegative_arcs;
  return s;
}

void add_default_constraints(Setup& s, bool burns_and_interior) {
  if (burns_and_interior) {
    for (int arc = 1; arc < 2 * s.n; ++arc) s.constrained_arcs.push_back(arc);
  }
  std::sort(s.constrained_arcs.begin(), s.constrained_arcs.end());
  s.constrained_arcs.erase(std::unique(s.constrained_arcs.begin(), s.constrained_arcs.end()),
                           s.constrained_arcs.end());
}

OmegaSegment omega_segment(const Setup& s, const ArcState& z0, double h, bool corrected) {
  OmegaSegment out;
  Vec3 dw_dr;
  const double w = schuler_frequency(1.0, z0.head<3>(), &dw_dr);
  out.omega = w;
  Eigen::Matrix<double, 1, 13> dw_dz = Eigen::Matrix<double, 1, 13>::Zero();
  dw_dz.head<3>() = dw_dr.transpose();
  LinearGravityArcOptions lo;
  lo.with_partials = true;  // the costate block (Psi) is needed even without partials
  if (!corrected) {
    const auto arc = linear_gravity_arc(w, s.thrust, s.c, z0, h, lo);
    out.z = arc.z;
    out.dz_dz0 = arc.dz_dz0 + arc.dz_domega * dw_dz;
    out.dz_dh = arc.dz_dtau;
    return out;
  }
  // Kick (h/2), omega arc (h), kick (h/2), all with the omega of the segment start.
  const FieldDifference ka = field_difference(z0, w);
  const ArcState za = z0 + 0.5 * h * ka.k;
  const Mat13 dza_dz0 = Mat13::Identity() + 0.5 * h * (ka.dk_dz + ka.dk_dw * dw_dz);
  const ArcState dza_dh = 0.5 * ka.k;
  const auto arc = linear_gravity_arc(w, s.thrust, s.c, za, h, lo);
  const Mat13 dzb_dz0 = arc.dz_dz0 * dza_dz0 + arc.dz_domega * dw_dz;
  const ArcState dzb_dh = arc.dz_dz0 * dza_dh + arc.dz_dtau;
  const FieldDifference kb = field_difference(arc.z, w);
  const Mat13 kick_b = Mat13::Identity() + 0.5 * h * kb.dk_dz;
  out.z = arc.z + 0.5 * h * kb.k;
  out.dz_dz0 = kick_b * dzb_dz0 + 0.5 * h * kb.dk_dw * dw_dz;
  out.dz_dh = kick_b * dzb_dh + 0.5 * kb.k;
  return out;
}

BurnArc burn_arc(const Setup& s, const ModelOptions& m, const ArcState& z0, double tau,
                 bool partials) {
  BurnArc out;
  if (m.model == ArcModel::InverseSquare) {
    const PrimerThrustModel model(1.0, s.thrust, s.c);
    propagation::IntegratorOptions io;
    io.rel_tol = m.integration_tolerance;
    io.abs_tol = m.integration_tolerance;
    if (tau == 0.0) {
      out.z = z0;
      out.dz_dz0.setIdentity();
    } else {
      const auto r = propagation::propagate(model, 0.0, z0, tau, io, partials);
      out.z = r.x;
      out.dz_dz0 = partials ? Mat13(r.stm) : Mat13(Mat13::Zero());
    }
    out.dz_dtau = model.derivative(0.0, out.z);
    const Vec3 R = out.z.segment<3>(0);
    out.g_end = gravity(R);
    if (partials) {
      const Mat3 G = gravity_gradient(R);
      out.dg_dz0 = G * out.dz_dz0.topRows<3>();
      out.dg_dtau = G * out.dz_dtau.head<3>();
    }
    out.lambda_transition = out.dz_dz0.block<6, 6>(6, 6);
    return out;
  }
  // Omega program: closed-form arcs, `segments` pieces each re-initializing omega (eq 24);
  // several segments carry the inverse-square correction kicks (see omega_segment).
  const int segs = std::max(1, m.omega_segments);
  const bool corrected = segs > 1;
  const double ts = tau / segs;
  ArcState z = z0;
  Mat13 J = Mat13::Identity();
  ArcState Jt = ArcState::Zero();
  double w = 0.0;
  for (int k = 0; k < segs; ++k) {
    const OmegaSegment seg = omega_segment(s, z, ts, corrected);
    Jt = seg.dz_dz0 * Jt + seg.dz_dh / segs;
    J = seg.dz_dz0 * J;
    z = seg.z;
    w = seg.omega;
  }
  out.z = z;
  out.dz_dz0 = J;
  out.dz_dtau = Jt;
  const Vec3 R = z.head<3>();
  if (corrected) {
    // The corrected segments end on the inverse-square field: no gravity discontinuity.
    out.g_end = gravity(R);
    if (partials) {
      const Mat3 G = gravity_gradient(R);
      out.dg_dz0 = G * J.topRows<3>();
      out.dg_dtau = G * Jt.head<3>();
    }
  } else {
    // G_b = -w^2 R(tau) with w from |R| at ignition (eq 24).
    out.g_end = -w * w * R;
    if (partials) {
      const double r0 = z0.head<3>().norm();
      const Eigen::Matrix<double, 1, 3> dw2_dr =
          (-3.0 / std::pow(r0, 5)) * z0.head<3>().transpose();
      Eigen::Matrix<double, 3, 13> dg = -w * w * J.topRows<3>();
      dg.leftCols<3>() -= R * dw2_dr;
      out.dg_dz0 = dg;
      out.dg_dtau = -w * w * Jt.head<3>();
    }
  }
  out.lambda_transition = J.block<6, 6>(6, 6);
  return out;
}

Evaluation evaluate(const Setup& s, const ModelOptions& m, const VecX& alpha, bool partials) {
  const int n = s.n, N = s.unknowns();
  if (alpha.size() != N) throw InputError("evaluate: alpha has the wrong size");
  Evaluation ev;
  ev.t.resize(2 * n + 2);
  ev.t[0] = 0.0;
  for (int k = 1; k <= 2 * n + 1; ++k) ev.t[k] = alpha[6 + k - 1];
  ev.z.resize(2 * n + 2);
  ev.z[0] << s.x0, alpha.head<6>(), 1.0;
  std::vector<MatX> S;
  std::vector<MatX> dG;  // d G_b(end)/d alpha per burn, 3 x N
  if (partials) {
    S.resize(2 * n + 2);
    S[0] = MatX::Zero(13, N);
    S[0].block(6, 0, 6, 6).setIdentity();
  }
  ev.g_burn_end.resize(n);
  for (int k = 0; k <= 2 * n; ++k) {
    const double tau = ev.t[k + 1] - ev.t[k];
    VecX dtau;
    if (partials) {
      dtau = VecX::Zero(N);
      dtau[6 + k] += 1.0;
      if (k >= 1) dtau[6 + k - 1] -= 1.0;
    }
    if (k % 2 == 0) {
      const auto c = kepler_coast_arc(1.0, ev.z[k], tau, partials);
      ev.z[k + 1] = c.z;
      if (partials) S[k + 1] = c.dz_dz0 * S[k] + c.dz_dtau * dtau.transpose();
    } else {
      const auto b = burn_arc(s, m, ev.z[k], tau, partials);
      ev.z[k + 1] = b.z;
      ev.g_burn_end[k / 2] = b.g_end;
      if (partials) {
        S[k + 1] = b.dz_dz0 * S[k] + b.dz_dtau * dtau.transpose();
        dG.emplace_back(b.dg_dz0 * S[k] + b.dg_dtau * dtau.transpose());
      }
    }
  }
  ev.f = VecX::Zero(N);
  if (partials) ev.F = MatX::Zero(N, N);
  const ArcState& zf = ev.z[2 * n + 1];
  ev.f.head<6>() = zf.head<6>() - s.xf;
  if (partials) ev.F.topRows(6) = S[2 * n + 1].topRows(6);
  ev.f[6] = transversality(zf);
  if (partials) ev.F.row(6) = transversality_gradient(zf) * S[2 * n + 1];
  ev.f[7] = alpha.head<6>().squaredNorm() - 1.0;
  if (partials) ev.F.block(7, 0, 1, 6) = 2.0 * alpha.head<6>().transpose();
  int row = 8;
  for (int i = 1; i <= n - 1; ++i, ++row) {
    const ArcState& za = ev.z[2 * i];
    const ArcState& zb = ev.z[2 * i + 1];
    const Vec3 Pa = za.segment<3>(6), Pb = zb.segment<3>(6), Ra = za.head<3>();
    const double ma = za[12];
    const Vec3 dg = ev.g_burn_end[i - 1] - gravity(Ra);  // G_b - G_c at the burn end (eq 44)
    const double corr = (ma / s.thrust) * Pa.dot(dg);
    ev.f[row] = Pa.norm() - Pb.norm() + corr;
    if (partials) {
      const MatX& Sa = S[2 * i];
      const MatX& Sb = S[2 * i + 1];
      Eigen::RowVectorXd g = (Pa.normalized()).transpose() * Sa.middleRows(6, 3) -
                             (Pb.normalized()).transpose() * Sb.middleRows(6, 3);
      g += (Pa.dot(dg) / s.thrust) * Sa.row(12);
      g += (ma / s.thrust) * dg.transpose() * Sa.middleRows(6, 3);
      g += (ma / s.thrust) * Pa.transpose() * (dG[i - 1] - gravity_gradient(Ra) * Sa.topRows(3));
      ev.F.row(row) = g;
    }
  }
  for (int i = 1; i <= n; ++i, ++row) {
    ev.f[row] = transversality(ev.z[2 * i]) - transversality(ev.z[2 * i - 1]);
    if (partials) {
      ev.F.row(row) = transversality_gradient(ev.z[2 * i]) * S[2 * i] -
                      transversality_gradient(ev.z[2 * i - 1]) * S[2 * i - 1];
    }
  }
  if (!ev.f.allFinite() || (partials && !ev.F.allFinite())) {
    throw NumericalError("evaluate: non-finite boundary conditions");
  }
  return ev;
}

EstimateResult estimate_costate(const Setup& s, const MultiburnOptions& options) {
  const int n = s.n;
  ModelOptions om;
  om.model = ArcModel::Omega;
  om.omega_segments = options.omega_segments;
  std::vector<double> t(2 * n + 2, 0.0);
  for (int i = 0; i < n; ++i) {
    t[2 * i + 1] = s.burns[i].ignition_s;
    t[2 * i + 2] = s.burns[i].cutoff_s;
  }
  ArcState z0;
  z0 << s.x0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  const ArcState z1 = kepler_coast_arc(1.0, z0, t[1], false).z;
  const Vec6 x1 = z1.head<6>();
  const Vec3 P1 = burn_direction(s.burns[0], x1);
  Vec3 D1 = -x1.head<3>().normalized();  // unit vector along gravity (OPBURN, Figure 1)

  EstimateResult out;
  ArcState z_end;
  for (int it = 0;; ++it) {
    ArcState z;
    z << x1, P1, D1, 1.0;
    std::vector<Vec6> xs(n), lam(n);
    std::vector<Mat6> A(n);
    for (int i = 0; i < n; ++i) {
      xs[i] = z.head<6>();
      lam[i] = z.segment<6>(6);
      const auto b = burn_arc(s, om, z, t[2 * i + 2] - t[2 * i + 1], false);
      z = b.z;
      if (i < n - 1) {
        const auto c = kepler_coast_arc(1.0, z, t[2 * i + 3] - t[2 * i + 2], true);
        A[i] = c.dz_dz0.block<6, 6>(6, 6) * b.lambda_transition;  // eq 51
        z = c.z;
      }
    }
    z_end = z;
    std::vector<Vec3> want(n);
    double worst = 0.0;
    for (int i = 0; i < n; ++i) {
      want[i] = burn_direction(s.burns[i], xs[i]);
      worst = std::max(worst, angle_between(lam[i].head<3>(), want[i]));
    }
    out.worst_angle_rad = worst;
    out.iterations = it;
    if (worst <= options.direction_tolerance_rad) {
      out.directions_met = true;
      break;
    }
    if (n == 1 || it >= options.estimation_max_iterations) break;
    // Eqs 56-59: Pdot_{n-1} from the last burn-coast arc, then back to Pdot_1.
    auto solve = [](const Mat3& M, const Vec3& b) {
      Eigen::JacobiSVD<Mat3> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
      svd.setThreshold(1e-8);
      return Vec3(svd.solve(b));
    };
    const Mat6& Al = A[n - 2];
    Vec3 D = solve(Al.block<3, 3>(0, 3), want[n - 1] - Al.block<3, 3>(0, 0) * want[n - 2]);
    for (int i = n - 3; i >= 0; --i) {
      D = solve(A[i].block<3, 3>(3, 3), D - A[i].block<3, 3>(3, 0) * want[i]);
    }
    D1 = D;
  }
  // Costate at t0 (coast back along the initial orbit), normalized |lambda(t0)| = 1 (eq 31).
  ArcState z1l;
  z1l << x1, P1, D1, 1.0;
  Vec6 lam0 = kepler_coast_arc(1.0, z1l, -t[1], false).z.segment<6>(6);
  lam0 /= lam0.norm();
  // Final coast estimate. After the last burn the vehicle is meant to be on the target orbit,
  // so the coast is timed on that orbit: the signed angle from the direction of R(t2n) to R_F
  // (in (-pi, pi], the final coast may be negative) over the target's mean motion, with the
  // eccentric anomaly for an elliptic target. The post-burn orbit of a rough estimate can be far
  // from the target (an apogee three times too high in the GEO case of Table V), so timing the
  // coast on it puts the final time revolutions away.
  const Vec3 r = z_end.head<3>();
  const Vec3 rf = s.xf.head<3>(), vf = s.xf.tail<3>();
  const Vec3 hf = rf.cross(vf);
  const Vec3 r_in_plane = r - hf.normalized().dot(r) * hf.normalized();
  const double theta = std::atan2(hf.normalized().dot(r_in_plane.cross(rf)), r_in_plane.dot(rf));
  const double energy_f = 0.5 * vf.squaredNorm() - 1.0 / rf.norm();
  double dt;
  if (energy_f < 0.0) {
    // Kepler's equation on the target ellipse: mean anomaly difference between the true
    // anomaly of R_F and that of R_F rotated back by theta.
    const double a = -0.5 / energy_f;
    const Vec3 ev = vf.cross(hf) - rf.normalized();
    const double e = std::min(ev.norm(), 0.99);
    const double nu_f = e > 1e-10 ? std::atan2(hf.normalized().dot(ev.cross(rf)), ev.dot(rf)) : 0.0;
    auto mean_anomaly = [&](double nu) {
      return mean_from_eccentric_anomaly(eccentric_from_true_anomaly(nu, e), e);
    };
    double dM = mean_anomaly(nu_f) - mean_anomaly(nu_f - theta);
    dM = std::remainder(dM, 2.0 * constants::kPi);
    dt = dM * std::sqrt(a * a * a);
  } else {
    dt = theta * rf.norm() / vf.norm();
  }
  // Timing the coast on the target orbit presumes the estimate ends near it. When the
  // post-burn orbit's energy is more than 10 % off the target's (Table V's GEO estimates: 37 %
  // and 69 %) the phase of R(t2n) says little about where the converged last burn ends, and a
  // zero final coast (the last burn ending at the final point) is tried first.
  const double energy_end = 0.5 * z_end.segment<3>(3).squaredNorm() - 1.0 / r.norm();
  const bool near_target = std::abs(energy_end - energy_f) <= 0.1 * std::abs(energy_f);
  out.final_coast_primary = near_target ? dt : 0.0;
  out.final_coast_alternative = near_target ? 0.0 : dt;
  out.alpha = VecX::Zero(s.unknowns());
  out.alpha.head<6>() = lam0;
  for (int k = 1; k <= 2 * n; ++k) out.alpha[6 + k - 1] = t[k];
  out.alpha[6 + 2 * n] = t[2 * n] + out.final_coast_primary;
  return out;
}

}  // namespace targetkit::optimal::detail
