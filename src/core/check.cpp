#include "core/check.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace ecovil::core::internal {

void AbortDemand(const char* condition, const char* file, int line) noexcept {
  std::fprintf(stderr, "ecovil: internal error: %s:%d: ECOVIL_DEMAND(%s) failed\n", file, line,
               condition);
  std::fflush(stderr);
  std::abort();
}

void ThrowUnless(const char* condition, const char* file, int line) {
  throw std::invalid_argument(std::string(file) + ":" + std::to_string(line) + ": condition '" +
                              condition + "' is not met");
}

}  // namespace ecovil::core::internal
