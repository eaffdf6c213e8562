#pragma once
/// @file The custom problem and the CR3BP cases of the `two_level_targeter` problem kind, each in
/// one call from its parsed options to everything its result shows (solutions, reports, sampled
/// paths): the kind's one solve entry per case. io renders the returned values and computes
/// nothing. The TEI case, which chains the optimizer, is in optimization/tei_case.hpp.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "targetkit/targeting/custom_problem.hpp"
#include "targetkit/targeting/dro_mission.hpp"
#include "targetkit/targeting/low_thrust_transfer.hpp"

namespace targetkit::targeting {

using CaseProgress = std::function<void(const std::string&)>;

/// `case: custom`: the answer and its report.
struct CustomCase {
  CustomSolution solution;
  SolveResult report;  ///< custom_problem_report at `samples_per_arc`
};
/// Solves `spec` and reports it (t = 0 of the rows at `epoch_tdb_s`).
/// @throws InputError as solve_custom_problem.
CustomCase solve_custom_case(const CustomProblemSpec& spec, double epoch_tdb_s,
                             int samples_per_arc);

/// `case: l1_l2_low_thrust` (York & Howell, "Low-Thrust L1-to-L2 Transfer").
struct LowThrustCase {
  LowThrustTransferProblem problem;            ///< the generated guess and its propagator
  std::vector<LowThrustStage> stages;          ///< solve_l1_l2_transfer's stages
  SolveResult report;                          ///< low_thrust_stage_report of the last stage
  std::vector<LowThrustPath> stage_paths;      ///< each stage's answer, `samples_per_arc` per arc
  LowThrustPath l1_orbit_path, l2_orbit_path;  ///< one period of each orbit
};
/// Builds the guess, solves the stages and samples the paths. `progress` (may be empty)
/// receives the guess line and solve_l1_l2_transfer's lines.
/// @throws InputError for invalid options; NumericalError as build_l1_l2_transfer.
LowThrustCase solve_l1_l2_case(const LowThrustTransferOptions& options, int samples_per_arc,
                               const CaseProgress& progress = {});

/// A path in the CR3BP's rotating frame, nondimensional.
struct RotatingPath {
  std::vector<double> x, y;
  std::vector<int> thrusting;  ///< 1 on a burn (empty for an orbit)
};

/// The rotating-frame path of `points`, `samples_per_arc` per arc, with the thrusting flags.
RotatingPath rotating_path(const ArcPropagator& propagator, const std::vector<PatchPoint>& points,
                           int samples_per_arc);

/// `case: dro_mission` (York & Howell, "Translunar Finite Burn Mission" and "Thrust Parameter
/// Continuation"): the impulsive reference, the finite-burn mission from it and the optional
/// continuation.
struct DroMissionCase {
  DroImpulsiveReference reference;
  RotatingPath dro_path;        ///< one period of the DRO (200 samples)
  CustomSolution impulsive;     ///< the reference's solve
  RotatingPath impulsive_path;  ///< its answer, `samples_per_arc` per arc
  /// The impulsive reference's report when it did not converge (then nothing below is set).
  std::optional<SolveResult> impulsive_report;
  CustomProblemSpec finite_problem;  ///< eq 42's finite-burn guess from the reference
  Discontinuity finite_guess_gap;    ///< its largest discontinuities
  CustomSolution finite;
  SolveResult finite_report;
  RotatingPath finite_path;
  std::optional<DroContinuation> continuation;  ///< when asked and the mission converged
  std::vector<RotatingPath> member_paths;       ///< one per continuation member
};
/// Runs the mission. `progress` (may be empty) receives the reference's line; `status` (may be
/// empty) the continuation's attempt lines.
/// @throws InputError for invalid options; NumericalError as build_dro_reference.
DroMissionCase solve_dro_mission_case(const DroMissionOptions& options,
                                      const std::optional<DroContinuationOptions>& continuation,
                                      int samples_per_arc, const CaseProgress& progress = {},
                                      const CaseProgress& status = {});

}  // namespace targetkit::targeting
