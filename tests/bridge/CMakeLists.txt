ecovil_add_test(bridge_ego_validator_test SOURCES ego_validator_test.cpp alloc_counter.cpp LIBS ecovil_bridge
                LABELS unit)
ecovil_add_test(bridge_convert_test SOURCES convert_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_dds_test SOURCES vil_bridge_dds_test.cpp alloc_counter.cpp LIBS ecovil_bridge LABELS dds
                TIMEOUT 120)
