#include "testing/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_count{0};
void Note() { g_count.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

extern "C" {
void* __real_malloc(std::size_t size);
void* __real_calloc(std::size_t n, std::size_t size);
void* __real_realloc(void* p, std::size_t size);
void* __wrap_malloc(std::size_t size) {
  Note();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {
  Note();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {
  Note();
  return __real_realloc(p, size);
}
}

// Kept out of line in this translation unit: GCC otherwise inlines malloc/free into the callers
// and warns about mismatched new/free.
void* operator new(std::size_t size) {
  Note();
  if (void* p = __real_malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace ecovil::testing {
long AllocationCount() { return g_count.load(std::memory_order_relaxed); }
}  // namespace ecovil::testing
