# The key tables of docs/scenario-format.md from the scenario's field list (tools/scenario_doc).
add_executable(ecovil_scenario_doc scenario_doc.cpp)
target_link_libraries(ecovil_scenario_doc PRIVATE ecovil_core)
