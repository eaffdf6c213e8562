// Tests of the CR3BP symmetric periodic-orbit corrector, continuation and stability.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

#include "derivative_check.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/propagation/cr3bp_families.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/propagation/propagator.hpp"

namespace tk = targetkit;
namespace tp = targetkit::propagation;
using tk::Mat6;
using tk::Vec6;

namespace {

// Earth-Moon mass ratio of the JPL Three-Body Periodic Orbits catalog
// (ssd-api.jpl.nasa.gov/periodic_orbits.api, sys=earth-moon: "mass_ratio":"1.215058560962404e-02").
constexpr double kMu = 1.215058560962404e-2;

// Catalog entry: one row of the API's "data" array, fields x, y, z, vx, vy, vz, jacobi, period,
// stability (nondimensional).
struct CatalogEntry {
  double x, z, vy, jacobi, period, stability;
};

// JPL Three-Body Periodic Orbits API v1.0, sys=earth-moon, family=halo, libr=2, branch=S
// (1535 members; response as stored in the public repository jacobwilliams/halo,
// data/periodic_orbits/periodic_orbits_earth-moon_L2_S.json). Two members:
// a halo of the unstable part of the family ...
constexpr CatalogEntry kL2SouthHalo{1.1437790007970816e+00,  -1.5745889976234634e-01,
                                    -2.2185445043160565e-01, 3.06221855646222,
                                    3.1418504361251296e+00,  77.831653419351};
// ... and a (linearly stable) near-rectilinear halo of the same family.
constexpr CatalogEntry kL2SouthNrho{1.0086713787548609e+00,  -1.7072269033976284e-01,
                                    -7.2211658961392852e-02, 3.06238825478793,
                                    1.3293004026458926e+00,  1.0};
// The same response's family limits: "period":[0.719170701817174, 3.41553080656285],
// "stability":[1, 606.112486635999] (the longest period and the largest index belong to the
// member nearest the bifurcation from the planar Lyapunov family).
constexpr double kL2HaloMaxPeriod = 3.41553080656285;
constexpr double kL2HaloMaxStability = 606.112486635999;

// JPL Three-Body Periodic Orbits API v1.0, sys=earth-moon, family=lyapunov, libr=1 (3108
// members) and family=dro (10998 members), as cached with query URLs in the public repository
// ethanliii/selene, data/orbits/jpl_reference.json (accessed 2026-10-02). One member each:
constexpr CatalogEntry kL1Lyapunov{0.8032276696449842, 0.0,
                                   0.3341065500451976, 3.08822007759733,
                                   3.208925672981277,  485.414013814097};
// (the catalog's DRO states start on the Earth side of the Moon, x0 < 1 - mu, vy0 > 0)
constexpr CatalogEntry kDro{0.7506486942139464, 0.0,
                            0.5992937561364515, 2.8968341125205,
                            4.186111121593711,  1.00000000003112};

// Near-rectilinear members of the same L2 southern family (same response as kL2SouthHalo; rows
// ordered by period, 0-based index in brackets):
// [13] x0 = 0.98942177550159893, the member the halo scenario steered by x0 could not reach: its
// perilune passes 37 km from the Moon's centre at |v| = 16 (a near-collision member of the
// point-mass CR3BP, inside the lunar radius of 1737.1 km) ...
constexpr CatalogEntry kL2SouthNrhoDeep{9.8942177550159893e-01,  -1.1462606895482699e-01,
                                        -1.4487728067196635e-02, 3.15053376489887,
                                        7.5306922593183889e-01,  1.00000614255396};
// [296] ... and the row nearest the 9:2 synodic resonance (2/9 of the mean synodic month
// 29.530588861 d, Meeus, Astronomical Algorithms 2nd ed., ch. 49: 6.5624 d = 1.48046 T* with the
// catalog's tunit = 382981.289129055 s), perilune 2931 km from the Moon's centre.
constexpr CatalogEntry kL2SouthNrho92{1.0196625817475922e+00,  -1.8041918731575562e-01,
                                      -9.8059824670690757e-02, 3.04890858931598,
                                      1.4799795545729917e+00,  1.25535328218046};
// Rows of the unstable side that bracket kL2SouthNrho92's z0 ([901], [902]) and its Jacobi
// constant ([949], [950]): the same values occur there a first time along the family from the
// bifurcation (the family's |z0| has its maximum near T = 2.346, C its minimum near T = 2.381).
struct CatalogZT {
  double z, jacobi, period;
};
constexpr CatalogZT kRow901{-1.8042194582578136e-01, 3.03875678178333, 2.9740615934428276};
constexpr CatalogZT kRow902{-1.8023736163547716e-01, 3.03895222753055, 2.9759544710569101};
constexpr CatalogZT kRow949{-1.7080600723552816e-01, 3.04879109601425, 3.0581004568359700};
constexpr CatalogZT kRow950{-1.7059045118240915e-01, 3.049012595736, 3.0597046940557475};
// The response's family limit "jacobi":[3.01517767456737, ...] (the fold of C).
constexpr double kL2HaloMinJacobi = 3.01517767456737;

// A state in the x-z symmetry plane moving along y (named at the call: three doubles swap).
struct PlaneState {
  double x = 0.0, z = 0.0, vy = 0.0;
};

Vec6 plane_state(const PlaneState& p) {
  Vec6 s = Vec6::Zero();
  s[0] = p.x;
  s[2] = p.z;
  s[4] = p.vy;
  return s;
}

// |x(T) - x(0)| after one full period (independent check of periodicity).
double closure_error(const tp::PeriodicOrbit& o) {
  const tk::dynamics::Cr3bp model(kMu);
  const auto res = tp::propagate(model, 0.0, o.x0, o.period, tp::tight_integrator_options(), false);
  return (res.x - o.x0).cwiseAbs().maxCoeff();
}

// The CR3BP flow is Hamiltonian in the canonical variables (r, p = v + w x r), w = z-hat,
// i.e. x_can = T x with T = [I 0; W I], W r = w x r. In the (r, v) state of the model the STM
// therefore preserves J' = T^T J T = [2W I; -I 0]: Phi^T J' Phi = J'.
void expect_symplectic_monodromy(const tp::PeriodicOrbit& o, double rel) {
  Mat6 j = tp::symplectic_unit();
  j(0, 1) = -2.0;
  j(1, 0) = 2.0;
  const Mat6& m = o.monodromy;
  const double scale = std::max(1.0, m.cwiseAbs().maxCoeff());
  EXPECT_LT((m.transpose() * j * m - j).cwiseAbs().maxCoeff(), rel * scale * scale);
  // A periodic orbit of an autonomous Hamiltonian system has a double multiplier 1.
  Eigen::EigenSolver<Mat6> es(m, false);
  int near_one = 0;
  for (int i = 0; i < 6; ++i) {
    if (std::abs(es.eigenvalues()[i] - std::complex<double>(1.0, 0.0)) < 1e-3) ++near_one;
  }
  EXPECT_GE(near_one, 2);
}

}  // namespace

// L2 southern halo from a perturbed guess (x0 of the catalog held fixed; z0, vy0 off by 1e-3
// and the period by 1 %): period and Jacobi constant reproduce the catalog to 1e-8.
TEST(PeriodicOrbit, CatalogL2SouthernHaloFromPerturbedGuess) {
  const auto& e = kL2SouthHalo;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x, .z = e.z + 1e-3, .vy = e.vy * (1.0 + 1e-3)}),
                           e.period * 1.01};
  const auto o = tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::X0, e.x, false);
  EXPECT_NEAR(o.period, e.period, 1e-8);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-8);
  EXPECT_NEAR(o.x0[2], e.z, 1e-8);
  EXPECT_NEAR(o.x0[4], e.vy, 1e-8);
  EXPECT_NEAR(o.stability_index, e.stability, 1e-5 * e.stability);
  EXPECT_LT(o.residual, 1e-11);
  EXPECT_LT(closure_error(o), 1e-9);
  expect_symplectic_monodromy(o, 1e-9);
}

// The stable near-rectilinear member: same check, with z0 held fixed this time. Its perilune
// passage is fast and close to the Moon, so the Newton basin is small: the guess is off by
// 1e-5 in x0 and 1e-4 (relative) in vy0 and in the period.
TEST(PeriodicOrbit, CatalogL2SouthernNrhoFromPerturbedGuess) {
  const auto& e = kL2SouthNrho;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x + 1e-5, .z = e.z, .vy = e.vy * (1.0 + 1e-4)}),
                           e.period * (1.0 + 1e-4)};
  const auto o = tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::Z0, e.z, false);
  EXPECT_NEAR(o.period, e.period, 1e-8);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-8);
  EXPECT_NEAR(o.x0[0], e.x, 1e-8);
  EXPECT_NEAR(o.stability_index, 1.0, 1e-6);
  EXPECT_LT(closure_error(o), 1e-9);
}

// With no guess at all: from the planar Lyapunov bifurcation, continued along the southern
// branch to the catalog member's Jacobi constant; the period must be the catalog's.
TEST(PeriodicOrbit, CatalogL2SouthernHaloFromBifurcationAtFixedJacobi) {
  const auto& e = kL2SouthHalo;
  const auto o = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern,
                                  tp::FixedQuantity::Jacobi, e.jacobi);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-10);
  EXPECT_NEAR(o.period, e.period, 1e-8);
  EXPECT_LT(o.x0[2], 0.0);
  EXPECT_NEAR(o.stability_index, e.stability, 1e-5 * e.stability);
  EXPECT_LT(closure_error(o), 1e-9);
}

// The bifurcation orbit bounds the catalog's L2 halo family: its period and stability index are
// the family maxima, reached by the catalog's member nearest the bifurcation to within the
// catalog's sampling (ours >= catalog, difference < 1e-6 relative for the period).
TEST(PeriodicOrbit, L2HaloBifurcationBoundsCatalogFamily) {
  const auto b = tp::halo_bifurcation(kMu, tp::LibrationPoint::L2);
  EXPECT_GE(b.period, kL2HaloMaxPeriod);
  EXPECT_LT(b.period - kL2HaloMaxPeriod, 1e-6 * kL2HaloMaxPeriod);
  EXPECT_NEAR(b.stability_index, kL2HaloMaxStability, 1e-5 * kL2HaloMaxStability);
  // Definition of the bifurcation: out-of-plane block of the monodromy has trace 2.
  EXPECT_NEAR(b.monodromy(2, 2) + b.monodromy(5, 5), 2.0, 1e-6);
  EXPECT_EQ(b.x0[2], 0.0);
}

// Pseudo-arclength continuation of the L1 Lyapunov family: every member is periodic (closure
// by an independent propagation), its monodromy is symplectic with the double multiplier 1,
// and the Jacobi constant decreases monotonically as the amplitude grows.
TEST(PeriodicOrbit, LyapunovFamilyContinuation) {
  const auto start = tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::X0, 0.83);
  tp::ContinuationOptions opt;
  opt.members = 12;
  opt.step = 5e-3;
  opt.direction = -1;  // towards the Earth: growing amplitude
  const auto fam = tp::continue_family(kMu, start, true, opt);
  ASSERT_EQ(fam.size(), 13u);
  for (std::size_t k = 0; k < fam.size(); ++k) {
    EXPECT_LT(closure_error(fam[k]), 1e-9) << "member " << k;
    EXPECT_EQ(fam[k].x0[2], 0.0);
    expect_symplectic_monodromy(fam[k], 1e-8);
    if (k > 0) {
      EXPECT_LT(fam[k].x0[0], fam[k - 1].x0[0]) << "member " << k;
      EXPECT_LT(fam[k].jacobi, fam[k - 1].jacobi) << "member " << k;
    }
  }
}

// DROs are linearly stable: stability index 1; the orbit is retrograde about the Moon.
TEST(PeriodicOrbit, DistantRetrogradeOrbitIsStable) {
  const auto o = tp::correct_dro(kMu, tp::FixedQuantity::X0, 1.1);
  EXPECT_NEAR(o.stability_index, 1.0, 1e-6);
  EXPECT_LT(o.x0[4], 0.0);
  EXPECT_LT(closure_error(o), 1e-9);
  expect_symplectic_monodromy(o, 1e-9);
  // Fixing the Jacobi constant of that orbit returns the same orbit.
  const auto same =
      tp::correct_dro(kMu, tp::FixedQuantity::Jacobi, o.jacobi,
                      tp::PeriodicOrbitGuess{o.x0 + 1e-4 * Vec6::Unit(0), o.period * 1.001});
  EXPECT_NEAR(same.x0[0], o.x0[0], 1e-9);
  EXPECT_NEAR(same.period, o.period, 1e-9);
}

// L1 Lyapunov orbit from a perturbed guess (x0 fixed, vy0 off by 1e-3, period by 1 %), and
// with no guess at all (linear solution, continuation, Jacobi constant fixed): period and
// Jacobi constant reproduce the catalog member to 1e-8.
TEST(PeriodicOrbit, CatalogL1Lyapunov) {
  const auto& e = kL1Lyapunov;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x, .z = 0.0, .vy = e.vy * (1.0 + 1e-3)}),
                           e.period * 1.01};
  const auto o = tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::X0, e.x, g);
  EXPECT_NEAR(o.period, e.period, 1e-8);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-8);
  EXPECT_NEAR(o.x0[4], e.vy, 1e-8);
  EXPECT_NEAR(o.stability_index, e.stability, 1e-5 * e.stability);
  EXPECT_LT(closure_error(o), 1e-9);
  const auto b =
      tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::Jacobi, e.jacobi);
  EXPECT_NEAR(b.period, e.period, 1e-8);
  EXPECT_NEAR(b.x0[0], e.x, 1e-8);
}

// DRO from a perturbed guess (x0 fixed, vy0 off by 1e-3, period by 1 %), and with no guess
// (circular retrograde start near the Moon, continuation, Jacobi constant fixed; that walk
// reports the crossing beyond the Moon): period and Jacobi constant to 1e-8.
TEST(PeriodicOrbit, CatalogDistantRetrogradeOrbit) {
  const auto& e = kDro;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x, .z = 0.0, .vy = e.vy * (1.0 + 1e-3)}),
                           e.period * 1.01};
  const auto o = tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::X0, e.x, true);
  EXPECT_NEAR(o.period, e.period, 1e-8);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-8);
  EXPECT_NEAR(o.x0[4], e.vy, 1e-8);
  EXPECT_NEAR(o.stability_index, 1.0, 1e-6);
  const auto b = tp::correct_dro(kMu, tp::FixedQuantity::Jacobi, e.jacobi);
  EXPECT_NEAR(b.period, e.period, 1e-8);
  EXPECT_GT(b.x0[0], 1.0 - kMu);
  EXPECT_NEAR(b.stability_index, 1.0, 1e-6);
}

TEST(PeriodicOrbit, StabilityIndexDefinition) {
  // Diagonal "monodromy" with multipliers 4, 1/4, 1, 1, -1, -1: nu = (4 + 1/4) / 2.
  Mat6 m = Mat6::Zero();
  m.diagonal() << 4.0, 0.25, 1.0, 1.0, -1.0, -1.0;
  EXPECT_DOUBLE_EQ(tp::stability_index(m), 2.125);
}

TEST(PeriodicOrbit, RejectsBadInput) {
  tp::PeriodicOrbitGuess g{plane_state({.x = 0.8, .z = 0.0, .vy = 0.3}), 2.7};
  try {
    tp::correct_symmetric_orbit(0.7, g, tp::FixedQuantity::X0, 0.8, true);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "correct_symmetric_orbit: mu must be in (0, 0.5], got 0.7");
  }
  g.period = -1.0;
  try {
    tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::X0, 0.8, true);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "correct_symmetric_orbit: guess.period must be finite and > 0, got -1");
  }
  EXPECT_THROW(tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::Z0, 0.1),
               tk::InputError);
  try {
    tp::correct_halo(kMu, tp::LibrationPoint::L1, tp::HaloBranch::Northern, tp::FixedQuantity::Z0,
                     -0.05);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "correct_halo: z0 must be > 0 on the northern branch, got -0.05");
  }
  // A hopeless guess fails loudly rather than returning a non-periodic orbit.
  tp::CorrectorOptions few;
  few.max_iterations = 2;
  tp::PeriodicOrbitGuess bad{plane_state({.x = 0.5, .z = 0.0, .vy = 0.0}), 1.0};
  EXPECT_THROW(tp::correct_symmetric_orbit(kMu, bad, tp::FixedQuantity::X0, 0.5, true, few),
               tk::NumericalError);
}

// ---- families through their folds; selection of repeated values ------------------------------

// The member the halo scenario steered by x0 stopped short of ("continuation failed after member
// 169"): with no guess, from the bifurcation, through the C and z0 folds, to the catalog row's
// x0. Its perilune crossing is 37 km from the Moon's centre at |v| = 16; the velocity residual
// there has an integration noise floor above 1e-11 unless it is scaled by the speed.
TEST(PeriodicOrbit, CatalogL2SouthernNearCollisionNrhoFromBifurcationByX0) {
  const auto& e = kL2SouthNrhoDeep;
  const auto o = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern,
                                  tp::FixedQuantity::X0, e.x);
  EXPECT_EQ(o.x0[0], e.x);
  EXPECT_NEAR(o.period, e.period, 1e-9);
  EXPECT_NEAR(o.jacobi, e.jacobi, 1e-9);
  EXPECT_NEAR(o.x0[2], e.z, 1e-9);
  // The catalog's own vy0 is good to ~1e-10 here (its state re-integrated misses the
  // perpendicular perilune crossing by vz = 1e-5).
  EXPECT_NEAR(o.x0[4], e.vy, 1e-9);
  EXPECT_NEAR(o.stability_index, e.stability, 1e-5);
  EXPECT_LT(o.residual, 1e-9);
}

// The 9:2-region NRHO steered by z0 and by C: both values occur twice along the family (see
// kRow901...). occurrence 2 is the catalog's near-rectilinear row; occurrence 1 the unstable
// member whose period the catalog rows bracketing the value give by linear interpolation.
TEST(PeriodicOrbit, CatalogL2SouthernNrhoSelectedByRepeatedZ0AndJacobi) {
  const auto& e = kL2SouthNrho92;
  for (auto fixed : {tp::FixedQuantity::Z0, tp::FixedQuantity::Jacobi}) {
    const double value = fixed == tp::FixedQuantity::Z0 ? e.z : e.jacobi;
    const auto o = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern, fixed,
                                    value, std::nullopt, {}, 2);
    EXPECT_NEAR(o.period, e.period, 1e-9) << tp::to_string(fixed);
    EXPECT_NEAR(o.x0[0], e.x, 1e-9) << tp::to_string(fixed);
    EXPECT_NEAR(o.x0[2], e.z, 1e-9) << tp::to_string(fixed);
    EXPECT_NEAR(o.x0[4], e.vy, 1e-9) << tp::to_string(fixed);
    EXPECT_NEAR(o.jacobi, e.jacobi, 1e-9) << tp::to_string(fixed);
    EXPECT_NEAR(o.stability_index, e.stability, 1e-8 * e.stability) << tp::to_string(fixed);
    EXPECT_LT(closure_error(o), 1e-9);
    const auto first = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern,
                                        fixed, value, std::nullopt, {}, 1);
    const CatalogZT& a = fixed == tp::FixedQuantity::Z0 ? kRow901 : kRow949;
    const CatalogZT& b = fixed == tp::FixedQuantity::Z0 ? kRow902 : kRow950;
    const double qa = fixed == tp::FixedQuantity::Z0 ? a.z : a.jacobi;
    const double qb = fixed == tp::FixedQuantity::Z0 ? b.z : b.jacobi;
    const double w = (value - qa) / (qb - qa);
    ASSERT_GE(w, 0.0);
    ASSERT_LE(w, 1.0);
    EXPECT_NEAR(first.period, a.period + w * (b.period - a.period), 1e-4) << tp::to_string(fixed);
    EXPECT_GT(first.stability_index, 30.0);
  }
}

// Steering by the period (monotone along the L1 Lyapunov, L2 halo and DRO families, so every
// member is reachable without an occurrence): the catalog rows' periods give back their x0, vy0
// and Jacobi constants.
TEST(PeriodicOrbit, CatalogMembersSelectedByPeriod) {
  {
    const auto& e = kL1Lyapunov;
    const auto o =
        tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::Period, e.period);
    EXPECT_EQ(o.period, e.period);
    EXPECT_NEAR(o.x0[0], e.x, 1e-9);
    EXPECT_NEAR(o.x0[4], e.vy, 1e-9);
    EXPECT_NEAR(o.jacobi, e.jacobi, 1e-9);
    EXPECT_NEAR(o.stability_index, e.stability, 1e-6 * e.stability);
  }
  {
    const auto& e = kL2SouthNrho92;
    const auto o = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern,
                                    tp::FixedQuantity::Period, e.period);
    EXPECT_NEAR(o.x0[0], e.x, 1e-9);
    EXPECT_NEAR(o.x0[2], e.z, 1e-9);
    EXPECT_NEAR(o.x0[4], e.vy, 1e-9);
    EXPECT_NEAR(o.jacobi, e.jacobi, 1e-9);
  }
  {
    // The walk reports the DRO's crossing beyond the Moon; the catalog's is on the Earth side.
    const auto& e = kDro;
    const auto o = tp::correct_dro(kMu, tp::FixedQuantity::Period, e.period);
    EXPECT_GT(o.x0[0], 1.0 - kMu);
    EXPECT_NEAR(o.jacobi, e.jacobi, 1e-9);
    EXPECT_NEAR(o.stability_index, 1.0, 1e-6);
    expect_symplectic_monodromy(o, 1e-9);
  }
}

// The L2 southern halo family from its bifurcation to the NRHOs by pseudo-arclength
// continuation: it passes the fold of C (the catalog's family minimum) and the extremum of z0
// without stalling; the period decreases monotonically and continuously (no jump to another
// family); every sampled member is periodic with a symplectic monodromy and a conserved C.
TEST(PeriodicOrbit, L2HaloFamilyPassesItsFoldsToTheNrhos) {
  const auto start = tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern,
                                      tp::FixedQuantity::Z0, -0.02);
  tp::ContinuationOptions opt;
  opt.step = 2e-3;
  opt.max_step = 1e-2;
  opt.members = 125;
  opt.direction = -1;  // towards the Moon
  const auto fam = tp::continue_family(kMu, start, false, opt);
  ASSERT_EQ(fam.size(), 126u);
  double c_min = 10.0, z_max = 0.0;
  std::size_t k_cmin = 0;
  const tk::dynamics::Cr3bp model(kMu);
  for (std::size_t k = 0; k < fam.size(); ++k) {
    const auto& m = fam[k];
    if (m.jacobi < c_min) {
      c_min = m.jacobi;
      k_cmin = k;
    }
    z_max = std::max(z_max, -m.x0[2]);
    if (k > 0) {
      EXPECT_LT(m.period, fam[k - 1].period) << "member " << k;
      EXPECT_LT(fam[k - 1].period - m.period, 0.05) << "member " << k;
    }
    if (k % 25 == 0) {
      EXPECT_LT(closure_error(m), 1e-9) << "member " << k;
      expect_symplectic_monodromy(m, 1e-8);
      const auto res =
          tp::propagate(model, 0.0, m.x0, 0.37 * m.period, tp::tight_integrator_options(), false);
      EXPECT_NEAR(model.jacobi_constant(res.x), m.jacobi, 1e-11) << "member " << k;
    }
  }
  // The fold of C is interior to the walk and matches the catalog's family minimum (both are
  // minima over discrete members).
  EXPECT_GT(k_cmin, 0u);
  EXPECT_LT(k_cmin, fam.size() - 1);
  EXPECT_NEAR(c_min, kL2HaloMinJacobi, 1e-5);
  EXPECT_GT(fam.back().jacobi, fam[k_cmin].jacobi + 0.03);
  EXPECT_GT(z_max, 0.2);
  EXPECT_LT(-fam.back().x0[2], z_max - 0.01);
  EXPECT_LT(fam.back().period, 1.35);  // reaches the near-rectilinear (stable) part
}

// The family equations' analytic Jacobian DG = [Phi columns, f] against central differences of
// G, at the 9:2-region NRHO and at a planar Lyapunov orbit, and the tangent: unit, DG t = 0, and
// G(X + h t) - G(X - h t) = O(h^2) (a central difference along t).
TEST(PeriodicOrbit, FamilyEquationsJacobianAndTangent) {
  struct Case {
    Eigen::VectorXd x;
    bool planar;
  };
  Eigen::VectorXd nrho(4), lyap(3);
  nrho << kL2SouthNrho92.x, kL2SouthNrho92.z, kL2SouthNrho92.vy, 0.5 * kL2SouthNrho92.period;
  lyap << kL1Lyapunov.x, kL1Lyapunov.vy, 0.5 * kL1Lyapunov.period;
  for (const Case& c : {Case{nrho, false}, Case{lyap, true}}) {
    const auto fe = tp::family_equations(kMu, c.x, c.planar);
    auto g = [&](const Eigen::VectorXd& x) { return tp::family_equations(kMu, x, c.planar).g; };
    targetkit::test_support::DerivativeCheckOptions dopt;
    dopt.rel_tol = 1e-6;
    dopt.abs_tol = 1e-7;
    dopt.steps = Eigen::VectorXd::Constant(c.x.size(), 1e-6);
    const auto rep = targetkit::test_support::check_jacobian(g, c.x, fe.dg, dopt);
    EXPECT_TRUE(rep.ok) << rep.text;
    EXPECT_NEAR(fe.tangent.norm(), 1.0, 1e-12);
    EXPECT_LT((fe.dg * fe.tangent).cwiseAbs().maxCoeff(), 1e-10 * fe.dg.cwiseAbs().maxCoeff());
    // Along the tangent: d/ds G(X + s t) at s = 0 is DG t = 0, by central differences
    // (step 1e-5, each entry within 1e-6).
    const auto along = [&](const Eigen::VectorXd& s) {
      return Eigen::VectorXd(g(c.x + s[0] * fe.tangent));
    };
    targetkit::test_support::DerivativeCheckOptions topt;
    topt.step = 1e-5;
    topt.rel_tol = 0.0;
    topt.abs_tol = 1e-6;
    const auto along_rep = targetkit::test_support::check_jacobian(
        along, Eigen::VectorXd::Zero(1), Eigen::MatrixXd::Zero(fe.dg.rows(), 1), topt);
    EXPECT_TRUE(along_rep.ok) << along_rep.text;
  }
}

TEST(PeriodicOrbit, SelectionAndContinuationErrorsSayWhatAndWhere) {
  try {
    tp::correct_halo(kMu, tp::LibrationPoint::L2, tp::HaloBranch::Southern, tp::FixedQuantity::Z0,
                     -0.1, std::nullopt, {}, 0);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "correct_halo: occurrence must be >= 1 (the n-th passage of the value along the "
                 "family), got 0");
  }
  tp::PeriodicOrbitGuess g{plane_state({.x = 0.8, .z = 0.0, .vy = 0.3}), 2.7};
  try {
    tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::Period, -1.0, true);
    FAIL() << "expected InputError";
  } catch (const tk::InputError& e) {
    EXPECT_STREQ(e.what(), "correct_symmetric_orbit: a fixed period must be > 0, got -1");
  }
  // A value the family passes once, asked for the second time, within 20 members.
  const auto start = tp::correct_lyapunov(kMu, tp::LibrationPoint::L1, tp::FixedQuantity::X0, 0.83);
  tp::ContinuationOptions opt;
  opt.step = 5e-3;
  try {
    tp::continue_to(kMu, start, true, tp::MemberTarget{tp::FixedQuantity::X0, 0.82, 2}, opt, 20);
    FAIL() << "expected NumericalError";
  } catch (const tk::NumericalError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("continue_to: x0 = 0.82 passed 1 of 2 times requested within 20 "
                     "continuation steps (last value "),
              std::string::npos)
        << m;
  }
  // Continuation that cannot make a step says after which member, where, and why.
  opt.min_step = 1e-3;
  opt.max_turn_deg = 1e-6;
  try {
    tp::continue_family(kMu, start, true, opt);
    FAIL() << "expected NumericalError";
  } catch (const tk::NumericalError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find("continue_family: continuation failed after member 0 (x0 = 0.83, z0 = 0, "),
              0u)
        << m;
    EXPECT_NE(m.find("arclength step below 0.001; last failure: the family tangent turned by"),
              std::string::npos)
        << m;
  }
  opt.grow = 1.0;
  EXPECT_THROW(tp::continue_family(kMu, start, true, opt), tk::InputError);
}

// One period sampled (what the periodic_orbit kind writes): the catalog halo closes, keeps its
// Jacobi constant, crosses the x-z plane perpendicularly at half period, and the closest
// approach to the Moon is the smallest distance over the samples and that crossing.
TEST(PeriodicOrbit, SamplesOfOnePeriod) {
  const auto& e = kL2SouthHalo;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x, .z = e.z, .vy = e.vy}), e.period};
  const auto o = tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::X0, e.x, false);
  const int n = 300;
  const auto s = tp::sample_periodic_orbit(kMu, o, n);
  ASSERT_EQ(s.t.size(), static_cast<std::size_t>(n + 1));
  ASSERT_EQ(s.x.size(), s.t.size());
  ASSERT_EQ(s.jacobi.size(), s.t.size());
  EXPECT_EQ(s.t.front(), 0.0);
  EXPECT_EQ(s.t.back(), o.period);
  EXPECT_EQ(s.x.front(), o.x0);
  EXPECT_LT(s.closure, 1e-9);
  EXPECT_NEAR(s.closure, (s.x.back() - o.x0).norm(), 0.0);
  for (double c : s.jacobi) EXPECT_NEAR(c, e.jacobi, 1e-9);
  EXPECT_LT(std::abs(s.half_period_state[1]), 1e-9);            // y
  EXPECT_LT(std::abs(s.half_period_state[3]), 1e-9);            // vx
  EXPECT_LT(std::abs(s.half_period_state[5]), 1e-9);            // vz
  EXPECT_GT(std::abs(s.half_period_state[0] - o.x0[0]), 0.05);  // the other crossing
  const Eigen::Vector3d moon(1.0 - kMu, 0.0, 0.0);
  double dmin = (s.half_period_state.head<3>() - moon).norm();
  for (const auto& x : s.x) dmin = std::min(dmin, (x.head<3>() - moon).norm());
  EXPECT_EQ(s.min_secondary_distance, dmin);
  EXPECT_THROW((void)tp::sample_periodic_orbit(kMu, o, 0), tk::InputError);
}

// The monodromy's eigenvalues: det = 1 (their product), the pair at 1, and the largest
// modulus gives the catalog's stability index.
TEST(PeriodicOrbit, MonodromyEigenvalues) {
  const auto& e = kL2SouthHalo;
  tp::PeriodicOrbitGuess g{plane_state({.x = e.x, .z = e.z, .vy = e.vy}), e.period};
  const auto o = tp::correct_symmetric_orbit(kMu, g, tp::FixedQuantity::X0, e.x, false);
  const auto ev = tp::monodromy_eigenvalues(o.monodromy);
  std::complex<double> prod = 1.0;
  double lmax = 0.0;
  int near_one = 0;
  for (const auto& l : ev) {
    prod *= l;
    lmax = std::max(lmax, std::abs(l));
    near_one += std::abs(l - 1.0) < 1e-4 ? 1 : 0;
  }
  EXPECT_NEAR(prod.real(), 1.0, 1e-6);
  EXPECT_NEAR(prod.imag(), 0.0, 1e-6);
  EXPECT_EQ(near_one, 2);
  EXPECT_NEAR(0.5 * (lmax + 1.0 / lmax), e.stability, 1e-4 * e.stability);
  Mat6 d = Mat6::Zero();
  d.diagonal() << 4.0, 0.25, 1.0, 1.0, -1.0, -1.0;
  std::vector<double> got;
  for (const auto& l : tp::monodromy_eigenvalues(d)) got.push_back(l.real());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(got, (std::vector<double>{-1.0, -1.0, 0.25, 1.0, 1.0, 4.0}));
}

// The periodic_orbit kind's one solve: the member from the built-in start, one period sampled
// and the monodromy's eigenvalues. Catalog L1 Lyapunov (kL1Lyapunov) selected by its x0.
TEST(PeriodicOrbit, FamilyMemberReportOfTheCatalogL1Lyapunov) {
  const auto& e = kL1Lyapunov;
  tp::FamilyMemberRequest q;
  q.family = tp::OrbitFamily::Lyapunov;
  q.point = tp::LibrationPoint::L1;
  q.fixed = tp::FixedQuantity::X0;
  q.value = e.x;
  q.samples = 50;
  const auto r = tp::family_member_report(kMu, q);
  ASSERT_TRUE(r.found) << r.message;
  EXPECT_NEAR(r.orbit.period, e.period, 1e-8);
  EXPECT_NEAR(r.orbit.x0[4], e.vy, 1e-8);
  ASSERT_EQ(r.samples.t.size(), 51U);
  EXPECT_DOUBLE_EQ(r.samples.t.back(), r.orbit.period);
  EXPECT_LT(r.samples.closure, 1e-9);
  double lmax = 0.0;
  for (const auto& l : r.eigenvalues) lmax = std::max(lmax, std::abs(l));
  EXPECT_NEAR(0.5 * (lmax + 1.0 / lmax), e.stability, 1e-5 * e.stability);
  EXPECT_EQ(tp::to_string(q.family), "lyapunov");
  // a member the corrector cannot reach is reported, not thrown
  q.corrector.max_iterations = 1;
  q.corrector.tolerance = 1e-14;
  const auto bad = tp::family_member_report(kMu, q);
  EXPECT_FALSE(bad.found);
  EXPECT_FALSE(bad.message.empty());
}
