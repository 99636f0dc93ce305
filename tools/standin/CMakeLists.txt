# The stand-in car: a library (tested without DDS) and the ecovil_standin executable.
add_library(ecovil_standin_lib STATIC standin_car.cpp standin_run.cpp)
target_include_directories(ecovil_standin_lib PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(ecovil_standin_lib PUBLIC ecovil_bridge ecovil_control)

add_executable(ecovil_standin standin_main.cpp)
target_link_libraries(ecovil_standin PRIVATE ecovil_standin_lib CLI11::CLI11)
