ecovil_add_test(spat_test SOURCES spat_test.cpp LIBS ecovil_sim LABELS unit)
ecovil_add_test(corridor_test SOURCES corridor_test.cpp LIBS ecovil_sim LABELS sumo)
ecovil_add_test(network_test SOURCES network_test.cpp LIBS ecovil_sim LABELS sumo)
