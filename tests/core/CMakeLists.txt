ecovil_add_test(scenario_test SOURCES scenario_test.cpp LIBS ecovil_core LABELS unit)
