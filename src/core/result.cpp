#include "targetkit/core/result.hpp"

#include <fmt/format.h>

namespace targetkit {

std::string_view to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Converged:
      return "converged";
    case SolveStatus::NotConverged:
      return "not_converged";
    case SolveStatus::Infeasible:
      return "infeasible";
    case SolveStatus::ConstraintsNotMet:
      return "constraints_not_met";
  }
  return "not_converged";
}

void flag_unmet_constraints(SolveResult& result) {
  if (result.status != SolveStatus::Converged) return;
  std::string unmet;
  for (const auto& c : result.constraints) {
    if (c.satisfied) continue;
    unmet += fmt::format("{}{} = {:.6g} ({} {:.6g}, tolerance {:.3g})", unmet.empty() ? "" : "; ",
                         c.name, c.achieved,
                         c.kind == "upper_bound"   ? "at most"
                         : c.kind == "lower_bound" ? "at least"
                                                   : "target",
                         c.target, c.tolerance);
  }
  if (unmet.empty()) return;
  result.status = SolveStatus::ConstraintsNotMet;
  result.message = "constraints not met: " + unmet +
                   (result.message.empty() ? "" : "; solver: " + result.message);
}

}  // namespace targetkit
