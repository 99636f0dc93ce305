ecovil_add_test(fuel_model_test SOURCES fuel_model_test.cpp LIBS ecovil_control LABELS unit)
ecovil_add_test(vehicle_model_test SOURCES vehicle_model_test.cpp LIBS ecovil_control LABELS unit)
ecovil_add_test(qp_solver_test SOURCES qp_solver_test.cpp LIBS ecovil_control ecovil_testing_alloc LABELS unit)
ecovil_add_test(av_mpc_test SOURCES av_mpc_test.cpp LIBS ecovil_control ecovil_testing_alloc LABELS unit)
ecovil_add_test(qp_ipopt_test SOURCES qp_ipopt_test.cpp LIBS ecovil_control ecovil_reference LABELS unit)
ecovil_add_test(cav_controller_test SOURCES cav_controller_test.cpp LIBS ecovil_control ecovil_testing_alloc LABELS unit)
# Benchmark (not run by ctest): AV MPC per-step solve time, median and p99.
ecovil_add_bench(av_mpc_bench SOURCES av_mpc_bench.cpp LIBS ecovil_control)
ecovil_add_test(queue_estimate_test SOURCES queue_estimate_test.cpp LIBS ecovil_control ecovil_testing_alloc LABELS unit)
