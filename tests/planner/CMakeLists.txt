ecovil_add_test(planner_segment_test SOURCES segment_test.cpp LIBS ecovil_planner Eigen3::Eigen LABELS unit)
ecovil_add_test(planner_timing_test SOURCES timing_solver_test.cpp LIBS ecovil_planner LABELS unit)
ecovil_add_test(planner_window_selector_test SOURCES window_selector_test.cpp LIBS ecovil_planner LABELS unit)
ecovil_add_test(planner_car_following_test SOURCES car_following_test.cpp LIBS ecovil_planner LABELS unit)
ecovil_add_test(planner_planner_test SOURCES planner_test.cpp LIBS ecovil_planner LABELS unit)
ecovil_add_test(planner_fuel_test SOURCES fuel_planner_test.cpp LIBS ecovil_planner LABELS unit)
# Separate executable: it counts heap allocations during Planner::Plan (tests/testing/alloc_counter.h).
ecovil_add_test(planner_no_alloc_test SOURCES no_alloc_test.cpp LIBS ecovil_planner ecovil_testing_alloc LABELS unit)
ecovil_add_test(planner_golden_test SOURCES golden_test.cpp LIBS ecovil_planner LABELS golden)
ecovil_add_test(planner_speed_limits_test SOURCES speed_limits_test.cpp LIBS ecovil_planner LABELS unit)
ecovil_add_test(planner_validation_test SOURCES validation_test.cpp LIBS ecovil_planner LABELS unit)
# The default timing solver against TimingOptions::legacy_solver on random problems. The problem
# generator (src/reference/random_problems.cpp) is compiled in: it needs planner types only, and
# linking ecovil_reference would make a planner test depend on Ipopt.
ecovil_add_test(planner_timing_legacy_test
                SOURCES timing_legacy_test.cpp ${PROJECT_SOURCE_DIR}/src/reference/random_problems.cpp
                LIBS ecovil_planner LABELS unit)
