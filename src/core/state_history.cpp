/// @file Splitting a sampled trajectory into ephemeris segments.
#include "targetkit/core/state_history.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "targetkit/core/error.hpp"

namespace targetkit {

std::vector<std::vector<StateSample>> split_increasing(const std::vector<StateSample>& samples,
                                                       const std::vector<Epoch>& breaks,
                                                       const std::vector<Epoch>& impulses) {
  // Cuts: epoch and whether the state jumps there (an impulse).
  std::vector<std::pair<Epoch, bool>> cuts;
  cuts.reserve(breaks.size() + impulses.size());
  for (const Epoch& b : breaks) cuts.emplace_back(b, false);
  for (const Epoch& b : impulses) cuts.emplace_back(b, true);
  std::sort(cuts.begin(), cuts.end());
  std::vector<std::vector<StateSample>> runs;
  std::vector<StateSample> run;
  bool have_last = false;
  Epoch last;
  auto close = [&] {
    if (!run.empty()) runs.push_back(run);
    run.clear();
  };
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const StateSample& s = samples[i];
    const double t = s.epoch.tdb_seconds();
    if (!std::isfinite(t) || !s.state.allFinite()) {
      throw InputError(fmt::format(
          "state history: sample {} is not finite (epoch TDB {} s); no ephemeris written", i, t));
    }
    if (!have_last) {
      run.push_back(s);
      have_last = true;
      last = s.epoch;
      continue;
    }
    if (s.epoch < last) {
      throw InputError(fmt::format(
          "state history: the epoch decreases at sample {} ({:.6f} s TDB after {:.6f} s); an "
          "ephemeris segment needs increasing time, so a trajectory that runs backwards or "
          "restarts is not written as one",
          i, t, last.tdb_seconds()));
    }
    if (s.epoch == last) {  // a maneuver or an arc boundary: the new state starts a new run
      if (run.size() > 1) runs.push_back(run);
      run.assign(1, s);
      continue;
    }
    // The first cut after the previous sample, if it is at or before this one.
    const auto cut = std::upper_bound(cuts.begin(), cuts.end(), std::make_pair(last, true));
    if (cut != cuts.end() && cut->first <= s.epoch) {
      if (cut->first == s.epoch) {
        run.push_back(s);
        close();
        if (!cut->second) run.push_back(s);  // continuous: the sample also starts the next run
      } else {
        close();
        run.push_back(s);
      }
    } else {
      run.push_back(s);
    }
    last = s.epoch;
  }
  close();
  return runs;
}

}  // namespace targetkit
