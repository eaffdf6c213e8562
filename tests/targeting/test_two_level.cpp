// Two-level targeter on two-body arcs: minimum-norm algebra, Level I against Lambert, Level II
// partials (V, every constraint's U rows, DF = U V) against central differences, and full solves
// whose answers are checked by an independent re-propagation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "derivative_check.hpp"
#include "design_vector.hpp"
#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/propagation/kepler.hpp"
#include "targetkit/propagation/lambert.hpp"
#include "targetkit/targeting/constraints.hpp"
#include "targetkit/targeting/kepler_arc_propagator.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;
using targetkit::test_support::check_jacobian;
using targetkit::test_support::DerivativeCheckOptions;

constexpr double kGm = constants::kGmEarth;

// The shared checker in scaled variables y = x / scale (positions in km keep the automatic
// steps well above the Level I convergence noise).
targetkit::test_support::DerivativeCheckReport check_scaled(
    const std::function<VecX(const VecX&)>& f, const VecX& x, const MatX& analytic,
    const VecX& scale, const DerivativeCheckOptions& opt) {
  const VecX y = x.cwiseQuotient(scale);
  return check_jacobian([&](const VecX& z) { return f(VecX(z.cwiseProduct(scale))); }, y,
                        analytic * scale.asDiagonal(), opt);
}

Vec6 state(const Vec3& r, const Vec3& v) {
  Vec6 x;
  x << r, v;
  return x;
}

// A 7000 km x 0.1 ecc, 30 deg inclined orbit, sampled at `n` points over `span` seconds.
std::vector<PatchPoint> orbit_points(int n, double span) {
  const double rp = 7000e3, e = 0.1, i = 30.0 * constants::kDegToRad;
  const double vp = std::sqrt(kGm * (1 + e) / rp);
  const Vec6 x0 = state(Vec3(rp, 0, 0), Vec3(0, vp * std::cos(i), vp * std::sin(i)));
  std::vector<PatchPoint> pts(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const double t = span * k / (n - 1);
    const Vec6 x = propagation::kepler_propagate(kGm, x0, t);
    auto& p = pts[static_cast<std::size_t>(k)];
    p.name = "P" + std::to_string(k);
    p.t = 1000.0 + t;
    p.r = x.head<3>();
    p.v_plus = p.v_minus = x.tail<3>();
    p.mass = 1000.0;
  }
  return pts;
}

TEST(MinimumNorm, SatisfiesLinearSystemAndIsWeightedMinimal) {
  // York & Howell eq. 37: dX = -W^-1 DF^T (DF W^-1 DF^T)^-1 F; checked against the explicit
  // formula, the linear system, and W-orthogonality to the null space of DF (minimality).
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  MatX df(4, 9);
  for (int i = 0; i < df.size(); ++i) df.data()[i] = g(rng);
  VecX f(4), w(9);
  for (int i = 0; i < 4; ++i) f[i] = g(rng);
  for (int i = 0; i < 9; ++i) w[i] = 0.1 + std::abs(g(rng));
  const VecX dx = weighted_minimum_norm_step(df, f, w);
  EXPECT_LT((df * dx + f).norm(), 1e-12);
  const MatX winv = w.cwiseInverse().asDiagonal();
  const VecX explicit_dx = -winv * df.transpose() * (df * winv * df.transpose()).inverse() * f;
  EXPECT_LT((dx - explicit_dx).norm(), 1e-12 * explicit_dx.norm());
  Eigen::FullPivLU<MatX> lu(df);
  const MatX null = lu.kernel();
  ASSERT_EQ(null.cols(), 5);
  EXPECT_LT((null.transpose() * w.asDiagonal() * dx).norm(), 1e-12 * dx.norm() * w.maxCoeff());
}

TEST(MinimumNorm, RejectsBadWeights) {
  MatX df = MatX::Identity(2, 3);
  VecX f = VecX::Ones(2);
  VecX w = VecX::Ones(3);
  w[1] = 0.0;
  try {
    (void)weighted_minimum_norm_step(df, f, w);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "weighted_minimum_norm_step: weight 1 must be > 0 and finite, got 0");
  }
}

TEST(LevelOne, ReachesTargetAndAgreesWithLambert) {
  // Independent path: the Lambert solution (Izzo) between the same positions and times.
  KeplerArcPropagator prop(kGm);
  const Vec3 r1(7000e3, 1000e3, -500e3), r2(-2000e3, 8000e3, 2500e3);
  const double tof = 2400.0;
  const auto lam = propagation::solve_lambert(r1, r2, tof, kGm, true, 0);
  ASSERT_FALSE(lam.empty());
  PatchPoint from;
  from.t = 0.0;
  from.r = r1;
  Vec3 v = lam[0].v1 + Vec3(120.0, -80.0, 60.0);  // a 160 m/s wrong start
  Level1Options opt;
  opt.position_tolerance = 1e-3;
  const auto rep = correct_arc(prop, from, v, tof, r2, opt);
  ASSERT_TRUE(rep.converged) << rep.message;
  EXPECT_LT(rep.final_error, 1e-3);
  EXPECT_LT((v - lam[0].v1).norm(), 1e-6);
  EXPECT_LE(rep.iterations, 8);
}

TEST(LevelOne, LineSearchReducesErrorMonotonically) {
  // With line search every accepted step lowers the error. The iterates are read by running
  // Level I for 1, 2, ... iterations (each run repeats the shorter one). From this far guess
  // (7000 m/s on a 3000 s arc) the full Newton step raises the error (12 200 km -> 29 100 km)
  // and then oscillates, so the same sequence without line search is not monotonic: the test
  // fails if the line search is switched off or does nothing.
  KeplerArcPropagator prop(kGm);
  const Vec3 r1(7000e3, 0, 0), r2(0, 7100e3, 300e3);
  PatchPoint from;
  from.r = r1;
  auto errors = [&](bool line_search) {
    std::vector<double> e;
    for (int k = 1; k <= 30; ++k) {
      Vec3 v(0, 7000.0, 0);
      Level1Options opt;
      opt.position_tolerance = 1e-2;
      opt.line_search = line_search;
      opt.max_iterations = k;
      const auto rep = correct_arc(prop, from, v, 3000.0, r2, opt);
      if (k == 1) e.push_back(rep.initial_error);
      e.push_back(rep.final_error);
      if (rep.converged) break;
    }
    return e;
  };
  const auto with = errors(true);
  ASSERT_LE(with.back(), 1e-2);  // converged
  for (std::size_t i = 1; i < with.size(); ++i) EXPECT_LT(with[i], with[i - 1]) << "iterate " << i;
  const auto without = errors(false);
  bool rose = false;
  for (std::size_t i = 1; i < without.size(); ++i) rose = rose || without[i] > without[i - 1];
  EXPECT_TRUE(rose) << "the full Newton step never raised the error: the case does not test the "
                       "line search";
}

// Level I solved to 1e-7 m gives the map X = (r_p, t_p, r_f, t_f) -> (v_p^+, v_f^-).
VecX arc_velocities(const KeplerArcPropagator& prop, const VecX& x, const Vec3& v_guess) {
  PatchPoint from;
  from.r = x.segment<3>(0);
  from.t = x[3];
  Vec3 v = v_guess;
  Level1Options opt;
  opt.position_tolerance = 1e-8;
  opt.max_iterations = 50;
  const auto rep = correct_arc(prop, from, v, x[7], x.segment<3>(4), opt);
  if (!rep.converged) throw NumericalError("Level I failed in the finite-difference map");
  VecX out(6);
  out << v, rep.end.x.tail<3>();
  return out;
}

TEST(LevelTwo, CoastArcPartialsMatchFiniteDifferences) {
  // Marchand et al. (2007) partials of v_p^+ and v_f^- with respect to r_p, t_p, r_f, t_f.
  KeplerArcPropagator prop(kGm);
  auto pts = orbit_points(2, 2000.0);
  const auto& p = pts[0];
  const auto& q = pts[1];
  const ArcEnd end = prop.propagate(p.t, state(p.r, p.v_plus), q.t, true);
  const auto part =
      coast_arc_partials(end.stm, p.v_plus, prop.derivative(0, state(p.r, p.v_plus)).tail<3>(),
                         end.x.tail<3>(), prop.derivative(0, end.x).tail<3>());
  MatX analytic(6, 8);
  analytic << part.v_plus_start, part.v_minus_end;
  VecX x(8);
  x << p.r, p.t, q.r, q.t;
  DerivativeCheckOptions opt;
  opt.rel_tol = 1e-5;
  opt.abs_tol = 1e-9;
  VecX scale(8);
  scale << 1e3, 1e3, 1e3, 1.0, 1e3, 1e3, 1e3, 1.0;
  const auto rep = check_scaled([&](const VecX& y) { return arc_velocities(prop, y, p.v_plus); }, x,
                                analytic, scale, opt);
  EXPECT_TRUE(rep.ok) << rep.text;
}

// Writes an intermediate vector into patch points and slacks (inverse of the layout).
void write_intermediate(const VecX& xi, const Level2Layout& lay, std::vector<PatchPoint>& pts,
                        VecX& slacks) {
  for (int i = 0; i < lay.point_count(); ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    p.v_minus = xi.segment<3>(lay.v_minus(i));
    p.r = xi.segment<3>(lay.r(i));
    p.v_plus = xi.segment<3>(lay.v_plus(i));
    p.t = xi[lay.t(i)];
  }
  for (int j = 0; j < lay.slack_count(); ++j) slacks[j] = xi[lay.slack(j)];
}
VecX read_intermediate(const Level2Layout& lay, const std::vector<PatchPoint>& pts,
                       const VecX& slacks) {
  VecX xi = VecX::Zero(lay.intermediate_size());
  for (int i = 0; i < lay.point_count(); ++i) {
    const auto& p = pts[static_cast<std::size_t>(i)];
    xi.segment<3>(lay.v_minus(i)) = p.v_minus;
    xi.segment<3>(lay.r(i)) = p.r;
    xi.segment<3>(lay.v_plus(i)) = p.v_plus;
    xi[lay.t(i)] = p.t;
  }
  for (int j = 0; j < lay.slack_count(); ++j) xi[lay.slack(j)] = slacks[j];
  return xi;
}

// A moving body for the epoch partials of the apse and altitude constraints.
BodyTrack moving_body() {
  BodyTrack b;
  b.state = [](double t) {
    const double w = 2.6e-6;
    Vec6 s;
    s << 3.8e8 * std::cos(w * t), 3.8e8 * std::sin(w * t), 1e7, -3.8e8 * w * std::sin(w * t),
        3.8e8 * w * std::cos(w * t), 0.0;
    return s;
  };
  b.acceleration = [](double t) {
    const double w = 2.6e-6;
    return Vec3(-3.8e8 * w * w * std::cos(w * t), -3.8e8 * w * w * std::sin(w * t), 0.0);
  };
  return b;
}

void expect_u_rows_match(const Constraint& c, std::vector<PatchPoint> pts, VecX slacks,
                         double rel_tol) {
  const Level2Layout lay(pts, static_cast<int>(slacks.size()));
  const int m = c.rows();
  auto eval = [&](const VecX& xi) {
    std::vector<PatchPoint> q = pts;
    VecX s = slacks;
    write_intermediate(xi, lay, q, s);
    VecX f = VecX::Zero(m);
    MatX u = MatX::Zero(m, lay.intermediate_size());
    c.evaluate({q, lay, s, 0}, f, u);
    return f;
  };
  VecX f = VecX::Zero(m);
  MatX u = MatX::Zero(m, lay.intermediate_size());
  c.evaluate({pts, lay, slacks, 0}, f, u);
  DerivativeCheckOptions opt;
  opt.rel_tol = rel_tol;
  opt.abs_tol = 1e-9 * std::max(1.0, u.cwiseAbs().maxCoeff());
  const auto rep = check_jacobian(eval, read_intermediate(lay, pts, slacks), u, opt);
  EXPECT_TRUE(rep.ok) << c.name() << ": " << rep.text;
}

TEST(Constraints, URowsMatchFiniteDifferences) {
  auto pts = orbit_points(4, 3000.0);
  pts[1].maneuver = true;
  pts[1].v_plus += Vec3(30.0, -20.0, 10.0);
  pts[2].maneuver = true;
  pts[2].v_plus += Vec3(-5.0, 8.0, 12.0);
  pts[2].v_minus += Vec3(1.0, 0.0, -2.0);
  VecX one(1);
  one[0] = 3.0;
  VecX two(2);
  two << 20.0, 15.0;
  expect_u_rows_match(VelocityContinuity(2, 1e-3), pts, VecX(), 1e-7);
  expect_u_rows_match(FixedVelocity(0, Vec3(1, 2, 3), true, 1e-3), pts, VecX(), 1e-7);
  expect_u_rows_match(FixedVelocity(3, Vec3(1, 2, 3), false, 1e-3), pts, VecX(), 1e-7);
  expect_u_rows_match(EpochBounds(2, pts[2].t - 100.0, pts[2].t + 300.0, 1e-3), pts, two, 1e-7);
  expect_u_rows_match(DeltaVSumLimit(100.0, 1e-3), pts, one, 1e-7);
  expect_u_rows_match(ApseConstraint(2, moving_body(), "moon", 1.0), pts, VecX(), 1e-6);
  expect_u_rows_match(ApseConstraint(3, {}, "earth", 1.0), pts, VecX(), 1e-6);
  expect_u_rows_match(MinimumAltitude(1, moving_body(), "moon", 1737.4e3, 100e3, 1e6, 1e-6), pts,
                      one * 1e6, 1e-6);
}

// Problem for the Level II checks and the solves: 6 points over ~1 orbit, a maneuver at P2.
struct Problem {
  std::shared_ptr<KeplerArcPropagator> prop = std::make_shared<KeplerArcPropagator>(kGm);
  std::vector<PatchPoint> pts = orbit_points(6, 5400.0);
};

TEST(LevelTwo, JacobianUVMatchesFiniteDifferencesThroughLevelOne) {
  // DF = U V against central differences of F(X_II), each F evaluated after Level I converges.
  Problem pb;
  auto& pts = pb.pts;
  pts[2].maneuver = true;
  pts[2].v_plus += Vec3(25.0, 10.0, -15.0);
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  TargeterOptions opt;
  opt.level1.position_tolerance = 1e-8;
  opt.level1.max_iterations = 60;
  TwoLevelTargeter tlt(pb.prop, opt);
  tlt.add_constraint(std::make_shared<FixedVelocity>(0, pts[0].v_plus + Vec3(1, 1, 1), true, 1e-3));
  tlt.add_constraint(std::make_shared<DeltaVSumLimit>(200.0, 1e-3));
  tlt.add_constraint(std::make_shared<ApseConstraint>(5, BodyTrack{}, "earth", 1.0));
  tlt.add_constraint(
      std::make_shared<MinimumAltitude>(4, BodyTrack{}, "earth", 6378137.0, 200e3, 1e6, 1e-6));
  tlt.add_constraint(std::make_shared<EpochBounds>(5, std::nullopt, pts[5].t + 50.0, 1e-3));
  // Perturb the interior positions so that Level I has work to do.
  for (int i = 1; i < 6; ++i) pts[static_cast<std::size_t>(i)].r += Vec3(3e3 * i, -2e3, 1e3);
  auto base = pts;
  const auto l1 = tlt.level1(base);
  ASSERT_TRUE(l1.converged) << l1.message;
  const VecX slacks = tlt.initial_slacks(base);
  const Level2System sys = tlt.level2_system(base, l1.ends, slacks);
  const auto& lay = sys.layout;
  const VecX x = level2_fd::design_vector(lay, base, slacks, 1.0);
  const auto fun = level2_fd::errors_through_level1(tlt, base, slacks, lay, 1.0);
  DerivativeCheckOptions co;
  co.rel_tol = 2e-5;
  co.abs_tol = 1e-9;
  VecX scale = VecX::Ones(x.size());
  for (int i = 0; i < lay.point_count(); ++i) {
    for (int c = 0; c < 3; ++c) {
      if (lay.design_r(i, c) >= 0) scale[lay.design_r(i, c)] = 1e3;
    }
  }
  const auto rep = check_scaled(fun, x, sys.df, scale, co);
  EXPECT_TRUE(rep.ok) << rep.text;
  EXPECT_EQ(sys.f.size(), 3 * 3 + 3 + 1 + 1 + 1 + 1);  // continuity at P1,P3,P4 + constraints
}

// Independent check of a solution: fly it from P0 with the closed-form Kepler map, applying the
// ΔV at maneuver points, and return the largest miss of the patch-point positions.
double replay_miss(const std::vector<PatchPoint>& pts) {
  Vec6 x = state(pts[0].r, pts[0].v_plus);
  double miss = 0.0;
  for (std::size_t k = 1; k < pts.size(); ++k) {
    x = propagation::kepler_propagate(kGm, x, pts[k].t - pts[k - 1].t);
    miss = std::max(miss, (x.head<3>() - pts[k].r).norm());
    x.head<3>() = pts[k].r;
    if (pts[k].maneuver) x.tail<3>() += pts[k].v_plus - pts[k].v_minus;
  }
  return miss;
}

TEST(TwoLevelTargeter, RestoresContinuityFromPerturbedPatchPoints) {
  Problem pb;
  auto& pts = pb.pts;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t i = 1; i < pts.size(); ++i) {
    pts[i].r += 50e3 * Vec3(u(rng), u(rng), u(rng));
    pts[i].t += 30.0 * u(rng);
  }
  TargeterOptions opt;
  opt.velocity_tolerance = 1e-4;
  opt.level1.position_tolerance = 1e-3;
  TwoLevelTargeter tlt(pb.prop, opt);
  const auto res = tlt.solve(pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  EXPECT_LE(res.result.iterations, 8);
  // Continuous two-body motion: the replay hits every patch point and energy is one value.
  EXPECT_LT(replay_miss(res.points), 0.05);
  const auto energy = [](const Vec3& r, const Vec3& v) {
    return 0.5 * v.squaredNorm() - kGm / r.norm();
  };
  const double e0 = energy(res.points[0].r, res.points[0].v_plus);
  for (std::size_t i = 1; i + 1 < res.points.size(); ++i) {
    EXPECT_NEAR(energy(res.points[i].r, res.points[i].v_plus), e0, 1e-6 * std::abs(e0));
  }
  // History is monotone in the scaled error at the end and starts at iteration 0.
  ASSERT_GE(res.result.history.size(), 2u);
  EXPECT_EQ(res.result.history.front().iteration, 0);
  EXPECT_LE(res.result.history.back().constraint_norm, 1.0);
}

TEST(TwoLevelTargeter, MeetsFixedInitialStateApseAndDeltaVLimit) {
  // Start on the reference orbit with its state fixed, allow one maneuver at P2 and ask the
  // final point (400 s before the natural apoapsis) to be an apse above 1200 km, with a ΔV cap;
  // the answer is re-flown independently.
  Problem pb;
  pb.pts = orbit_points(6, 3000.0);
  auto& pts = pb.pts;
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  pts[2].maneuver = true;
  for (std::size_t i = 3; i < pts.size(); ++i) pts[i].r *= 1.01;
  TargeterOptions opt;
  opt.velocity_tolerance = 1e-4;
  opt.level1.position_tolerance = 1e-3;
  TwoLevelTargeter tlt(pb.prop, opt);
  const Vec3 v0 = pts[0].v_plus;
  tlt.add_constraint(std::make_shared<FixedVelocity>(0, v0, true, 1e-5));
  tlt.add_constraint(std::make_shared<ApseConstraint>(5, BodyTrack{}, "earth", 1e3));
  tlt.add_constraint(std::make_shared<DeltaVSumLimit>(400.0, 1e-3));
  tlt.add_constraint(
      std::make_shared<MinimumAltitude>(5, BodyTrack{}, "earth", 6378137.0, 1200e3, 1e6, 1e-6));
  const auto res = tlt.solve(pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  const auto& fin = res.points;
  EXPECT_LT((fin[0].v_plus - v0).norm(), 2e-5);
  EXPECT_EQ(fin[0].r, pts[0].r);
  EXPECT_EQ(fin[0].t, pts[0].t);
  EXPECT_LT(replay_miss(fin), 0.05);
  EXPECT_LE(delta_v(fin[2]).norm(), 400.0 + 1e-3);
  EXPECT_GT(delta_v(fin[2]).norm(), 1.0);
  EXPECT_NEAR(fin[5].r.dot(fin[5].v_minus) / (fin[5].r.norm() * fin[5].v_minus.norm()), 0.0, 1e-9);
  EXPECT_GE(fin[5].r.norm(), 6378137.0 + 1200e3 - 1.0);
}

// A target whose name looks like the targeter's own continuity rows: its role, not its name,
// decides that its rows are history values and its records are reported.
class LookalikeTarget final : public Constraint {
 public:
  explicit LookalikeTarget(std::shared_ptr<Constraint> inner) : inner_(std::move(inner)) {}
  [[nodiscard]] std::string name() const override { return "velocity_continuity_lookalike"; }
  [[nodiscard]] int rows() const override { return inner_->rows(); }
  void validate(const std::vector<PatchPoint>& p) const override { inner_->validate(p); }
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override {
    inner_->evaluate(c, f, u);
  }
  [[nodiscard]] VecX tolerances() const override { return inner_->tolerances(); }
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override {
    auto r = inner_->records(c);
    for (auto& x : r) x.name = "velocity_continuity_lookalike";
    return r;
  }

 private:
  std::shared_ptr<Constraint> inner_;
};

TEST(TwoLevelTargeter, RowRolesNotNamesDecideHistoryAndRecords) {
  Problem pb;
  auto& pts = pb.pts;
  pts[0].free_position = {false, false, false};
  pts[0].free_epoch = false;
  for (std::size_t i = 1; i < pts.size(); ++i) pts[i].r += Vec3(20e3, -10e3, 5e3);
  TargeterOptions opt;
  opt.velocity_tolerance = 1e-4;
  opt.level1.position_tolerance = 1e-3;
  TwoLevelTargeter tlt(pb.prop, opt);
  tlt.add_constraint(std::make_shared<LookalikeTarget>(
      std::make_shared<FixedVelocity>(0, pts[0].v_plus, true, 1e-5)));
  const auto res = tlt.solve(pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  const auto& last = res.result.history.back();
  int target_rows = 0;
  for (const auto& [name, value] : last.values) {
    if (name.rfind("velocity_continuity_lookalike", 0) == 0) ++target_rows;
  }
  EXPECT_EQ(target_rows, 3);  // each of the target's rows is a history value
  const auto rec = std::find_if(
      res.result.constraints.begin(), res.result.constraints.end(),
      [](const ConstraintRecord& r) { return r.name == "velocity_continuity_lookalike"; });
  EXPECT_NE(rec, res.result.constraints.end());
  // the targeter's own continuity rows are summed, not listed
  for (const auto& [name, value] : last.values) {
    EXPECT_NE(name.rfind("velocity_continuity_", 0) == 0 &&
                  name.rfind("velocity_continuity_lookalike", 0) != 0,
              true)
        << name;
  }
}

TEST(TwoLevelTargeter, ReportsNotConvergedWithHistory) {
  // An unreachable request (ΔV cap far below what the fixed-state apse target needs, with no
  // free epoch) must end as not converged, with its history, and not throw.
  Problem pb;
  auto& pts = pb.pts;
  for (auto& p : pts) {
    p.free_epoch = false;
  }
  pts[0].free_position = {false, false, false};
  pts[3].maneuver = true;
  for (std::size_t i = 4; i < pts.size(); ++i) pts[i].r *= 1.3;
  TargeterOptions opt;
  opt.max_iterations = 12;
  TwoLevelTargeter tlt(pb.prop, opt);
  tlt.add_constraint(std::make_shared<FixedVelocity>(0, pts[0].v_plus, true, 1e-5));
  tlt.add_constraint(std::make_shared<FixedVelocity>(4, pts[4].v_plus * 0.5, true, 1e-5));
  tlt.add_constraint(std::make_shared<DeltaVSumLimit>(1.0, 1e-3));
  const auto res = tlt.solve(pts);
  EXPECT_EQ(res.result.status, SolveStatus::NotConverged);
  EXPECT_FALSE(res.result.history.empty());
  EXPECT_FALSE(res.result.message.empty());
}

TEST(LevelTwo, LocalLyapunovWeightsFollowYorkHowellEq41) {
  // W of eq. 40: each point's position/time weights times Lambda_i / Lambda_min with
  // Lambda_i = ln ||Phi(t_i+1, t_i) Phi(t_i, t_i-1)|| / |t_i+1 - t_i-1| (eq. 41, one arc at the
  // ends). Expected values from STMs recomputed here with the closed-form Kepler map.
  Problem pb;
  auto pts = pb.pts;
  TargeterOptions opt;
  opt.weighting = Level2Weighting::LocalLyapunov;
  opt.position_scale = 2.0;
  opt.time_scale = 3.0;
  TwoLevelTargeter tlt(pb.prop, opt);
  const auto l1 = tlt.level1(pts);
  ASSERT_TRUE(l1.converged);
  const Level2Layout lay(pts, 0);
  const VecX w = tlt.level2_weights(pts, l1.ends, lay);
  const int n = static_cast<int>(pts.size());
  std::vector<Mat6> phi;
  for (int k = 0; k + 1 < n; ++k) {
    phi.push_back(
        propagation::kepler_propagate_with_stm(
            kGm, state(pts[static_cast<std::size_t>(k)].r, pts[static_cast<std::size_t>(k)].v_plus),
            pts[static_cast<std::size_t>(k) + 1].t - pts[static_cast<std::size_t>(k)].t)
            .stm);
  }
  std::vector<double> lam(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    Mat6 m = Mat6::Identity();
    double t0 = pts[static_cast<std::size_t>(i)].t, t1 = t0;
    if (i > 0) {
      m = phi[static_cast<std::size_t>(i - 1)];
      t0 = pts[static_cast<std::size_t>(i - 1)].t;
    }
    if (i + 1 < n) {
      m = phi[static_cast<std::size_t>(i)] * m;
      t1 = pts[static_cast<std::size_t>(i) + 1].t;
    }
    const double norm =
        std::sqrt((m.transpose() * m).selfadjointView<Eigen::Lower>().eigenvalues().maxCoeff());
    lam[static_cast<std::size_t>(i)] = std::log(norm) / (t1 - t0);
  }
  const double lmin = *std::min_element(lam.begin(), lam.end());
  for (int i = 0; i < n; ++i) {
    const double ratio = lam[static_cast<std::size_t>(i)] / lmin;
    EXPECT_NEAR(w[lay.design_r(i, 0)], ratio / 4.0, 1e-9 * ratio) << "point " << i;
    EXPECT_NEAR(w[lay.design_t(i)], ratio / 9.0, 1e-9 * ratio) << "point " << i;
  }
}

TEST(TwoLevelTargeter, RejectsInvalidProblems) {
  Problem pb;
  TwoLevelTargeter tlt(pb.prop);
  auto pts = pb.pts;
  pts[3].t = pts[2].t;
  try {
    (void)tlt.solve(pts);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("patch-point epochs must increase; point 3"),
              std::string::npos)
        << e.what();
  }
  pts = pb.pts;
  pts[0].maneuver = true;
  EXPECT_THROW((void)tlt.solve(pts), InputError);
  EXPECT_THROW((void)tlt.solve(std::vector<PatchPoint>(1)), InputError);
  EXPECT_THROW(TwoLevelTargeter(nullptr), InputError);
}

}  // namespace
