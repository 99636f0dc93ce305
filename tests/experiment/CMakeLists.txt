ecovil_add_test(metrics_test SOURCES metrics_test.cpp LIBS ecovil_experiment LABELS unit)
ecovil_add_test(run_test SOURCES run_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 600)
ecovil_add_test(behaviour_sumo_test SOURCES behaviour_sumo_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 600)
