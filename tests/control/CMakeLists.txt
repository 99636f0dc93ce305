ecovil_add_test(fuel_model_test SOURCES fuel_model_test.cpp LIBS ecovil_control LABELS unit)
ecovil_add_test(vehicle_model_test SOURCES vehicle_model_test.cpp LIBS ecovil_control LABELS unit)
ecovil_add_test(qp_solver_test SOURCES qp_solver_test.cpp LIBS ecovil_control ecovil_alloc_counter LABELS unit)
# No-allocation proofs: count operator new and the malloc family (wrapped at link time).
add_library(ecovil_alloc_counter STATIC alloc_counter.cpp)
target_link_options(ecovil_alloc_counter INTERFACE -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc)
ecovil_add_test(av_mpc_test SOURCES av_mpc_test.cpp LIBS ecovil_control ecovil_alloc_counter LABELS unit)
ecovil_add_test(qp_ipopt_test SOURCES qp_ipopt_test.cpp LIBS ecovil_control ecovil_reference LABELS unit)
ecovil_add_test(cav_controller_test SOURCES cav_controller_test.cpp LIBS ecovil_control ecovil_alloc_counter LABELS unit)
# Benchmark (not run by ctest): AV MPC per-step solve time, median and p99.
ecovil_add_bench(av_mpc_bench SOURCES av_mpc_bench.cpp LIBS ecovil_control)
ecovil_add_test(control_options_test SOURCES options_test.cpp LIBS ecovil_control LABELS unit)
