#pragma once
// Heap allocations of the test executable, for the tests that prove a code path does not allocate:
// a replaced global operator new plus malloc, calloc and realloc wrapped at link time
// (-Wl,--wrap=..., target ecovil_testing_alloc), which also catches Eigen's std::malloc in the
// statically linked libraries. Calls made inside shared libraries (libstdc++, Cyclone DDS, SUMO)
// to malloc directly are not seen; their operator new calls are.

namespace ecovil::testing {

// Allocations since the program started (all threads).
[[nodiscard]] long AllocationCount();

// Allocations since this object was made (all threads).
class AllocationCounter {
 public:
  AllocationCounter() : start_(AllocationCount()) {}
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  [[nodiscard]] long count() const { return AllocationCount() - start_; }

 private:
  long start_;
};

}  // namespace ecovil::testing
