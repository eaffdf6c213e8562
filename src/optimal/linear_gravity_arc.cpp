#include "targetkit/optimal/linear_gravity_arc.hpp"

#include <fmt/format.h>

#include <cmath>

#include "targetkit/core/error.hpp"
#include "targetkit/core/quadrature.hpp"

namespace targetkit::optimal {
namespace {

void require(bool ok, const char* name, const std::string& range, double value) {
  if (!ok) {
    throw InputError(fmt::format("linear_gravity_arc: {} must be {}, got {}", name, range, value));
  }
}

}  // namespace

double schuler_frequency(double mu, const Vec3& r0, Vec3* domega_dr0) {
  const double r = r0.norm();
  if (!(mu > 0.0) || !std::isfinite(mu)) {
    throw InputError(fmt::format("schuler_frequency: mu must be > 0 and finite, got {}", mu));
  }
  if (!(r > 0.0) || !std::isfinite(r)) {
    throw InputError(fmt::format("schuler_frequency: |R0| must be > 0 and finite, got {}", r));
  }
  const double omega = std::sqrt(mu / (r * r * r));
  if (domega_dr0) *domega_dr0 = (-1.5 * omega / (r * r)) * r0;  // d/dR0 of sqrt(mu) r^-3/2
  return omega;
}

LinearGravityArcResult linear_gravity_arc(double omega, double thrust, double exhaust_velocity,
                                          const ArcState& z0, double tau,
                                          const LinearGravityArcOptions& options) {
  require(omega > 0.0 && std::isfinite(omega), "omega [rad/s]", "> 0 and finite", omega);
  require(thrust >= 0.0 && std::isfinite(thrust), "thrust [N]", ">= 0 and finite", thrust);
  require(exhaust_velocity > 0.0 && std::isfinite(exhaust_velocity), "exhaust_velocity [m/s]",
          "> 0 and finite", exhaust_velocity);
  require(std::isfinite(tau), "tau [s]", "finite", tau);
  require(z0.allFinite(), "z0", "finite in every component", z0.norm());
  require(z0[12] > 0.0, "m0 [kg]", "> 0", z0[12]);
  require(options.nodes_per_panel >= 2 && options.nodes_per_panel <= 16, "nodes_per_panel",
          "in [2, 16]", options.nodes_per_panel);
  require(options.panel_angle > 0.0 && std::isfinite(options.panel_angle), "panel_angle [rad]",
          "> 0 and finite", options.panel_angle);

  const Vec3 r0 = z0.segment<3>(0), v0 = z0.segment<3>(3);
  const Vec3 p0 = z0.segment<3>(6), d0 = z0.segment<3>(9);
  const double m0 = z0[12];
  require(p0.norm() > 0.0, "|P0|", "> 0", p0.norm());
  const double beta = thrust / exhaust_velocity;  // mass flow [kg/s]
  const double m_end = m0 - beta * tau;
  require(m_end > 0.0, "final mass m0 - (T/c) tau [kg]", "> 0", m_end);

  const bool partials = options.with_partials;
  Vec3 w1 = Vec3::Zero(), w2 = Vec3::Zero();
  Mat3 dw1_dp = Mat3::Zero(), dw1_dd = Mat3::Zero(), dw2_dp = Mat3::Zero(), dw2_dd = Mat3::Zero();
  Vec3 dw1_dm = Vec3::Zero(), dw2_dm = Vec3::Zero(), dw1_dw = Vec3::Zero(), dw2_dw = Vec3::Zero();

  const GaussLegendreRule& rule = gauss_legendre_rule(options.nodes_per_panel);
  const int panels =
      std::max(1, static_cast<int>(std::ceil(std::abs(omega * tau) / options.panel_angle)));
  const double h = tau / panels;
  for (int k = 0; k < panels; ++k) {
    const double a = k * h;
    for (int q = 0; q < rule.n; ++q) {
      const double t = a + 0.5 * h * (rule.x[q] + 1.0);
      const double wt = 0.5 * h * rule.w[q];
      const double ct = std::cos(omega * t), st = std::sin(omega * t);
      const Vec3 P = p0 * ct + d0 * (st / omega);
      const double p = P.norm();
      if (!(p > 0.0)) {
        throw NumericalError("linear_gravity_arc: the primer vector vanishes on the arc");
      }
      const Vec3 u = P / p;
      const double m = m0 - beta * t;
      w1 += (wt * ct / m) * u;
      w2 += (wt * st / m) * u;
      if (partials) {
        const Mat3 M = (Mat3::Identity() - u * u.transpose()) / p;  // d u / d P
        const Vec3 dP_dw = -p0 * (t * st) + d0 * (t * ct / omega - st / (omega * omega));
        dw1_dp += (wt * ct * ct / m) * M;
        dw1_dd += (wt * ct * st / (omega * m)) * M;
        dw2_dp += (wt * st * ct / m) * M;
        dw2_dd += (wt * st * st / (omega * m)) * M;
        dw1_dm -= (wt * ct / (m * m)) * u;
        dw2_dm -= (wt * st / (m * m)) * u;
        const Vec3 Mdp = M * dP_dw;
        dw1_dw += (wt / m) * (Mdp * ct - u * (t * st));
        dw2_dw += (wt / m) * (Mdp * st + u * (t * ct));
      }
    }
  }

  const double c = std::cos(omega * tau), s = std::sin(omega * tau);
  const double T = thrust;
  LinearGravityArcResult out;
  const Vec3 R = r0 * c + v0 * (s / omega) + (T / omega) * (s * w1 - c * w2);
  const Vec3 V = -omega * s * r0 + c * v0 + T * (c * w1 + s * w2);
  const Vec3 P = p0 * c + d0 * (s / omega);
  const Vec3 D = -omega * s * p0 + c * d0;
  out.z << R, V, P, D, m_end;
  out.w << w1, w2;

  out.dz_dtau.segment<3>(0) = V;
  out.dz_dtau.segment<3>(3) = -omega * omega * R + (T / m_end) * P.normalized();
  out.dz_dtau.segment<3>(6) = D;
  out.dz_dtau.segment<3>(9) = -omega * omega * P;
  out.dz_dtau[12] = -beta;

  if (!partials) {
    out.dz_dz0.setZero();
    out.dz_domega.setZero();
    return out;
  }
  const Mat3 I = Mat3::Identity();
  auto& J = out.dz_dz0;
  J.setZero();
  J.block<3, 3>(0, 0) = c * I;
  J.block<3, 3>(0, 3) = (s / omega) * I;
  J.block<3, 3>(0, 6) = (T / omega) * (s * dw1_dp - c * dw2_dp);
  J.block<3, 3>(0, 9) = (T / omega) * (s * dw1_dd - c * dw2_dd);
  J.block<3, 1>(0, 12) = (T / omega) * (s * dw1_dm - c * dw2_dm);
  J.block<3, 3>(3, 0) = (-omega * s) * I;
  J.block<3, 3>(3, 3) = c * I;
  J.block<3, 3>(3, 6) = T * (c * dw1_dp + s * dw2_dp);
  J.block<3, 3>(3, 9) = T * (c * dw1_dd + s * dw2_dd);
  J.block<3, 1>(3, 12) = T * (c * dw1_dm + s * dw2_dm);
  J.block<3, 3>(6, 6) = c * I;
  J.block<3, 3>(6, 9) = (s / omega) * I;
  J.block<3, 3>(9, 6) = (-omega * s) * I;
  J.block<3, 3>(9, 9) = c * I;
  J(12, 12) = 1.0;

  auto& Jw = out.dz_domega;
  const double o2 = omega * omega;
  Jw.segment<3>(0) = -r0 * (tau * s) + v0 * (tau * c / omega - s / o2) -
                     (T / o2) * (s * w1 - c * w2) + (T * tau / omega) * (c * w1 + s * w2) +
                     (T / omega) * (s * dw1_dw - c * dw2_dw);
  Jw.segment<3>(3) = -r0 * (s + omega * tau * c) - v0 * (tau * s) + (T * tau) * (-s * w1 + c * w2) +
                     T * (c * dw1_dw + s * dw2_dw);
  Jw.segment<3>(6) = -p0 * (tau * s) + d0 * (tau * c / omega - s / o2);
  Jw.segment<3>(9) = -p0 * (s + omega * tau * c) - d0 * (tau * s);
  Jw[12] = 0.0;
  return out;
}

}  // namespace targetkit::optimal
