#pragma once
/// @file Entry-interface constraint at a patch point (Scarritt, Marchand & Weeks sec. IV):
/// geodetic altitude on WGS-84, Earth-fixed east longitude, geocentric azimuth and geocentric
/// flight-path angle, with the definitions of core/elements.hpp (EntryState): the angles of the
/// chosen velocity (inertial or Earth-relative) relative to the plane perpendicular to the
/// geocentric radius, azimuth clockwise from geocentric north. The state used is the incoming
/// state [r_k; v_k^-] at the point, shifted to the Earth's centre.
#include "targetkit/core/elements.hpp"
#include "targetkit/targeting/constraints.hpp"

namespace targetkit::targeting {

struct EntryTargets {
  double altitude_m = 121920.0;
  double longitude_rad = 0.0;          ///< east, any value (the error is wrapped to (-pi, pi])
  double azimuth_rad = 0.0;            ///< any value (wrapped)
  double flight_path_angle_rad = 0.0;  ///< in [-pi/2, pi/2]
  EntryVelocity velocity = EntryVelocity::Inertial;
  double altitude_tolerance_m = 1.0;
  double angle_tolerance_rad = 1e-7;
};

/// F = [h - h*, wrap(lon - lon*), wrap(az - az*), fpa - fpa*] (m, rad, rad, rad);
/// U rows from icrf_to_entry_jacobian (columns r, v, and epoch at fixed ICRF state), plus the
/// motion of the propagator origin relative to the Earth (chain rule through `origin`).
class EntryInterfaceConstraint final : public Constraint {
 public:
  /// @param point index of the entry patch point (normally the last)
  /// @param origin state of the propagator's origin relative to the Earth's centre (ICRF axes,
  ///        SI) as a function of TDB seconds; empty for an Earth-centred propagator.
  /// @throws InputError for a non-positive tolerance or a flight-path angle outside [-90, 90] deg.
  EntryInterfaceConstraint(int point, EntryTargets targets, BodyTrack origin = {});
  [[nodiscard]] std::string name() const override { return "entry_interface"; }
  [[nodiscard]] int rows() const override { return 4; }
  void validate(const std::vector<PatchPoint>& points) const override;
  void evaluate(const ConstraintContext& c, Eigen::Ref<VecX> f, Eigen::Ref<MatX> u) const override;
  [[nodiscard]] VecX tolerances() const override;
  [[nodiscard]] std::vector<ConstraintRecord> records(const ConstraintContext& c) const override;
  [[nodiscard]] std::vector<std::string> row_names() const override;
  /// Earth-centred ICRF state used for the entry form at point `k` of `points`.
  [[nodiscard]] Vec6 earth_state(const PatchPoint& p) const;
  /// Achieved entry form at the point.
  [[nodiscard]] EntryState achieved(const PatchPoint& p) const;
  [[nodiscard]] const EntryTargets& targets() const { return targets_; }

 private:
  int point_;
  EntryTargets targets_;
  BodyTrack origin_;
};

}  // namespace targetkit::targeting
