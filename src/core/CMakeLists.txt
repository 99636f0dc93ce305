configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/build_info.h @ONLY)
find_package(EXPAT REQUIRED)
ecovil_layer(core PUBLIC_DEPS yaml-cpp PRIVATE_DEPS nlohmann_json::nlohmann_json EXPAT::EXPAT ${CMAKE_DL_LIBS})
target_include_directories(ecovil_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)

# Git revision and dirty flag of the build (`ecovil --version`), refreshed at every build.
set(_rev_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/core/build_revision.cpp)
add_custom_target(ecovil_git_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/build_revision.cpp.in
          -DOUT=${_rev_cpp} -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
  BYPRODUCTS ${_rev_cpp}
  COMMENT "git revision of the build")
target_sources(ecovil_core PRIVATE ${_rev_cpp})
add_dependencies(ecovil_core ecovil_git_revision)
