# Google Benchmark executables (not run by ctest). Build them in Release to measure, e.g.
#   cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release && cmake --build build/release --target planner_bench
# One ecovil_add_bench(<name> SOURCES <file>.cpp LIBS <layer libs>) line per benchmark.
ecovil_add_bench(planner_bench SOURCES planner_bench.cpp LIBS ecovil_planner ecovil_control)
ecovil_add_bench(reference_bench SOURCES reference_bench.cpp LIBS ecovil_reference ecovil_planner)
ecovil_add_bench(lanes_bench SOURCES lanes_bench.cpp LIBS ecovil_experiment)
