#pragma once
// A published DE440s state vector (docs/frames.md, "A published DE440 state"): NAIF SPICE
// spkez(3, et, "J2000", "NONE", 301) on de440s.bsp, the Earth-Moon barycentre (NAIF 3) relative
// to the Moon (301) in J2000 (= ICRF axes for the DE kernels), geometric, at
// et = utc2et("2002 FEB 07 00:00:00") = 66312064.18493876 s TDB past J2000, as quoted with the
// SPICE session that produced it in nyx-space/anise, anise/tests/ephemerides/translation.rs
// (test de438s_translation_verif_emb2luna), which asserts its own reader against it.
#include "targetkit/core/types.hpp"

namespace targetkit::de440s_published {

inline constexpr double kEt = 66312064.18493876;  ///< [s TDB past J2000]
inline constexpr int kTarget = 3, kCenter = 301;  ///< NAIF codes: EMB relative to the Moon
/// [km, km/s]
inline Vec6 emb_from_moon_km() {
  Vec6 x;
  x << 8.1576590498004080e+04, 3.4547568919842143e+05, 1.4439185936206434e+05,
      -9.6071184502255447e-01, 2.0358322489248903e-01, 1.8380551484083130e-01;
  return x;
}
/// DE440's Earth/Moon mass ratio EMRAT (the kernel's header; Park et al. 2021, AJ 161:105):
/// EMB - Moon = EMRAT / (1 + EMRAT) (Earth - Moon).
inline constexpr double kEmrat = 81.3005682214972154;

}  // namespace targetkit::de440s_published
