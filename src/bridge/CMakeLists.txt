# DDS layer: generated types from idl/, RAII wrappers over the Cyclone C API, QoS, topics.
#
# idlc_generate makes an INTERFACE target whose generated .c would be compiled into every consumer
# (duplicate symbols once two of them are linked together), so the generated C is built once, here,
# into ecovil_idl, and the generated header is exposed as "vil.h" through its include directory.
idlc_generate(TARGET ecovil_idl_gen FILES ${PROJECT_SOURCE_DIR}/idl/vil.idl DEFAULT_EXTENSIBILITY final)
add_library(ecovil_idl STATIC ${CMAKE_CURRENT_BINARY_DIR}/vil.c)
add_dependencies(ecovil_idl ecovil_idl_gen_generate)
target_include_directories(ecovil_idl PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(ecovil_idl PUBLIC CycloneDDS::ddsc)
set_target_properties(ecovil_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)

ecovil_layer(bridge PUBLIC_DEPS ecovil_core ecovil_idl CycloneDDS::ddsc)
