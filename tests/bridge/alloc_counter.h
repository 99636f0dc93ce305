#pragma once
// Counting replacement of the global operator new (alloc_counter.cpp, linked into the test
// executables that prove a code path does not allocate on the C++ heap).

namespace ecovil::bridge::testing {
[[nodiscard]] long AllocationCount();
}
