// Frames and dynamics of the landing simulation (Rea & Bishop section XII, Table 4) checked
// against independent invariants: round trips, published derived values, conservation laws and
// an independent inertial-frame integration.
#include <gtest/gtest.h>

#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/descent/problem.hpp"
#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/planet.hpp"

using namespace targetkit;
using namespace targetkit::sim;
using constants::kDegToRad;

TEST(Planet, ReaBishopMoonTable4) {
  const Planet m = rea_bishop_moon();
  EXPECT_DOUBLE_EQ(m.radius, 1737.4e3);  // Table 4
  EXPECT_DOUBLE_EQ(m.gm, 4.9028e12);     // Table 4, 4.9028e3 km^3/s^2
  // sidereal period 655.728 h (Table 4)
  EXPECT_NEAR(constants::kTwoPi / m.rotation_rate / 3600.0, 655.728, 1e-9);
  // ERRATA.md: GM/R^2 = 1.624 m/s^2 (vs Table 3's 1.635)
  EXPECT_NEAR(m.surface_gravity(), 1.624, 5e-4);
}

TEST(Planet, InertialFixedRoundTripAndRelativeVelocity) {
  const Planet m = rea_bishop_moon();
  Vec6 x;
  x << 1.2e6, -0.7e6, 1.1e6, 120.0, -35.0, 410.0;
  for (double t : {0.0, 37.5, 5.0e4}) {
    const Vec6 f = inertial_to_fixed(x, m, t);
    EXPECT_LT((fixed_to_inertial(f, m, t) - x).norm(), 1e-8);
    EXPECT_NEAR(f.head<3>().norm(), x.head<3>().norm(), 1e-6);
  }
  // a point at rest on the surface moves inertially at omega R cos(lat), eastward
  const double lat = 58.9 * kDegToRad;
  Vec6 rest;
  rest << spherical_to_fixed(lat, 0.3, 0.0, m), Vec3::Zero();
  const Vec6 in = fixed_to_inertial(rest, m, 0.0);
  EXPECT_NEAR(in.tail<3>().norm(), m.rotation_rate * m.radius * std::cos(lat), 1e-12);
}

TEST(Planet, TopocentricFrameAxesAndRoundTrip) {
  const Planet m = rea_bishop_moon();
  const auto f = topocentric_frame(58.9 * kDegToRad, 146.73 * kDegToRad, m);
  // orthonormal, right-handed E x N = U
  EXPECT_LT((f.enu_to_fixed.transpose() * f.enu_to_fixed - Mat3::Identity()).norm(), 1e-14);
  EXPECT_LT((f.enu_to_fixed.col(0).cross(f.enu_to_fixed.col(1)) - f.enu_to_fixed.col(2)).norm(),
            1e-14);
  // up is radial, north points toward +z, east is horizontal
  EXPECT_NEAR(f.enu_to_fixed.col(2).dot(f.origin_fixed.normalized()), 1.0, 1e-15);
  EXPECT_GT(f.enu_to_fixed(2, 1), 0.0);
  EXPECT_NEAR(f.enu_to_fixed(2, 0), 0.0, 1e-15);
  // a point at Z = h above the origin has geocentric altitude h
  Vec6 topo;
  topo << 0.0, 0.0, 100.0, 0.0, 0.0, -5.0;
  const Vec6 fx = topocentric_to_fixed(topo, f);
  const auto sp = fixed_to_spherical(fx.head<3>(), m);
  EXPECT_NEAR(sp.altitude_m, 100.0, 1e-8);
  EXPECT_NEAR(sp.latitude_rad, 58.9 * kDegToRad, 1e-14);
  EXPECT_NEAR(sp.longitude_rad, 146.73 * kDegToRad, 1e-14);
  EXPECT_NEAR(local_motion(fx).altitude_rate_mps, -5.0, 1e-12);
  Vec6 y;
  y << 1234.0, -5678.0, 900.0, 12.0, 3.0, -4.0;
  EXPECT_LT((fixed_to_topocentric(topocentric_to_fixed(y, f), f) - y).norm(), 1e-8);
  EXPECT_THROW(topocentric_frame(90.0 * kDegToRad, 0.0, m), InputError);
  EXPECT_THROW(topocentric_frame(std::nan(""), 0.0, m), InputError);
}

TEST(Planet, DivertSiteOffsetsPerErrata) {
  // ERRATA.md: Table 2's divert coordinates (dlat 0.01649 deg, dlon 0.03298 deg at 58.9 deg)
  // put the site 0.50 km north and 0.52 km east of the primary.
  const Planet m = rea_bishop_moon();
  const auto p = rea_bishop_primary_target();
  const auto d = rea_bishop_divert_target();
  const auto f = topocentric_frame(p.latitude_deg * kDegToRad, p.longitude_deg * kDegToRad, m);
  Vec6 x;
  x << spherical_to_fixed(d.latitude_deg * kDegToRad, d.longitude_deg * kDegToRad, 0.0, m),
      Vec3::Zero();
  const Vec6 t = fixed_to_topocentric(x, f);
  EXPECT_NEAR(t[1], 500.0, 5.0);
  EXPECT_NEAR(t[0], 520.0, 5.0);
}

TEST(Planet, LocalAnglesAndMotion) {
  const Planet m = rea_bishop_moon();
  const double lat = 30.0 * kDegToRad, lon = -40.0 * kDegToRad;
  const Mat3 enu = enu_to_fixed_matrix(lon, lat);
  Vec6 x;
  const double g = -18.65 * kDegToRad, psi = 104.0 * kDegToRad;
  x << spherical_to_fixed(lat, lon, 6000.0, m),
      enu * Vec3(350.0 * std::cos(g) * std::sin(psi), 350.0 * std::cos(g) * std::cos(psi),
                 350.0 * std::sin(g));
  const auto lm = local_motion(x);
  EXPECT_NEAR(lm.speed_mps, 350.0, 1e-10);
  EXPECT_NEAR(lm.flight_path_rad, g, 1e-13);
  EXPECT_NEAR(lm.azimuth_rad, psi, 1e-13);
  EXPECT_NEAR(lm.altitude_rate_mps, 350.0 * std::sin(g), 1e-10);
  const auto la = local_angles(x.head<3>(), enu * Vec3(0.0, -1.0, 1.0));  // up and south
  EXPECT_NEAR(la.pitch_rad, 45.0 * kDegToRad, 1e-13);
  EXPECT_NEAR(la.azimuth_rad, 180.0 * kDegToRad, 1e-13);
}

TEST(Planet, GuidanceGravityEq109) {
  // eq 109: g_GD = (0, 0, -g_o + V_h^2 / R) with V_h the inertial horizontal velocity.
  Planet m = rea_bishop_moon();
  m.rotation_rate = 0.0;
  const Vec3 r(0.0, 0.0, m.radius + 6000.0);
  Vec6 x;
  x << r, Vec3(300.0, 400.0, -100.0);  // horizontal 500 m/s at the pole
  const Vec3 g = guidance_gravity(x, m, 1.635, true);
  EXPECT_NEAR(g.z(), -1.635 + 500.0 * 500.0 / r.norm(), 1e-15);
  EXPECT_EQ(g.x(), 0.0);
  EXPECT_EQ(g.y(), 0.0);
  EXPECT_DOUBLE_EQ(guidance_gravity(x, m, 1.635, false).z(), -1.635);
  // with rotation: a vehicle at rest on the equator has V_h = omega R
  const Planet moon = rea_bishop_moon();
  Vec6 rest;
  rest << moon.radius, 0.0, 0.0, 0.0, 0.0, 0.0;
  const double vh = moon.rotation_rate * moon.radius;
  EXPECT_NEAR(guidance_gravity(rest, moon, 1.635, true).z(), -1.635 + vh * vh / moon.radius, 1e-15);
}

namespace {

template <class F>
Vec6 rk4(F f, Vec6 x, double t0, double t1, int n) {
  const double h = (t1 - t0) / n;
  double t = t0;
  for (int i = 0; i < n; ++i) {
    const Vec6 k1 = f(x, t), k2 = f(x + 0.5 * h * k1, t + 0.5 * h),
               k3 = f(x + 0.5 * h * k2, t + 0.5 * h), k4 = f(x + h * k3, t + h);
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    t += h;
  }
  return x;
}

}  // namespace

TEST(Planet, RotatingFrameDynamicsMatchInertialIntegration) {
  // Independent path: integrate -GM r/r^3 + a in the inertial frame and rotate, versus the
  // rotating-frame equations (Coriolis, centrifugal). The Moon's rotation is exaggerated 1000x
  // so the apparent forces matter.
  Planet m = rea_bishop_moon();
  m.rotation_rate *= 1000.0;
  const Vec3 a_in_fixed(0.3, -1.2, 2.0);  // constant thrust acceleration in fixed axes
  Vec6 x0;
  x0 << spherical_to_fixed(0.4, 1.1, 8000.0, m), Vec3(200.0, -150.0, -30.0);
  const Vec6 xf =
      rk4([&](const Vec6& x, double) { return fixed_frame_derivative(x, a_in_fixed, m); }, x0, 0.0,
          200.0, 4000);
  const Vec6 xi = rk4(
      [&](const Vec6& x, double t) {
        Vec6 d;
        const Vec3 r = x.head<3>();
        d.head<3>() = x.tail<3>();
        d.tail<3>() = -m.gm * r / std::pow(r.norm(), 3) +
                      inertial_to_fixed_matrix(m, t).transpose() * a_in_fixed;
        return d;
      },
      fixed_to_inertial(x0, m, 0.0), 0.0, 200.0, 4000);
  const Vec6 xi_f = inertial_to_fixed(xi, m, 200.0);
  EXPECT_LT((xi_f.head<3>() - xf.head<3>()).norm(), 1e-6);
  EXPECT_LT((xi_f.tail<3>() - xf.tail<3>()).norm(), 1e-8);
}

TEST(Planet, JacobiIntegralConservedWithoutThrust) {
  // E = v^2/2 - GM/r - |omega x r|^2/2 is constant in the rotating frame without thrust.
  Planet m = rea_bishop_moon();
  m.rotation_rate *= 500.0;
  auto jacobi = [&](const Vec6& x) {
    return 0.5 * x.tail<3>().squaredNorm() - m.gm / x.head<3>().norm() -
           0.5 * m.spin().cross(Vec3(x.head<3>())).squaredNorm();
  };
  Vec6 x0;
  x0 << spherical_to_fixed(0.9, -2.0, 20000.0, m), Vec3(900.0, 300.0, 10.0);
  const Vec6 x1 =
      rk4([&](const Vec6& x, double) { return fixed_frame_derivative(x, Vec3::Zero(), m); }, x0,
          0.0, 600.0, 6000);
  EXPECT_NEAR(jacobi(x1), jacobi(x0), 1e-9 * std::abs(jacobi(x0)));
}

TEST(Landing, InitialStateConventions) {
  LandingConfig c;
  // local horizontal: the Table 1 quantities come back exactly at the vehicle
  const Vec6 x = initial_fixed_state(c, c.initial);
  const auto sp = fixed_to_spherical(x.head<3>(), c.planet);
  const auto lm = local_motion(x);
  EXPECT_NEAR(sp.altitude_m, 6000.0, 1e-8);
  EXPECT_NEAR(lm.speed_mps, 350.0, 1e-10);
  EXPECT_NEAR(lm.flight_path_rad, -18.65 * kDegToRad, 1e-13);
  EXPECT_NEAR(lm.azimuth_rad, 104.0 * kDegToRad, 1e-13);
  const auto f = topocentric_frame(58.9 * kDegToRad, 146.73 * kDegToRad, c.planet);
  const Vec6 topo = fixed_to_topocentric(x, f);
  // radial projection of the tangent-plane point: the horizontal direction is kept
  EXPECT_NEAR(std::atan2(topo[1], topo[0]), std::atan2(3100.0, -21120.0), 1e-12);
  // target frame: identical to descent::topocentric_state of Table 1
  c.convention = StateConvention::TargetFrame;
  const Vec6 y = fixed_to_topocentric(initial_fixed_state(c, c.initial), f);
  const Vec6 expect = descent::topocentric_state(3100.0, -21120.0, 6000.0, 350.0,
                                                 -18.65 * kDegToRad, 104.0 * kDegToRad);
  EXPECT_LT((y - expect).norm(), 1e-8);
}
