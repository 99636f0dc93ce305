configure_file(build_info.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/build_info.h @ONLY)
ecovil_layer(core PUBLIC_DEPS yaml-cpp PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_include_directories(ecovil_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
