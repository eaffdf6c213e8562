// The Ipopt reference transcription: its analytic derivatives against central differences,
// and the analytic constant-acceleration solution (Rea & Bishop section X) against it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "derivative_check.hpp"
#include "descent_cases.hpp"
#include "ipopt_options_file.hpp"
#include "targetkit/descent/constant_accel.hpp"
#include "targetkit/descent/reference/ipopt_descent.hpp"

using namespace targetkit;
using namespace targetkit::descent;
using namespace targetkit::descent::reference;

namespace {

using descent_cases::kDeg;
using descent_cases::table1;

}  // namespace

TEST(DescentReference, JacobianAndHessianMatchCentralDifferences) {
  const DescentProblem p = table1(-21120.0);
  IpoptDescentOptions o;
  o.segments = 3;
  const int n = transcription_variable_count(o);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> x(n);
  for (double& v : x) v = 10.0 * u(rng);
  x[n - 1] = 80.0;
  const auto J = transcription_jacobian(p, o, x);
  const int m = static_cast<int>(J.size());
  std::vector<double> lambda(m);
  for (double& v : lambda) v = u(rng);
  const double objf = 0.7;
  const auto H = transcription_hessian(p, o, x, objf, lambda);
  std::vector<double> grad;
  (void)transcription_objective(p, o, x, &grad);
  // The shared checker on the constraints (J), the objective (its gradient) and the gradient of
  // the Lagrangian objf f + lambda^T g (H), steps 1e-5 max(1, |x_j|).
  const auto vec = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())).eval();
  };
  const auto stl = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  const auto rows = [](const std::vector<std::vector<double>>& a) {
    Eigen::MatrixXd mat(static_cast<Eigen::Index>(a.size()),
                        a.empty() ? 0 : static_cast<Eigen::Index>(a.front().size()));
    for (std::size_t i = 0; i < a.size(); ++i)
      for (std::size_t k = 0; k < a[i].size(); ++k)
        mat(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = a[i][k];
    return mat;
  };
  targetkit::test_support::DerivativeCheckOptions opt;
  opt.rel_tol = 1e-6;
  opt.abs_tol = 1e-6;
  opt.steps = (1e-5 * vec(x).cwiseAbs().cwiseMax(1.0)).eval();
  const auto rj = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) { return vec(transcription_constraints(p, o, stl(y))); },
      vec(x), rows(J), opt);
  EXPECT_TRUE(rj.ok) << "constraint Jacobian: " << rj.text;
  const auto rg = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) {
        return Eigen::VectorXd::Constant(1, transcription_objective(p, o, stl(y), nullptr));
      },
      vec(x), vec(grad).transpose(), opt);
  EXPECT_TRUE(rg.ok) << "objective gradient: " << rg.text;
  const Eigen::VectorXd lam = vec(lambda);
  const auto rh = targetkit::test_support::check_jacobian(
      [&](const Eigen::VectorXd& y) {
        std::vector<double> g;
        (void)transcription_objective(p, o, stl(y), &g);
        return (objf * vec(g) + rows(transcription_jacobian(p, o, stl(y))).transpose() * lam)
            .eval();
      },
      vec(x), rows(H), opt);
  EXPECT_TRUE(rh.ok) << "Hessian of the Lagrangian: " << rh.text;
}

namespace {

void expect_analytic_matches_ipopt(const DescentProblem& p, const char* what) {
  const DescentSolution s = solve_constant_acceleration(p);
  ASSERT_TRUE(s.ok()) << what << ": " << to_string(s.reason);
  IpoptDescentOptions o;
  o.segments = 60;
  const IpoptDescentResult r = solve_ipopt(p, o);
  ASSERT_TRUE(r.converged) << what << ": Ipopt status " << r.ipopt_status;
  // issue 6 acceptance: tau within 0.05 s, performance index within 0.1 %
  EXPECT_NEAR(s.time_of_flight, r.tau, 0.05) << what;
  EXPECT_NEAR(s.performance_index, r.performance_index, 1e-3 * r.performance_index) << what;
}

}  // namespace

TEST(DescentReference, Table1PrintedStateAnalyticMatchesIpopt) {
  expect_analytic_matches_ipopt(table1(-21120.0), "Table 1, east -21120 m");
}

// An ipopt.opt in the working directory is not read (it would stop this solve after one
// iteration).
TEST(DescentReference, IgnoresAnIpoptOptionsFileInTheWorkingDirectory) {
  const targetkit::test_support::IpoptOptionsFileDirectory cwd("targetkit-ipopt-opt-descent",
                                                               "max_iter 1\n");
  expect_analytic_matches_ipopt(table1(-21120.0), "Table 1 beside an ipopt.opt");
}

TEST(DescentReference, Table1EastVariantAnalyticMatchesIpopt) {
  expect_analytic_matches_ipopt(table1(-11120.0), "Table 1, east -11120 m (ERRATA variant)");
}

TEST(DescentReference, SeededRandomStatesAnalyticMatchesIpopt) {
  // Table 5-like dispersions widened (seeded): range north/east, altitude, speed, angles.
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> un(-1.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    const double north = 3100.0 + 3000.0 * un(rng), east = -16000.0 + 6000.0 * un(rng);
    const double alt = 6000.0 + 1000.0 * un(rng), speed = 350.0 + 30.0 * un(rng);
    const double fpa = (-18.65 + 3.0 * un(rng)) * kDeg, az = (104.0 + 10.0 * un(rng)) * kDeg;
    const Vec6 x = topocentric_state(north, east, alt, speed, fpa, az);
    DescentProblem p = table1(-21120.0);
    p.position = x.head<3>();
    p.velocity = x.tail<3>();
    expect_analytic_matches_ipopt(p, ("random state " + std::to_string(i)).c_str());
  }
}

TEST(DescentReference, PerComponentSwitchesAnalyticMatchesIpopt) {
  // Rea & Bishop eq 6 with per-component switches, constant a_T: the primer Newton path (free
  // position component -> C_R,i = 0, free velocity component -> C_V,i = 0) against the Ipopt
  // transcription with the same free final components.
  {
    DescentProblem p = table1(-11120.0);
    p.sigma.velocity = {false, false, true};  // horizontal final velocity free
    const DescentSolution s = solve_constant_acceleration(p);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s.c_v.x(), 0.0, 1e-9 * s.c_v.norm());
    EXPECT_NEAR(s.c_v.y(), 0.0, 1e-9 * s.c_v.norm());
    EXPECT_TRUE(s.certified_minimum);
    expect_analytic_matches_ipopt(p, "east -11120 m, horizontal final velocity free");
  }
  {
    DescentProblem p = table1(-21120.0);
    p.sigma.position = {true, true, false};  // final altitude free
    const DescentSolution s = solve_constant_acceleration(p);
    ASSERT_TRUE(s.ok());
    EXPECT_NEAR(s.c_r.z(), 0.0, 1e-9 * s.c_r.norm());
    EXPECT_TRUE(s.certified_minimum);
    expect_analytic_matches_ipopt(p, "east -21120 m, final altitude free");
  }
  {
    DescentProblem p = table1(-11120.0);
    p.sigma.position = {true, false, true};  // north free
    EXPECT_TRUE(solve_constant_acceleration(p).certified_minimum);
    expect_analytic_matches_ipopt(p, "east -11120 m, final north position free");
  }
}
