ecovil_add_test(bridge_ego_validator_test SOURCES ego_validator_test.cpp LIBS ecovil_bridge ecovil_testing_alloc
                LABELS unit)
ecovil_add_test(bridge_ego_monitor_test SOURCES ego_monitor_test.cpp LIBS ecovil_bridge ecovil_testing_alloc
                LABELS unit)
ecovil_add_test(bridge_convert_test SOURCES convert_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_message_fields_test SOURCES message_fields_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_writer_guard_test SOURCES writer_guard_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_security_log_test SOURCES security_log_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_qos_test SOURCES qos_test.cpp LIBS ecovil_bridge LABELS unit)
ecovil_add_test(bridge_dds_test SOURCES vil_bridge_dds_test.cpp LIBS ecovil_bridge ecovil_testing_alloc LABELS dds
                TIMEOUT 120)

# The stand-in car (tools/standin): its model and options without DDS, and the executable
# against a fake server in the test process.
if(TARGET ecovil_standin)
  ecovil_add_test(standin_car_test SOURCES standin_car_test.cpp LIBS ecovil_standin_lib LABELS unit)
  ecovil_add_test(standin_dds_test SOURCES standin_dds_test.cpp LIBS ecovil_bridge LABELS dds slow TIMEOUT 120)
  target_compile_definitions(standin_dds_test PRIVATE ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(standin_dds_test ecovil_standin)
endif()

ecovil_add_bench(bridge_bench SOURCES bridge_bench.cpp LIBS ecovil_bridge)

# The server's ROS 2 names against a plain participant using the types generated from the .msg
# files (src/bridge builds them as ecovil_msgs_dds.h).
ecovil_add_test(bridge_ros2_names_test SOURCES ros2_names_dds_test.cpp LIBS ecovil_bridge LABELS dds
                TIMEOUT 60)
ecovil_add_test(bridge_options_test SOURCES options_test.cpp LIBS ecovil_bridge LABELS unit)
# The DDS tests' domain ids (dds_test_util.h), without DDS.
ecovil_add_test(bridge_dds_domain_test SOURCES dds_domain_test.cpp LABELS unit)
