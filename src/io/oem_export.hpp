#pragma once
// What each problem kind hands the OEM writer: its trajectory table read as time-tagged states
// and split into segments at the maneuvers (the kind says which center, axes and model the
// columns are in). Private to io; the format itself is in targetkit/io/oem.hpp.
#include <string>
#include <vector>

#include "targetkit/core/body.hpp"
#include "targetkit/core/error.hpp"
#include "targetkit/core/frames.hpp"
#include "targetkit/core/result.hpp"
#include "targetkit/core/state_history.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/planet.hpp"

namespace targetkit::io {

/// The table's rows as states [m, m/s]: epoch from the `epoch_tdb_s` column when there is one,
/// else `epoch0` + `t_s`; state from x_m .. vz_mps, else x_km .. vz_kmps.
/// @throws Error when the table lacks those columns.
std::vector<StateSample> table_samples(const TrajectoryTable& table, const Epoch& epoch0);

/// One line summarising a maneuver, for an OEM COMMENT.
std::string maneuver_comment(const ManeuverRecord& m);

/// A history of inertial states about `center` in `ref_frame` ("ICRF", "EME2000"): segments
/// split at repeated epochs and at each maneuver's start and end; the file comments list
/// `notes` and the maneuvers; a segment that begins at a maneuver says so.
/// @throws InputError (from split_increasing) when time decreases.
StateHistory inertial_history(const std::vector<StateSample>& samples,
                              const std::vector<ManeuverRecord>& maneuvers, Body center,
                              const std::string& ref_frame, std::vector<std::string> notes);

/// A CR3BP trajectory whose samples hold dimensional rotating states (m, m/s; epoch = epoch0 +
/// t), written Earth-centred in ICRF axes: at epoch0 (t = 0) the CR3BP inertial axes are the
/// Earth-Moon rotating axes of the analytic ephemeris at epoch0; the conversion
/// (cr3bp_rotating_to_primary_inertial) is stated in a COMMENT.
StateHistory cr3bp_earth_history(const std::vector<StateSample>& rotating_samples,
                                 const std::vector<ManeuverRecord>& maneuvers,
                                 const Cr3bpSystem& system, const std::string& system_name,
                                 const Epoch& epoch0, std::vector<std::string> notes);

/// A landing flight (sim::simulate_landing's samples: t_s from epoch0, planet-fixed states of
/// `planet`), written Moon-centred in ICRF axes. The simulation's inertial frame is its
/// planet-fixed frame at t = 0; that frame is taken as the IAU Moon body-fixed frame (WGCCRE
/// 2009, icrf_to_iau_moon_matrix) at epoch0, so r_icrf = M(epoch0)^T fixed_to_inertial(x, t)
/// (velocity likewise). The COMMENTs state the frame, the IAU angles at epoch0 and the
/// accuracy: how far, at the last sample, the simulation's uniformly turning Moon has carried
/// `site` (planet-fixed [m]) from where the IAU model puts it. One segment (the flight is one
/// powered descent); the maneuvers are listed in the comments.
StateHistory moon_landing_history(const std::vector<sim::LandingSample>& samples,
                                  const std::vector<ManeuverRecord>& maneuvers,
                                  const sim::Planet& planet, const Vec3& site, const Epoch& epoch0,
                                  std::vector<std::string> notes);

/// Sets out.ephemeris to build(); a trajectory that cannot be an OEM (its time decreases, a
/// value is not finite) leaves it empty with the reason, so the run still succeeds.
template <class Build>
void attach_ephemeris(RunOutput& out, Build&& build) {
  try {
    out.ephemeris = build();
  } catch (const InputError& e) {
    out.ephemeris.reset();
    out.no_ephemeris_reason = e.what();
  }
}

}  // namespace targetkit::io
