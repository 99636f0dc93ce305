ecovil_add_test(fuel_model_test SOURCES fuel_model_test.cpp LIBS ecovil_control LABELS unit)
ecovil_add_test(vehicle_model_test SOURCES vehicle_model_test.cpp LIBS ecovil_control LABELS unit)
