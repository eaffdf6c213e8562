// Multiple shooting with the two-level targeter in the CR3BP: perturbed patch points on an
// Earth-Moon L1 Lyapunov orbit converge back to the orbit found by single shooting
// (propagation/cr3bp_families.hpp, the symmetric x-axis crossing corrector).
#include <gtest/gtest.h>

#include <random>

#include "derivative_check.hpp"
#include "targetkit/dynamics/cr3bp.hpp"
#include "targetkit/propagation/cr3bp_families.hpp"
#include "targetkit/propagation/periodic_orbit.hpp"
#include "targetkit/propagation/propagator.hpp"
#include "targetkit/targeting/model_arc_propagator.hpp"
#include "targetkit/targeting/targeter.hpp"

namespace {

using namespace targetkit;
using namespace targetkit::targeting;

// Closure of the orbit in the plane: x, y of r_last - r_first and vx, vy of v_last^- - v_first^+.
// Written as a test-local constraint: its rows of U are all it needs.
class PlanarPeriodicity final : public Constraint {
 public:
  PlanarPeriodicity(int first, int last) : first_(first), last_(last) {}
  [[nodiscard]] std::string name() const override { return "periodicity"; }
  [[nodiscard]] int rows() const override { return 4; }
  void validate(const std::vector<PatchPoint>&) const override {}
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override {
    const auto& a = c.points[static_cast<std::size_t>(first_)];
    const auto& b = c.points[static_cast<std::size_t>(last_)];
    f << b.r.head<2>() - a.r.head<2>(), b.v_minus.head<2>() - a.v_plus.head<2>();
    for (int i = 0; i < 2; ++i) {
      u(i, c.layout.r(last_) + i) = 1.0;
      u(i, c.layout.r(first_) + i) = -1.0;
      u(2 + i, c.layout.v_minus(last_) + i) = 1.0;
      u(2 + i, c.layout.v_plus(first_) + i) = -1.0;
    }
  }
  [[nodiscard]] VecX tolerances() const override { return VecX::Constant(4, 1e-11); }
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext&) const override {
    return {};
  }

 private:
  int first_, last_;
};

TEST(Cr3bpLyapunov, MultipleShootingFromPerturbedPointsRecoversSingleShootingOrbit) {
  const double mu = dynamics::earth_moon().mu;
  const auto orbit = propagation::correct_lyapunov(mu, propagation::LibrationPoint::L1,
                                                   propagation::FixedQuantity::Jacobi, 3.15);
  const dynamics::Cr3bp model(mu);
  const auto io = propagation::tight_integrator_options();
  auto prop = std::make_shared<ModelArcPropagator<dynamics::Cr3bp>>(model, io, "CR3BP earth-moon");
  const int n = 9;  // 8 arcs over one period
  std::vector<PatchPoint> ref(n), pts;
  for (int i = 0; i < n; ++i) {
    const double t = orbit.period * i / (n - 1);
    const Vec6 x = i == 0 ? orbit.x0 : propagation::propagate(model, 0.0, orbit.x0, t, io, false).x;
    ref[static_cast<std::size_t>(i)].t = t;
    ref[static_cast<std::size_t>(i)].r = x.head<3>();
    ref[static_cast<std::size_t>(i)].v_plus = ref[static_cast<std::size_t>(i)].v_minus =
        x.tail<3>();
  }
  pts = ref;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < n; ++i) {
    auto& p = pts[static_cast<std::size_t>(i)];
    p.free_position[2] = false;  // planar
    if (i == 0) {
      // Phase and family member: the x-axis crossing at the single-shooting x0, epoch 0.
      p.free_position = {false, false, false};
      p.free_epoch = false;
      p.v_plus += Vec3(0.0, 0.01 * u(rng), 0.0);
      continue;
    }
    p.r += Vec3(2e-3 * u(rng), 2e-3 * u(rng), 0.0);  // ~780 km
    p.t += 0.01 * u(rng);                            // ~1 h
    p.v_plus += Vec3(0.01 * u(rng), 0.01 * u(rng), 0.0);
  }
  TargeterOptions opt;
  opt.velocity_tolerance = 1e-11;
  opt.level1.position_tolerance = 1e-12;
  opt.position_scale = 1.0;
  opt.time_scale = 1.0;
  TwoLevelTargeter tlt(prop, opt);
  tlt.add_constraint(std::make_shared<PlanarPeriodicity>(0, n - 1));
  const auto res = tlt.solve(pts);
  ASSERT_EQ(res.result.status, SolveStatus::Converged) << res.result.message;
  EXPECT_NEAR(res.points.back().t - res.points.front().t, orbit.period, 1e-8);
  for (int i = 0; i < n; ++i) {
    const auto& p = res.points[static_cast<std::size_t>(i)];
    const Vec6 x = propagation::propagate(model, 0.0, orbit.x0, p.t, io, false).x;
    EXPECT_LT((p.r - x.head<3>()).norm(), 1e-8) << "point " << i;
    const Vec3& v = i + 1 < n ? p.v_plus : p.v_minus;  // the last point has no outgoing arc
    EXPECT_LT((v - x.tail<3>()).norm(), 1e-8) << "point " << i;
  }
  EXPECT_NEAR(
      model.jacobi_constant(Vec6((Vec6() << res.points[3].r, res.points[3].v_plus).finished())),
      orbit.jacobi, 1e-9);
}

}  // namespace
