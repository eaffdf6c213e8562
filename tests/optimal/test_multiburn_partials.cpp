// Analytic partial derivatives of the OPBURN programs against central finite differences:
// the inverse-square state-costate model Jacobian, and df/dalpha of the 2n+7 boundary
// conditions (eqs 2, 30, 31, 37/44, 39) for the omega and the inverse-square programs.
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/optimal/multiburn_internal.hpp"
#include "derivative_check.hpp"
#include "opburn_cases.hpp"
#include "targetkit/optimal/primer_thrust_model.hpp"

namespace to = targetkit::optimal;
namespace td = targetkit::optimal::detail;

namespace {
// Central-difference steps rel_step * max(1, |x_j|) for the shared checker.
Eigen::VectorXd relative_steps(const Eigen::VectorXd& x, double rel_step) {
  return (rel_step * x.cwiseAbs().cwiseMax(1.0)).eval();
}
}  // namespace

TEST(PrimerThrustModel, JacobianMatchesCentralDifferences) {
  const to::PrimerThrustModel model(1.0, 0.05, 0.4);
  to::PrimerThrustModel::State z;
  z << 1.02, 0.1, -0.05, -0.08, 0.98, 0.1, 0.3, 0.9, 0.1, -0.4, 0.2, 0.1, 0.93;
  to::PrimerThrustModel::State dz;
  to::PrimerThrustModel::Jacobian J;
  model.derivative_and_jacobian(0.0, z, dz, J);
  targetkit::test_support::DerivativeCheckOptions opt;
  opt.rel_tol = 0.0;
  opt.abs_tol = 1e-8;
  opt.steps = relative_steps(Eigen::VectorXd(z), 1e-6);
  const auto rep = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) -> Eigen::VectorXd {
        return model.derivative(0.0, to::PrimerThrustModel::State(y));
      },
      Eigen::VectorXd(z), Eigen::MatrixXd(J), opt);
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_LT((dz - model.derivative(0.0, z)).norm(), 1e-15);
}

class BoundaryConditionPartials : public ::testing::TestWithParam<td::ArcModel> {};

TEST_P(BoundaryConditionPartials, MatchCentralDifferences) {
  // At the shuttle costate estimate and at a perturbed three-burn GEO point (omega segments 2
  // exercise the chained omega(R) dependence and the gravity-discontinuity term of eq 44).
  for (int which = 0; which < 2; ++which) {
    const auto problem = which == 0 ? opburn_cases::shuttle_aoa(1) : opburn_cases::geo_transfer(3);
    const td::Setup s = td::make_setup(problem);
    to::MultiburnOptions o;
    const auto est = td::estimate_costate(s, o);
    Eigen::VectorXd alpha = est.alpha;
    if (which == 1) alpha.head<6>() << 0.68, 0.22, 0.05, 0.2, 0.64, -0.17;
    td::ModelOptions m;
    m.model = GetParam();
    m.omega_segments = which == 1 ? 2 : 1;
    m.integration_tolerance = 1e-13;
    const auto ev = td::evaluate(s, m, alpha, true);
    targetkit::test_support::DerivativeCheckOptions opt;
    opt.rel_tol = 2e-6;
    opt.abs_tol = 2e-6;
    opt.steps = relative_steps(alpha, 1e-6);
    const auto rep = targetkit::test_support::check_jacobian(
        [&](const Eigen::VectorXd& a) -> Eigen::VectorXd { return td::evaluate(s, m, a, false).f; },
        alpha, ev.F, opt);
    EXPECT_TRUE(rep.ok) << "case " << which << ": " << rep.text;
  }
}

INSTANTIATE_TEST_SUITE_P(Programs, BoundaryConditionPartials,
                         ::testing::Values(td::ArcModel::Omega, td::ArcModel::InverseSquare));

// Segmented omega arcs (beyond the paper, its recommendation 1) against the inverse-square arc
// on the longest burn of Table V: the first burn of the two-burn GEO transfer at T/W 0.3 (633 s,
// the radius grows by ~70 km), from the converged inverse-square state and costate. With the
// correction kicks of omega_segment the end-state error falls by ~4 per doubling of the
// segments (second order; omega re-initialized without them falls by ~2 at best).
TEST(OmegaSegments, ConvergeToTheInverseSquareArcAtSecondOrder) {
  const auto problem = opburn_cases::geo_transfer_estimate(2);
  const auto r = to::solve_multiburn(problem);
  ASSERT_EQ(r.solve.status, targetkit::SolveStatus::Converged);
  const td::Setup s = td::make_setup(problem);
  Eigen::VectorXd alpha(s.unknowns());
  alpha.head<6>() = r.stages.back().costate_canonical;
  for (int k = 1; k <= 2 * s.n + 1; ++k) alpha[5 + k] = r.switch_times_s[k] / s.tu;
  td::ModelOptions is;
  is.model = td::ArcModel::InverseSquare;
  is.integration_tolerance = 1e-13;
  const auto ev = td::evaluate(s, is, alpha, false);
  const double tau = alpha[7] - alpha[6];
  const to::ArcState ref = td::burn_arc(s, is, ev.z[1], tau, false).z;
  double err[4];
  for (int i = 0; i < 4; ++i) {
    td::ModelOptions om;
    om.omega_segments = 4 << i;  // 4, 8, 16, 32
    const to::ArcState z = td::burn_arc(s, om, ev.z[1], tau, false).z;
    err[i] = (z.head<12>() - ref.head<12>()).norm();
  }
  for (int i = 1; i < 4; ++i) {
    const double ratio = err[i - 1] / err[i];
    EXPECT_GT(ratio, 3.5) << "segments " << (4 << i) << ": error " << err[i];
    EXPECT_LT(ratio, 4.5) << "segments " << (4 << i);
  }
}
