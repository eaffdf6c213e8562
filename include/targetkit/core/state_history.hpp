#pragma once
/// @file A spacecraft state history as an orbit ephemeris: segments of time-tagged Cartesian
/// states, each segment with its object, center, axes and time scale. It is what
/// trajectory.oem holds (CCSDS OEM, written and read by io/oem.hpp) and what a reader hands to
/// other code, e.g. as patch points.
#include <optional>
#include <string>
#include <vector>

#include "targetkit/core/epoch.hpp"
#include "targetkit/core/types.hpp"

namespace targetkit {

/// One state [m, m/s] at one epoch.
struct StateSample {
  Epoch epoch;
  Vec6 state = Vec6::Zero();
};

/// Samples of one object with one center, frame and time scale, epochs strictly increasing.
struct StateSegment {
  std::string object_name = "TARGETKIT VEHICLE";
  std::string object_id = "TARGETKIT";
  std::string center_name = "EARTH";      ///< OEM CENTER_NAME, e.g. "EARTH", "MOON"
  std::string ref_frame = "ICRF";         ///< OEM REF_FRAME, e.g. "ICRF", "EME2000"
  TimeScale time_scale = TimeScale::TDB;  ///< how epochs are written (stored as TDB)
  std::optional<Epoch> useable_start, useable_stop;
  std::vector<std::string> comments;  ///< one line each, without the COMMENT keyword
  std::vector<StateSample> samples;
};

/// A whole state history: file-level comments and the segments in order.
struct StateHistory {
  std::string originator = "TARGETKIT";
  std::vector<std::string> comments;
  std::vector<StateSegment> segments;
};

/// Splits a sampled trajectory into runs of strictly increasing epoch. A new run starts where
/// the epoch repeats (the before / after samples of an impulsive maneuver, the boundary between
/// two arcs), at each epoch in `breaks` (a burn's ignition or cutoff, where the state is
/// continuous: a sample exactly at the break ends one run and also starts the next) and at each
/// epoch in `impulses` (an impulsive maneuver: a sample exactly there ends the run and, holding
/// the state before the impulse, does not start the next); a break or impulse between two
/// samples ends the run at the earlier one. A run that would hold one sample because the next
/// sample repeats its epoch is dropped (three samples at one epoch keep the first and the last).
/// @throws InputError naming the sample index and both epochs when the epoch decreases (a
/// trajectory running backwards or restarting cannot be one ephemeris), or when one is not
/// finite.
std::vector<std::vector<StateSample>> split_increasing(const std::vector<StateSample>& samples,
                                                       const std::vector<Epoch>& breaks,
                                                       const std::vector<Epoch>& impulses = {});

}  // namespace targetkit
