#pragma once
/// @file Dispersed closed-loop landings (Rea & Bishop section XII, Table 5): uniform
/// dispersions of the six Table 1 quantities, one reproducible random stream per run index,
/// runs spread over the ranks of a ProcessGroup (MPI) and, in each, over a std::thread pool. Run
/// i draws the same state whatever the rank and thread counts, so results do not depend on them,
/// and the same seed gives the flights to the primary and to the divert site the same dispersed
/// states (section XII.C).
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "targetkit/sim/landing.hpp"
#include "targetkit/sim/process_group.hpp"

namespace targetkit::sim {

/// Half-widths of the uniform dispersions (Rea & Bishop Table 5): value = mean + w (2u - 1).
struct Dispersions {
  double range_north_m = 500.0;
  double range_east_m = 500.0;
  double altitude_m = 100.0;
  double speed_mps = 5.0;
  double flight_path_deg = 0.25;
  double azimuth_deg = 0.25;
  /// @throws InputError for a negative or non-finite half-width (naming it).
  void validate() const;
};

/// The dispersed state of run `index` for a given seed: u_k, k = 0..5 (north, east, altitude,
/// speed, flight-path angle, azimuth), are the first six outputs of a std::mt19937_64 seeded
/// with SplitMix64(seed + 0x9E3779B97F4A7C15 * (index + 1)), each mapped to [0, 1) by its top
/// 53 bits (no std::uniform_real_distribution, so the stream is the same on every library).
ApproachState dispersed_state(const ApproachState& mean, const Dispersions& dispersions,
                              std::uint64_t seed, std::uint64_t index);

/// One dispersed flight.
struct MonteCarloRun {
  std::uint64_t index = 0;
  ApproachState initial;
  LandingOutcome outcome;
};

/// min / mean / max of one quantity over the runs that completed.
struct Statistic {
  double min = 0.0;
  double mean = 0.0;
  double max = 0.0;
};

/// Summary in the rows of Rea & Bishop Table 6, over completed runs.
struct MonteCarloSummary {
  std::size_t runs = 0;
  std::size_t completed = 0;         ///< status Completed
  std::size_t within_tolerance = 0;  ///< completed and inside both tolerances below
  double position_tolerance_m = 1.0;
  double velocity_tolerance_mps = 0.5;
  Statistic range_m, north_m, east_m, altitude_m, altitude_rate_mps, horizontal_speed_mps,
      position_error_m, velocity_error_mps, time_of_flight_s, performance_index_mps, propellant_kg;
  std::size_t redesignated = 0;
  std::size_t guidance_failures = 0;  ///< total failed guidance calls
  std::size_t predicted_below_surface = 0;
};

struct MonteCarloOptions {
  std::size_t runs = 100;  ///< Rea & Bishop section XII: 100
  std::uint64_t seed = 1;
  /// Worker threads of each process; 0: std::thread::hardware_concurrency() shared among the
  /// group's processes on this machine (at least 1).
  unsigned threads = 0;
  Dispersions dispersions;  ///< Table 5
  double position_tolerance_m = 1.0;
  double velocity_tolerance_mps = 0.5;
  /// Vehicle mass and specific impulse for the propellant column (0: not computed):
  /// m_p = m_0 (1 - exp(-J / (I_sp g_0))).
  double initial_mass_kg = 0.0;
  double isp_s = 0.0;
  /// The processes the runs are split over (run i on rank i mod size); nullptr: this process
  /// alone. Every rank must call run_monte_carlo with the same config and options.
  const ProcessGroup* processes = nullptr;
  /// Called from the calling thread with (runs done, runs total) of this process's share,
  /// about every progress_interval_s and once at the end. May be empty.
  std::function<void(std::size_t, std::size_t)> progress;
  double progress_interval_s = 0.5;
  /// @throws InputError naming the field.
  void validate() const;
};

struct MonteCarloResult {
  std::vector<MonteCarloRun> runs;  ///< every run (all ranks' runs gathered), in index order
  MonteCarloSummary summary;
  double wall_time_s = 0.0;   ///< this process, gathering included
  unsigned threads_used = 0;  ///< per process
  int ranks = 1;              ///< processes the runs were split over
};

/// Flies options.runs dispersed landings of `config` (dispersions about config.initial).
/// `guidance` is called concurrently from several threads: it must be thread-safe (the
/// descent solvers are pure functions). The trajectory record (config.sample_interval_s) is
/// not kept. With options.processes of several ranks, each rank flies its share and every rank
/// returns the whole result, the same bit for bit as one process with the same seed.
/// @throws InputError for an invalid config or options.
MonteCarloResult run_monte_carlo(const LandingConfig& config, const GuidanceLaw& guidance,
                                 const MonteCarloOptions& options);

/// A run as bytes (for gathering across processes) and back; unpack_runs throws Error for bytes
/// not made by pack_runs.
std::string pack_runs(const std::vector<MonteCarloRun>& runs);
std::vector<MonteCarloRun> unpack_runs(const std::string& bytes);

/// Summary of a set of runs (as run_monte_carlo computes it).
MonteCarloSummary summarize(const std::vector<MonteCarloRun>& runs,
                            const MonteCarloOptions& options);

/// Propellant [kg] for performance index J [m/s]: m_0 (1 - exp(-J / (I_sp g_0))); 0 when the
/// mass or I_sp is 0.
double propellant_kg(double performance_index_mps, double initial_mass_kg, double isp_s);

}  // namespace targetkit::sim
