# Programs beside the main `ecovil` binary.
add_subdirectory(standin)
