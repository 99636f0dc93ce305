# Programs beside the main `ecovil` binary.
add_subdirectory(standin)
add_subdirectory(scenario_doc)
