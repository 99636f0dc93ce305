# The command-line program. Each sub-command lives in its own cmd_*.cpp and registers itself.
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ecovil ${app_srcs})
target_link_libraries(ecovil PRIVATE ecovil_core ecovil_planner ecovil_control ecovil_reference
                      ecovil_sim ecovil_bridge ecovil_experiment ecovil_vil CLI11::CLI11
                      nlohmann_json::nlohmann_json)
