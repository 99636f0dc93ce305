# Shared test helpers (tests/testing/, included as "testing/<name>.h"): scratch directories,
# reading outputs, child processes (header-only), and the allocation counter of the no-allocation
# proofs (linked as ecovil_testing_alloc: it replaces operator new and wraps the malloc family).
add_library(ecovil_testing_alloc STATIC alloc_counter.cpp)
target_include_directories(ecovil_testing_alloc PUBLIC ${PROJECT_SOURCE_DIR}/tests)
target_link_options(ecovil_testing_alloc INTERFACE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
