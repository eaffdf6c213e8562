#include "targetkit/core/result.hpp"

namespace targetkit {

std::string_view to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::Converged:
      return "converged";
    case SolveStatus::NotConverged:
      return "not_converged";
    case SolveStatus::Infeasible:
      return "infeasible";
  }
  return "not_converged";
}

}  // namespace targetkit
