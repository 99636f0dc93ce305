#pragma once
// Counts heap allocations in the test executable: a replaced global operator new plus malloc,
// calloc and realloc wrapped at link time (-Wl,--wrap=...), which also catches Eigen's
// std::malloc in the statically linked libraries.

namespace ecovil::test {

class AllocationCounter {
 public:
  AllocationCounter();   // starts counting (nesting not supported)
  ~AllocationCounter();  // stops counting
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  [[nodiscard]] long count() const;
};

}  // namespace ecovil::test
