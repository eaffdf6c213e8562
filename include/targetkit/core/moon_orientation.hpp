#pragma once
/// @file Orientation of the Moon's body-fixed frame in the ICRF: the IAU/IAG Working Group on
/// Cartographic Coordinates and Rotational Elements (WGCCRE) model of its 2009 report, Archinal
/// et al. (2011), Celest. Mech. Dyn. Astr. 109:101-135, Table 2 (the Moon's pole right ascension
/// alpha0, declination delta0 and prime-meridian angle W, each with the periodic terms in the
/// arguments E1..E13). The frame it defines is the "IAU Moon" body-fixed frame (SPICE's
/// IAU_MOON): z along the pole (alpha0, delta0), x through the prime meridian at W from the
/// node of the Moon's equator on the ICRF equator. It is the report's series approximation of
/// the lunar orientation (not the JPL DE numerically integrated libration, which Targetkit does
/// not read); ERFA has no lunar orientation. Checked against NAIF SPICE values of the same model
/// (tests/core/test_moon_orientation.cpp).
#include "targetkit/core/epoch.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit {

/// The Moon's rotational elements at an epoch [rad]: alpha0, delta0 in ICRF axes and W reduced
/// to [0, 2 pi).
struct MoonRotationalElements {
  double pole_right_ascension_rad = 0.0;
  double pole_declination_rad = 0.0;
  double prime_meridian_rad = 0.0;
};

/// WGCCRE 2009 alpha0, delta0 and W at `epoch` (TDB; d in days and T in Julian centuries of
/// TDB from J2000.0, as the report defines them).
MoonRotationalElements iau_moon_rotational_elements(const Epoch& epoch);

/// ICRF -> IAU Moon body-fixed rotation at `epoch`: r_fixed = M r_icrf with
/// M = R3(W) R1(pi/2 - delta0) R3(pi/2 + alpha0) (Archinal et al. 2011, section 2, Fig. 1).
Mat3 icrf_to_iau_moon_matrix(const Epoch& epoch);

}  // namespace targetkit
