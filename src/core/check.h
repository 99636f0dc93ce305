#pragma once
// Internal invariants and caller errors (Drake's DRAKE_DEMAND / DRAKE_THROW_UNLESS), and the one
// validation shape of every Options/config struct (Ceres' Solver::Options::IsValid):
//
//   [[nodiscard]] bool IsValid(std::string* why) const;  // false: *why names the field and the
//   problem
//
// - ECOVIL_DEMAND(cond): a programming error if false (an invariant that validation already
//   established, e.g. a step length > 0 inside the real-time step). Prints file:line and the
//   condition and aborts; it is never compiled out and costs one branch.
// - ECOVIL_THROW_UNLESS(cond): the caller passed something wrong; throws std::invalid_argument
//   naming file:line and the condition.
// - RequireValid(options, source): at the boundary where options come from a user (scenario
//   loader, CLI, server options, a constructor): throws core::ConfigError naming the field.

#include <string>
#include <string_view>

#include "core/config_error.h"

namespace ecovil::core {

namespace internal {
[[noreturn]] void AbortDemand(const char* condition, const char* file, int line) noexcept;
[[noreturn]] void ThrowUnless(const char* condition, const char* file, int line);
}  // namespace internal

// For IsValid implementations: records `field: problem` in *why (if given) and returns false.
inline bool Invalid(std::string* why, std::string_view field, std::string_view problem) {
  if (why != nullptr) *why = std::string(field) + ": " + std::string(problem);
  return false;
}

// For IsValid implementations: checks a nested struct, prefixing its field with `prefix.`.
template <class Options>
bool NestedValid(const Options& options, std::string_view prefix, std::string* why) {
  if (options.IsValid(why)) return true;
  if (why != nullptr && !prefix.empty()) why->insert(0, std::string(prefix) + ".");
  return false;
}

// Throws ConfigError(source, field, problem) if !options.IsValid.
template <class Options>
void RequireValid(const Options& options, const std::string& source) {
  std::string why;
  if (!options.IsValid(&why)) {
    const auto colon = why.find(": ");
    if (colon == std::string::npos) throw ConfigError(source, "", why);
    throw ConfigError(source, why.substr(0, colon), why.substr(colon + 2));
  }
}

}  // namespace ecovil::core

#define ECOVIL_DEMAND(condition)      \
  ((condition) ? static_cast<void>(0) \
               : ::ecovil::core::internal::AbortDemand(#condition, __FILE__, __LINE__))

#define ECOVIL_THROW_UNLESS(condition) \
  ((condition) ? static_cast<void>(0)  \
               : ::ecovil::core::internal::ThrowUnless(#condition, __FILE__, __LINE__))
