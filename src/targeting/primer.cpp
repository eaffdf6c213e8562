#include "targetkit/targeting/primer.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>

#include "targetkit/core/error.hpp"

namespace targetkit::targeting {

namespace {

// Φ⁻¹ of a symplectic STM [A B; C D]: [Dᵀ -Bᵀ; -Cᵀ Aᵀ].
Mat6 symplectic_inverse(const Mat6& phi) {
  Mat6 inv;
  inv.topLeftCorner<3, 3>() = phi.bottomRightCorner<3, 3>().transpose();
  inv.topRightCorner<3, 3>() = -phi.topRightCorner<3, 3>().transpose();
  inv.bottomLeftCorner<3, 3>() = -phi.bottomLeftCorner<3, 3>().transpose();
  inv.bottomRightCorner<3, 3>() = phi.topLeftCorner<3, 3>().transpose();
  return inv;
}

struct ArcStms {
  std::vector<double> t;  // sample times, t.front() = t_k, t.back() = t_{k+1}
  std::vector<Mat6> phi;  // Φ(t, t_k)
};

}  // namespace

PrimerHistory impulsive_primer(const ArcPropagator& prop, const std::vector<PatchPoint>& points,
                               int samples_per_arc) {
  if (samples_per_arc < 2) {
    throw InputError(
        fmt::format("primer vector: samples_per_arc must be >= 2, got {}", samples_per_arc));
  }
  const int n = static_cast<int>(points.size());
  std::vector<int> imp;
  for (int i = 0; i < n; ++i) {
    const auto& p = points[static_cast<std::size_t>(i)];
    if (p.burn) throw InputError("primer vector: the trajectory has a finite burn at " + p.name);
    if (p.maneuver && delta_v(p).norm() > 0.0) imp.push_back(i);
  }
  if (imp.size() < 2) {
    throw InputError(fmt::format("primer vector: needs at least two impulses, got {}", imp.size()));
  }
  // STMs along every arc, chained over the samples from the arc's own patch point.
  std::vector<ArcStms> arcs(static_cast<std::size_t>(n) - 1);
  for (int k = 0; k + 1 < n; ++k) {
    const auto& p = points[static_cast<std::size_t>(k)];
    const double t1 = points[static_cast<std::size_t>(k) + 1].t;
    auto& a = arcs[static_cast<std::size_t>(k)];
    Vec6 x = make_state(p.r, p.v_plus);
    Mat6 phi = Mat6::Identity();
    a.t.push_back(p.t);
    a.phi.push_back(phi);
    for (int s = 1; s < samples_per_arc; ++s) {
      const double ta = p.t + (t1 - p.t) * (s - 1) / (samples_per_arc - 1);
      const double tb =
          s + 1 == samples_per_arc ? t1 : p.t + (t1 - p.t) * s / (samples_per_arc - 1);
      const ArcEnd e = prop.propagate(ta, x, tb, true);
      x = e.x;
      phi = e.stm * phi;
      a.t.push_back(tb);
      a.phi.push_back(phi);
    }
  }
  auto arc_stm = [&](int k) -> const Mat6& { return arcs[static_cast<std::size_t>(k)].phi.back(); };
  auto unit = [&](int i) {
    return Vec3(delta_v(points[static_cast<std::size_t>(i)]).normalized());
  };

  PrimerHistory out;
  // Records the primer from costate `lam` at the start of arc `from` through arc `to - 1`;
  // returns the costate at the end. Endpoints of every arc are recorded once.
  auto sweep = [&](Vec6 lam, int from, int to, bool extrapolated, int segment) {
    for (int k = from; k < to; ++k) {
      const auto& a = arcs[static_cast<std::size_t>(k)];
      for (std::size_t s = 0; s < a.t.size(); ++s) {
        if (s == 0 && k != from) continue;
        const Vec6 l = a.phi[s] * lam;
        PrimerSample ps{a.t[s], k, l.head<3>(), l.head<3>().norm(), extrapolated};
        out.samples.push_back(ps);
        const bool inside = !(k == from && s == 0) && !(k + 1 == to && s + 1 == a.t.size());
        if (segment >= 0 && inside) {
          auto& seg = out.segments[static_cast<std::size_t>(segment)];
          if (ps.norm > seg.max_norm) {
            seg.max_norm = ps.norm;
            seg.t_max = ps.t;
            seg.p_max = ps.p;
          }
        }
      }
      lam = arc_stm(k) * lam;
    }
    return lam;
  };

  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  for (const int i : imp) {
    const auto& p = points[static_cast<std::size_t>(i)];
    out.impulses.push_back({p.name, i, p.t, delta_v(p).norm(), kNaN, kNaN, 0.0, kNaN});
  }
  // Costate at the start of each segment.
  std::vector<Vec6> start(imp.size() - 1);
  for (std::size_t s = 0; s + 1 < imp.size(); ++s) {
    const int a = imp[s], b = imp[s + 1];
    Mat6 phi = Mat6::Identity();
    for (int k = a; k < b; ++k) phi = arc_stm(k) * phi;
    const Mat3 A = phi.topLeftCorner<3, 3>(), B = phi.topRightCorner<3, 3>();
    const Eigen::FullPivLU<Mat3> lu(B);
    if (!lu.isInvertible()) {
      throw NumericalError(fmt::format("primer vector: Φ_rv from {} to {} is singular",
                                       points[static_cast<std::size_t>(a)].name,
                                       points[static_cast<std::size_t>(b)].name));
    }
    const Vec3 pa = unit(a);
    const Vec3 pdot = lu.solve(unit(b) - A * pa);
    start[s] << pa, pdot;
    out.segments.push_back({a, b, points[static_cast<std::size_t>(a)].name,
                            points[static_cast<std::size_t>(b)].name, 0.0, 0.0, Vec3::Zero()});
  }
  // Before the first impulse: the first segment's costate carried back.
  {
    Mat6 phi = Mat6::Identity();
    for (int k = 0; k < imp.front(); ++k) phi = arc_stm(k) * phi;
    if (imp.front() > 0) sweep(symplectic_inverse(phi) * start.front(), 0, imp.front(), true, -1);
  }
  for (std::size_t s = 0; s < start.size(); ++s) {
    auto& before = out.impulses[s];
    auto& after = out.impulses[s + 1];
    before.slope_after = start[s].head<3>().dot(start[s].tail<3>());
    const Vec6 end = sweep(start[s], imp[s], imp[s + 1], false, static_cast<int>(s));
    after.slope_before = end.head<3>().dot(end.tail<3>());
    if (s + 1 < start.size()) {
      const Vec3 jump = start[s + 1].tail<3>() - end.tail<3>();
      after.rate_jump = jump.norm();
      after.cost_rate = -after.delta_v * unit(imp[s + 1]).dot(jump);
    } else if (imp.back() + 1 < n) {
      // After the last impulse: the last segment's costate carried on (ṗ continuous).
      sweep(end, imp.back(), n - 1, true, -1);
    }
  }
  for (std::size_t s = 0; s < out.segments.size(); ++s) {
    if (out.segments[s].max_norm > out.max_norm_between) {
      out.max_norm_between = out.segments[s].max_norm;
      out.max_segment = static_cast<int>(s);
    }
  }
  for (const auto& ps : out.samples) {
    if (ps.extrapolated) out.max_norm_extrapolated = std::max(out.max_norm_extrapolated, ps.norm);
  }
  return out;
}

}  // namespace targetkit::targeting
