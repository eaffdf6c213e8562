// Problem kinds' trajectories as OEM state histories.
#include "oem_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/constants.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/moon_orientation.hpp"
#include "targetkit/ephemeris/analytic_ephemeris.hpp"

namespace targetkit::io {

namespace {

int column(const TrajectoryTable& t, const std::string& name) {
  const auto it = std::find(t.columns.begin(), t.columns.end(), name);
  return it == t.columns.end() ? -1 : static_cast<int>(it - t.columns.begin());
}

std::string upper(std::string_view s) {
  std::string o(s);
  for (auto& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

}  // namespace

std::vector<StateSample> table_samples(const TrajectoryTable& table, const Epoch& epoch0) {
  const int te = column(table, "epoch_tdb_s"), tr = column(table, "t_s");
  if (te < 0 && tr < 0) throw Error("OEM export: the trajectory has no t_s or epoch_tdb_s column");
  static constexpr const char* kSi[6] = {"x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps"};
  static constexpr const char* kKm[6] = {"x_km", "y_km", "z_km", "vx_kmps", "vy_kmps", "vz_kmps"};
  int idx[6];
  double scale = 1.0;
  for (int c = 0; c < 6; ++c) idx[c] = column(table, kSi[c]);
  if (*std::min_element(idx, idx + 6) < 0) {
    scale = 1000.0;
    for (int c = 0; c < 6; ++c) idx[c] = column(table, kKm[c]);
  }
  if (*std::min_element(idx, idx + 6) < 0)
    throw Error("OEM export: the trajectory has no x_m .. vz_mps (or x_km .. vz_kmps) columns");
  std::vector<StateSample> out;
  out.reserve(table.rows.size());
  for (const auto& row : table.rows) {
    StateSample s;
    s.epoch = te >= 0 ? Epoch::from_tdb_seconds(row[static_cast<std::size_t>(te)])
                      : epoch0 + row[static_cast<std::size_t>(tr)];
    for (int c = 0; c < 6; ++c) s.state[c] = row[static_cast<std::size_t>(idx[c])] * scale;
    out.push_back(s);
  }
  return out;
}

std::string maneuver_comment(const ManeuverRecord& m) {
  std::string s = fmt::format(
      "MANEUVER {}: start {} duration {:.3f} s dv {:.6f} m/s dv_{} [{:.6f}, {:.6f}, {:.6f}] m/s "
      "propellant {:.3f} kg",
      m.name, format_epoch(m.start_epoch, TimeScale::TDB, 3), m.duration_s, m.dv_mps, m.dv_frame,
      m.dv_vector.x(), m.dv_vector.y(), m.dv_vector.z(), m.propellant_kg);
  if (!m.engine.empty()) s += " engine " + m.engine;
  return s;
}

StateHistory inertial_history(const std::vector<StateSample>& samples,
                              const std::vector<ManeuverRecord>& maneuvers, Body center,
                              const std::string& ref_frame, std::vector<std::string> notes) {
  std::vector<Epoch> breaks, impulses;
  for (const auto& m : maneuvers) {
    if (m.duration_s > 0.0) {
      breaks.push_back(m.start_epoch);
      breaks.push_back(m.start_epoch + m.duration_s);
    } else {
      impulses.push_back(m.start_epoch);
    }
  }
  StateHistory h;
  h.comments = std::move(notes);
  h.comments.emplace_back(
      "Positions in km, velocities in km/s; a new segment starts at each maneuver (impulsive, "
      "or a burn's ignition and cutoff).");
  for (const auto& m : maneuvers) h.comments.push_back(maneuver_comment(m));
  for (auto& run : split_increasing(samples, breaks, impulses)) {
    StateSegment seg;
    seg.center_name = upper(to_string(center));
    seg.ref_frame = ref_frame;
    seg.time_scale = TimeScale::TDB;
    const Epoch t0 = run.front().epoch;
    for (const auto& m : maneuvers) {
      if (m.duration_s > 0.0 && std::abs(m.start_epoch - t0) < 1e-3)
        seg.comments.push_back(fmt::format("Segment starts at maneuver {} ignition", m.name));
      else if (m.duration_s > 0.0 && std::abs(m.start_epoch + m.duration_s - t0) < 1e-3)
        seg.comments.push_back(fmt::format("Segment starts at maneuver {} cutoff", m.name));
      else if (m.duration_s == 0.0 && !h.segments.empty() &&
               m.start_epoch >= h.segments.back().samples.back().epoch - 1e-3 &&
               m.start_epoch <= t0 + 1e-3)
        seg.comments.push_back(fmt::format(
            "Segment follows impulsive maneuver {} at {} (the previous segment ends before it)",
            m.name, format_epoch(m.start_epoch, TimeScale::TDB, 3)));
    }
    seg.samples = std::move(run);
    h.segments.push_back(std::move(seg));
  }
  return h;
}

StateHistory cr3bp_earth_history(const std::vector<StateSample>& rotating_samples,
                                 const std::vector<ManeuverRecord>& maneuvers,
                                 const Cr3bpSystem& sys, const std::string& system_name,
                                 const Epoch& epoch0, std::vector<std::string> notes) {
  const AnalyticEphemeris eph;
  const Mat3 axes = cr3bp_rotating_axes(Vec6::Zero(), eph.state(Body::Moon, Body::Earth, epoch0));
  std::vector<StateSample> inertial;
  inertial.reserve(rotating_samples.size());
  for (const auto& s : rotating_samples) {
    const double t_nd = (s.epoch - epoch0) / sys.time_s;
    inertial.push_back({s.epoch, cr3bp_rotating_to_primary_inertial(
                                     cr3bp_to_nondimensional(s.state, sys), t_nd, sys, 1, axes)});
  }
  notes.push_back(fmt::format(
      "CR3BP {} (mu = {:.15g}, l* = {:.10g} km, t* = {:.10g} s): rotating states rho "
      "(nondimensional) at t are written Earth-centred as r = A R3(-t/t*) (rho - rho_Earth) l*, "
      "v = A R3(-t/t*) (rho' + z x (rho - rho_Earth)) l*/t*, rho_Earth = (-mu, 0, 0).",
      system_name, sys.mu, sys.length_m / 1000.0, sys.time_s));
  notes.push_back(fmt::format(
      "Epoch convention: t = 0 at {}, where the CR3BP inertial axes coincide with the rotating "
      "axes; A = Earth-Moon rotating axes (x Earth to Moon, z along the Moon's orbital angular "
      "momentum) of the analytic ephemeris (ERFA Moon98) at that epoch, in ICRF components.",
      format_epoch(epoch0, TimeScale::TDB, 3)));
  notes.emplace_back(
      "The model's Moon moves on a circle of radius l*; the real Moon departs from it, so these "
      "states follow the CR3BP, not the ephemeris model.");
  return inertial_history(inertial, maneuvers, Body::Earth, "ICRF", std::move(notes));
}

StateHistory moon_landing_history(const std::vector<sim::LandingSample>& samples,
                                  const std::vector<ManeuverRecord>& maneuvers,
                                  const sim::Planet& planet, const Vec3& site, const Epoch& epoch0,
                                  std::vector<std::string> notes) {
  if (samples.empty()) throw InputError("the landing flight recorded no samples");
  const Mat3 to_icrf = icrf_to_iau_moon_matrix(epoch0).transpose();
  std::vector<StateSample> inertial;
  inertial.reserve(samples.size());
  for (const auto& s : samples) {
    const Vec6 xi = sim::fixed_to_inertial(s.fixed_state, planet, s.t_s);
    Vec6 x;
    x << to_icrf * xi.head<3>(), to_icrf * xi.tail<3>();
    inertial.push_back({epoch0 + s.t_s, x});
  }
  constexpr double kDeg = constants::kRadToDeg;
  const MoonRotationalElements e0 = iau_moon_rotational_elements(epoch0);
  const double t_end = samples.back().t_s;
  // The site at the end: carried by the simulation's rotation, and by the IAU model's.
  const Vec3 by_sim = to_icrf * sim::inertial_to_fixed_matrix(planet, t_end).transpose() * site;
  const Vec3 by_iau = icrf_to_iau_moon_matrix(epoch0 + t_end).transpose() * site;
  const MoonRotationalElements e1 = iau_moon_rotational_elements(epoch0 + t_end);
  notes.push_back(fmt::format(
      "Frame: the simulation's inertial axes are its Moon's planet-fixed axes at t = 0, taken as "
      "the IAU Moon body-fixed frame (IAU WGCCRE 2009, Archinal et al. 2011, Celest Mech Dyn "
      "Astr 109:101) at {}: the landing sites' latitudes and longitudes are IAU Moon body-fixed "
      "coordinates at that epoch. r_ICRF = M^T r, v_ICRF = M^T v (r, v inertial, Moon-centred), "
      "M = R3(W) R1(90 deg - delta0) R3(90 deg + alpha0) with alpha0 = {:.9f} deg, delta0 = "
      "{:.9f} deg, W = {:.9f} deg.",
      format_epoch(epoch0, TimeScale::TDB, 3), e0.pole_right_ascension_rad * kDeg,
      e0.pole_declination_rad * kDeg, e0.prime_meridian_rad * kDeg));
  notes.push_back(fmt::format(
      "Accuracy: the simulation's Moon is a sphere of radius {:.3f} km turning uniformly at {:.9e} "
      "rad/s about a fixed pole ({:.9f} deg in {:.3f} s); the IAU Moon turns by W(t) - W(0) = "
      "{:.9f} deg over the same time. At the last state the site, fixed in the IAU frame, lies "
      "{:.3f} m from where these states' frame carries it (the error of this ICRF trajectory "
      "relative to the IAU Moon's surface); the ICRF orientation itself is the IAU model's.",
      planet.radius / 1000.0, planet.rotation_rate, planet.rotation_rate * t_end * kDeg, t_end,
      std::remainder(e1.prime_meridian_rad - e0.prime_meridian_rad, constants::kTwoPi) * kDeg,
      (by_sim - by_iau).norm()));
  // The flight is one powered descent from the first state to the last: one segment (a split at
  // its cutoff would leave a one-state segment), the maneuver in the comments.
  notes.emplace_back("The whole flight is the powered descent: one segment.");
  for (const auto& m : maneuvers) notes.push_back(maneuver_comment(m));
  return inertial_history(inertial, {}, Body::Moon, "ICRF", std::move(notes));
}

}  // namespace targetkit::io
