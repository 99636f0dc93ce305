cmake_minimum_required(VERSION 3.25)
project(ecovil VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The layer libraries are also linked into the Python extension module (python/).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ECOVIL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ECOVIL_BUILD_TESTS "Build the test suite and benchmarks" ON)
option(ECOVIL_BUILD_PYTHON "Build the Python module (pybind11)" ON)
include(GNUInstallDirs)
# libFuzzer targets for the scenario loader, the matrix loader and the recording reader
# (tests/fuzz). Needs clang (the asan preset uses clang-14 and turns this on): every library is
# built with coverage instrumentation (-fsanitize=fuzzer-no-link), the targets link libFuzzer.
option(ECOVIL_FUZZ "Build the libFuzzer targets and their bounded runs (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wshadow)
if(ECOVIL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ECOVIL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "ECOVIL_FUZZ needs clang (e.g. -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_C_COMPILER=clang-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SUMO CONFIG REQUIRED PATHS /usr/share/sumo/cmake)
find_package(CycloneDDS CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Versions recorded beside every output.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                OUTPUT_VARIABLE ECOVIL_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ECOVIL_GIT_REVISION)
  set(ECOVIL_GIT_REVISION "unknown")
endif()
set(ECOVIL_IPOPT_VERSION "${IPOPT_VERSION}")
set(ECOVIL_CYCLONEDDS_VERSION "${CycloneDDS_VERSION}")
# SUMO's CMake config carries no version: ask the installed sumo binary.
execute_process(COMMAND sumo --version OUTPUT_VARIABLE _sumo_version_text ERROR_QUIET)
string(REGEX MATCH "Version ([0-9][0-9.]*)" _sumo_version_match "${_sumo_version_text}")
set(ECOVIL_SUMO_VERSION "${CMAKE_MATCH_1}")
if(NOT ECOVIL_SUMO_VERSION)
  set(ECOVIL_SUMO_VERSION "unknown")
endif()
set(ECOVIL_SOURCE_DIR "${PROJECT_SOURCE_DIR}")
if(EXISTS /usr/bin/python3)
  set(ECOVIL_PYTHON /usr/bin/python3)
else()
  set(ECOVIL_PYTHON python3)
endif()

# One static library per layer (README.md, "Layout"). Sources are every .cpp under the layer's folder;
# headers are included as "layer/file.h" from src/.
function(ecovil_layer name)
  cmake_parse_arguments(L "" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(srcs)
    add_library(ecovil_${name} STATIC ${srcs})
    target_include_directories(ecovil_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ecovil>)
    target_link_libraries(ecovil_${name} PUBLIC ${L_PUBLIC_DEPS} PRIVATE ${L_PRIVATE_DEPS})
  else()  # header-only so far
    add_library(ecovil_${name} INTERFACE)
    target_include_directories(ecovil_${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/ecovil>)
    target_link_libraries(ecovil_${name} INTERFACE ${L_PUBLIC_DEPS})
  endif()
endfunction()

add_subdirectory(src/core)
add_subdirectory(src/planner)
add_subdirectory(src/control)
add_subdirectory(src/reference)
add_subdirectory(src/sim)
add_subdirectory(src/bridge)
add_subdirectory(src/experiment)
add_subdirectory(src/vil)
add_subdirectory(src/app)
add_subdirectory(tools)
if(ECOVIL_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/install.cmake)

if(ECOVIL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
