#pragma once
// The paper's example problems (OPBURN, NASA TN D-7882 Tables I and IV), as test inputs.
#include "targetkit/core/constants.hpp"
#include "targetkit/core/elements.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace opburn_cases {

/// A state in the tables' spherical form, angles in degrees (core's SphericalState in radians).
inline targetkit::Vec6 spherical_deg(double radius_m, double ra_deg, double dec_deg,
                                     double speed_mps, double fpa_deg, double az_deg) {
  using targetkit::constants::kDegToRad;
  return targetkit::spherical_to_cartesian({radius_m, ra_deg * kDegToRad, dec_deg * kDegToRad,
                                            speed_mps, fpa_deg * kDegToRad, az_deg * kDegToRad});
}

// Gravitational parameter implied by the circular speeds of Table IV (v^2 r = 3.98602e14).
inline constexpr double kMu = 3.98602e14;

/// Table I: example 1 or 2. Final radius 6 490 941 m (ERRATA: the English column, 21 295 738
/// ft), initial flight-path angle 0.2 deg (ERRATA). Burn estimates of Table II.
/// english_speeds: the speeds from Table I's English column (25 700 and 25 650 ft/s = 7833.36 and
/// 7818.12 m/s) instead of the metric column's rounded 7833 and 7818 m/s.
inline targetkit::optimal::MultiburnProblem shuttle_aoa(int example, bool english_speeds = false) {
  namespace to = targetkit::optimal;
  to::MultiburnProblem p;
  p.name = example == 1 ? "shuttle-aoa" : "shuttle-aoa-2";
  p.mu = kMu;
  p.initial_state = spherical_deg(6470763.0, 13.2, 0.0, 7833.0, 0.2, 90.0);
  if (example == 1) {
    p.final_state = spherical_deg(6490941.0, 258.5, 0.0, 7818.0, -0.715, 90.0);
  } else {
    p.final_state = spherical_deg(6490941.0, 261.5, 0.0, 7833.0, -0.815, 90.0);
  }
  if (english_speeds) {
    constexpr double kFoot = 0.3048;  // m
    p.initial_state = spherical_deg(6470763.0, 13.2, 0.0, 25700.0 * kFoot, 0.2, 90.0);
    p.final_state = example == 1
                        ? spherical_deg(6490941.0, 258.5, 0.0, 25650.0 * kFoot, -0.715, 90.0)
                        : spherical_deg(6490941.0, 261.5, 0.0, 25700.0 * kFoot, -0.815, 90.0);
  }
  p.thrust_N = 53378.0;
  p.isp_s = 313.2;
  p.mass_kg = 110239.0;
  p.burns = {{1.0, 95.0, to::BurnDirection::Posigrade, {}},
             {2413.0, 2460.0, to::BurnDirection::Retrograde, {}}};
  return p;
}

/// Table IV with `burns` = 2 or 3 and thrust [N] (Table IV(b): 133 447, 88 964, 44 482).
/// Switch-time estimates of Table V.
inline targetkit::optimal::MultiburnProblem geo_transfer(int burns, double thrust_N = 133447.0) {
  namespace to = targetkit::optimal;
  to::MultiburnProblem p;
  p.name = "geo-transfer";
  p.mu = kMu;
  p.initial_state = spherical_deg(6655965.0, -90.0, 0.0, 7738.64, 0.0, 90.0);
  p.final_state = spherical_deg(42164047.0, 180.0, 0.0, 3074.67, 0.0, 61.0);
  p.thrust_N = thrust_N;
  p.isp_s = 420.0;
  p.mass_kg = 45360.0;
  if (burns == 2) {
    p.burns = {{900.0, 1050.0, to::BurnDirection::Posigrade, {}},
               {20320.0, 20600.0, to::BurnDirection::Posigrade, {}}};
  } else {
    p.burns = {{1180.0, 1520.0, to::BurnDirection::Posigrade, {}},
               {10660.0, 10950.0, to::BurnDirection::Posigrade, {}},
               {29600.0, 29800.0, to::BurnDirection::Posigrade, {}}};
  }
  return p;
}

/// geo_transfer() with Table V's two-burn t2 misprint corrected: the printed 1050 s contradicts
/// the same column's burn-1 dV of 3163 m/s, which needs a 750 s burn at 133 447 N and Isp 420 s,
/// so t2 = 1650 s (docs/methods-opburn.md). Three burns are as printed.
inline targetkit::optimal::MultiburnProblem geo_transfer_estimate(int burns,
                                                                  double thrust_N = 133447.0) {
  auto p = geo_transfer(burns, thrust_N);
  if (burns == 2) p.burns[0].cutoff_s = 1650.0;
  return p;
}

/// Every burn estimate stretched about its midpoint by `factor` (the same propellant at
/// 1/factor of the thrust the estimates were made for).
inline void stretch_burns(targetkit::optimal::MultiburnProblem& p, double factor) {
  for (auto& b : p.burns) {
    const double mid = 0.5 * (b.ignition_s + b.cutoff_s);
    const double half = 0.5 * factor * (b.cutoff_s - b.ignition_s);
    b.ignition_s = mid - half;
    b.cutoff_s = mid + half;
  }
}

}  // namespace opburn_cases
