#pragma once
/// @file The rendering of a solver's result as a problem kind renders it (result.json's block,
/// the maneuvers' epochs, the summary lines, the trajectory.oem history), for callers that run
/// the solver themselves (the Python module's building blocks): the same values as
/// `targetkit run` writes for the same problem.
#include "targetkit/core/epoch.hpp"
#include "targetkit/io/problem_kind.hpp"
#include "targetkit/optimal/multiburn.hpp"

namespace targetkit::io {

/// The `multiburn_optimization` kind's output of a solved problem: the result (maneuver epochs
/// = `epoch` + start_s), the block (docs/results.md, "multiburn_optimization"), the summary and
/// the OEM history (Earth-centred when the problem's GM is the Earth's). Renders only.
RunOutput multiburn_output(const optimal::MultiburnProblem& problem,
                           const optimal::MultiburnResult& result, const Epoch& epoch);

}  // namespace targetkit::io
