#pragma once
// Solver and step outcomes: a status value that says whether the output may be used.

#include <string_view>

namespace ecovil::core {

enum class SolveStatus {
  kSolved,          // converged to the stated tolerance
  kInfeasible,      // constraints cannot be met; output is a safe fallback
  kMaxIterations,   // stopped at the iteration cap; output is the best iterate (usable, flagged)
  kInvalidInput,    // non-finite or out-of-domain input; output is a safe fallback
  kNumericalError,  // factorisation or evaluation failed; output is a safe fallback
};

// True when the solution itself (not only the safe fallback) may be applied.
[[nodiscard]] constexpr bool IsUsable(SolveStatus s) {
  return s == SolveStatus::kSolved || s == SolveStatus::kMaxIterations;
}

[[nodiscard]] constexpr std::string_view ToString(SolveStatus s) {
  switch (s) {
    case SolveStatus::kSolved: return "solved";
    case SolveStatus::kInfeasible: return "infeasible";
    case SolveStatus::kMaxIterations: return "max_iterations";
    case SolveStatus::kInvalidInput: return "invalid_input";
    case SolveStatus::kNumericalError: return "numerical_error";
  }
  return "unknown";
}

}  // namespace ecovil::core
