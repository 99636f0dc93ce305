# install() rules, the CMake package config of the libraries, and the CPack .deb.
#
# Layout under the prefix (what `ecovil` expects, core/install_paths.h):
#   bin/ecovil, bin/ecovil_standin
#   share/ecovil/tools/*.py, *.sh       plot, report and Slurm scripts (found relative to bin/)
#   share/ecovil/scenarios/*.yaml       the committed scenarios and matrices
#   share/ecovil/idl, share/ecovil/ros2   DDS IDL, the matching ROS 2 package ecovil_msgs
#   include/ecovil/<layer>/*.h          headers, included as "layer/file.h"
#   lib/libecovil_*.a, lib/cmake/ecovil/ecovilConfig.cmake   find_package(ecovil) -> ecovil::<layer>
#   lib/python3/dist-packages/ecovil/   the Python module (Debian's python3 path)

include(CMakePackageConfigHelpers)

# `cpack` (and `make install`) package what is built, without building first: the .deb test runs
# inside ctest, beside tests that use the binaries, and must never relink them. Build, then pack.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

install(TARGETS ecovil ecovil_standin RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES tools/plot_plan.py tools/plot_timespace.py tools/report.py tools/plot_run.py tools/fuel_crosscheck.py
        DESTINATION ${CMAKE_INSTALL_DATADIR}/ecovil/tools)
install(PROGRAMS tools/slurm_sweep.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/ecovil/tools)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ecovil/scenarios
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(DIRECTORY idl/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ecovil/idl)
install(DIRECTORY ros2/ecovil_msgs DESTINATION ${CMAKE_INSTALL_DATADIR}/ecovil/ros2)
install(FILES LICENSE CITATION.cff CHANGELOG.md README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# Libraries and headers.
set(_ecovil_libs ecovil_core ecovil_planner ecovil_control ecovil_reference ecovil_sim
    ecovil_bridge ecovil_experiment ecovil_vil ecovil_idl)
foreach(_lib ${_ecovil_libs})
  string(REPLACE "ecovil_" "" _short ${_lib})
  set_target_properties(${_lib} PROPERTIES EXPORT_NAME ${_short})
endforeach()
install(TARGETS ${_ecovil_libs} EXPORT ecovilTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ecovil)
install(DIRECTORY src/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ecovil
        FILES_MATCHING PATTERN "*.h" PATTERN "app" EXCLUDE PATTERN "python" EXCLUDE)
install(FILES ${PROJECT_BINARY_DIR}/src/core/generated/core/build_info.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ecovil/core)
install(FILES ${PROJECT_BINARY_DIR}/src/bridge/vil.h ${PROJECT_BINARY_DIR}/src/bridge/ecovil_msgs_dds.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ecovil)
set(_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/ecovil)
# `cmake --install --strip` and the .deb (CPACK_STRIP_FILES) strip the programs and the Python
# module; the static libraries lose their debug info too (as Debian's dh_strip does).
set(_archives "")
foreach(_lib ${_ecovil_libs})
  list(APPEND _archives "${CMAKE_INSTALL_LIBDIR}/$<TARGET_FILE_NAME:${_lib}>")
endforeach()
install(CODE "
  if(CMAKE_INSTALL_DO_STRIP)
    foreach(_a ${_archives})
      execute_process(COMMAND ${CMAKE_STRIP} --strip-debug \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/\${_a}\"
                      RESULT_VARIABLE _rc)
      if(NOT _rc EQUAL 0)
        message(FATAL_ERROR \"strip --strip-debug \${_a} failed\")
      endif()
    endforeach()
  endif()")
install(EXPORT ecovilTargets NAMESPACE ecovil:: DESTINATION ${_cmake_dir})
configure_package_config_file(cmake/ecovilConfig.cmake.in ${PROJECT_BINARY_DIR}/ecovilConfig.cmake
                              INSTALL_DESTINATION ${_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ecovilConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ecovilConfig.cmake ${PROJECT_BINARY_DIR}/ecovilConfigVersion.cmake
        DESTINATION ${_cmake_dir})

# Debian package (cpack -G DEB in the build dir). Installs under /usr; dependencies are the Debian
# 12 runtime packages of what the binaries link and call (SUMO, Cyclone DDS, Ipopt, yaml-cpp,
# python3 + matplotlib for the plots). dpkg-shlibdeps is not used: Debian's sumo package ships
# libsumocpp.so without shlibs information, which makes dpkg-shlibdeps fail.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ecovil)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "ecovil maintainers <ecovil@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Co-simulation and vehicle-in-the-loop server for eco-driving research (SUMO, Cyclone DDS, Ipopt)")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
    "sumo (>= 1.15), libddsc0debian (>= 0.10), coinor-libipopt1v5, libyaml-cpp0.7, libexpat1, python3, python3-matplotlib, python3-numpy, python3-scipy")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3-pandas, slurm-client")
set(CPACK_STRIP_FILES ON)  # no debug info in the package (RelWithDebInfo builds carry ~150 MB)
set(CPACK_DEBIAN_COMPRESSION_TYPE gzip)
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
include(CPack)
