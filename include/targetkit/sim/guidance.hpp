#pragma once
/// @file Guidance laws for the closed-loop simulation: adapters from the descent module's
/// guidance call to sim::GuidanceLaw.
#include "targetkit/descent/bounded.hpp"
#include "targetkit/descent/guidance.hpp"
#include "targetkit/sim/landing.hpp"

namespace targetkit::sim {

/// The constant-thrust-acceleration guidance of Rea & Bishop sections X-XII: one
/// descent::descent_guidance call (a_T = problem.accel.max) per guidance call, with the
/// problem's position, velocity, target and (eq 109) gravity. Thread-safe and allocation-free.
/// @param warm_start  start each call from the previous one (GuidanceContext): Newton on the
///        primer from its C_V, C_R and time of flight minus the elapsed time, kept only when the
///        minimum-time certificate holds (ConstantAccelOptions::warm_start); same answers, fewer
///        operations.
GuidanceLaw constant_acceleration_guidance(
    const descent::ConstantAccelOptions& options = descent::guidance_default_options(),
    bool warm_start = false);

/// Bounded thrust acceleration a_min <= a_T <= a_max (Rea & Bishop section IX, problem.accel =
/// {a_min, a_max}): one descent::solve_bounded_acceleration call per guidance call (structures
/// max, max-min, min-max, max-min-max from the primer's switching function, eq 17-18; never above
/// the constant-a_max performance index). Thread-safe; allocates nothing (operator-new counting
/// tests in tests/descent and tests/sim).
GuidanceLaw bounded_acceleration_guidance();

}  // namespace targetkit::sim
