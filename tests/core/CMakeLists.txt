ecovil_add_test(scenario_test SOURCES scenario_test.cpp LIBS ecovil_core LABELS unit)
ecovil_add_test(file_io_test SOURCES file_io_test.cpp LIBS ecovil_core LABELS unit)
ecovil_add_test(build_revision_test SOURCES build_revision_test.cpp LIBS ecovil_core LABELS unit)
ecovil_add_test(check_test SOURCES check_test.cpp LIBS ecovil_core LABELS unit)
