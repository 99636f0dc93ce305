find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# ecovil_add_test(<name> SOURCES ... LIBS ... LABELS unit|sumo|dds|golden|slow ... [COST seconds])
# COST: the measured wall time of the target's longest test, so that `ctest -j` starts it first
# on a clean build (no cost data yet) instead of leaving it to the end of the run.
# One executable per unit, tests discovered individually and labelled for `ctest -L`. SUMO_HOME is
# set by tools/test.sh and by the SUMO adapter itself; LSAN_OPTIONS holds third-party suppressions.
function(ecovil_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT;COST" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gmock GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  target_compile_definitions(${name} PRIVATE ECOVIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             ECOVIL_BINARY_DIR="${PROJECT_BINARY_DIR}")
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
                       PROPERTIES TIMEOUT ${T_TIMEOUT}
                       ENVIRONMENT "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/lsan.supp"
                       DISCOVERY_TIMEOUT 60)
  # gtest_discover_tests flattens a list value (LABELS "dds;sumo" became LABELS dds plus a stray
  # property that also swallowed the next ones), so the labels are set after discovery instead.
  if("unit" IN_LIST T_LABELS)
    set_property(GLOBAL APPEND PROPERTY ECOVIL_UNIT_TEST_TARGETS ${name})
  endif()
  set(labels_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  set(cost "")
  if(T_COST)
    set(cost " COST ${T_COST}")
  endif()
  file(WRITE ${labels_file}
       "if(${name}_TESTS)\n  set_tests_properties(\${${name}_TESTS} PROPERTIES LABELS \"${T_LABELS}\"${cost})\nendif()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${labels_file})
endfunction()

# ecovil_add_bench(<name> SOURCES ... LIBS ...): Google Benchmark executables (not run by ctest).
function(ecovil_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE ECOVIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()

add_subdirectory(testing)

foreach(layer core planner control reference sim bridge experiment vil app bench python slurm package gui tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
    add_subdirectory(${layer})
  endif()
endforeach()
if(ECOVIL_FUZZ)
  add_subdirectory(fuzz)
endif()

# `cmake --build --preset asan --target ecovil_unit_tests` builds only what `ctest -L unit` runs
# (and, with ECOVIL_FUZZ, the fuzz targets): the sanitizer job of tools/test.sh.
get_property(unit_targets GLOBAL PROPERTY ECOVIL_UNIT_TEST_TARGETS)
add_custom_target(ecovil_unit_tests)
add_dependencies(ecovil_unit_tests ${unit_targets})
if(ECOVIL_FUZZ)
  add_dependencies(ecovil_unit_tests ecovil_fuzz_targets)
endif()
