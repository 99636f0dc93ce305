# VIL session (src/vil): frame transform and statistics (unit); `ecovil serve` with the stand-in
# car over loopback DDS, recording, kill -9 and replay (dds, sumo); the full Peachtree session
# against the headless run (slow).
ecovil_add_test(vil_frame_test SOURCES frame_test.cpp LIBS ecovil_vil LABELS unit)
ecovil_add_test(vil_server_summary_test SOURCES server_summary_test.cpp LIBS ecovil_vil LABELS unit)
ecovil_add_test(vil_session_options_test SOURCES session_options_test.cpp LIBS ecovil_vil LABELS unit)
ecovil_add_test(vil_tick_alloc_test SOURCES tick_alloc_test.cpp LIBS ecovil_vil ecovil_testing_alloc
                LABELS sumo TIMEOUT 60)
# One corridor-run harness for headless and VIL (issue 24): resolved options and the drifts; ~10 s.
ecovil_add_test(vil_session_run_test SOURCES session_run_test.cpp LIBS ecovil_vil LABELS sumo TIMEOUT 120)
ecovil_add_test(vil_recording_test SOURCES recording_test.cpp LIBS ecovil_vil ecovil_testing_alloc LABELS unit)

if(TARGET ecovil_standin)
  ecovil_add_test(vil_serve_test SOURCES vil_serve_test.cpp LIBS ecovil_vil LABELS dds sumo TIMEOUT 180)
  target_compile_definitions(vil_serve_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(vil_serve_test ecovil ecovil_standin)
endif()

# Issue 20: a two-lane session, the car's lateral offset picking the ego's lane (~25 s).
if(TARGET ecovil_standin)
  ecovil_add_test(vil_lanes_test SOURCES vil_lanes_test.cpp LIBS ecovil_vil LABELS dds sumo TIMEOUT 120)
  target_compile_definitions(vil_lanes_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(vil_lanes_test ecovil ecovil_standin)
endif()

if(TARGET ecovil_standin)
  ecovil_add_test(vil_peachtree_test SOURCES vil_peachtree_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow TIMEOUT 600 COST 270)
  target_compile_definitions(vil_peachtree_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(vil_peachtree_test ecovil ecovil_standin)
endif()

# The attacks of issue 9, each as a separate process against `ecovil serve` (no project code: the
# Cyclone C API and the generated types only), and the DDS Security end-to-end tests.
idlc_generate(TARGET vil_attacker_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/attacker.idl DEFAULT_EXTENSIBILITY final)
add_executable(vil_attacker vil_attacker.cpp)
target_link_libraries(vil_attacker PRIVATE vil_attacker_idl ecovil_idl CycloneDDS::ddsc)
if(TARGET ecovil_standin)
  ecovil_add_test(vil_attack_test SOURCES vil_attack_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow attack TIMEOUT 120)
  ecovil_add_test(vil_security_test SOURCES vil_security_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow security TIMEOUT 120)
  # Issue 21: arming at the start pose, no hand-over to another participant (~30 s).
  ecovil_add_test(vil_arming_test SOURCES vil_arming_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow attack TIMEOUT 120)
  foreach(t vil_attack_test vil_security_test vil_arming_test)
    target_compile_definitions(${t} PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                               ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>"
                               VIL_ATTACKER_EXE="$<TARGET_FILE:vil_attacker>")
    add_dependencies(${t} ecovil ecovil_standin vil_attacker)
  endforeach()
endif()

# Issue 21, the car side, end to end: `ecovil serve`, the stand-in and vil_car_attacker (the
# Cyclone C API and the generated types only) as separate processes, one session per attack: a
# rogue reference writer and a rogue server up first, forged SPaT / surroundings with a flood of
# signal ids (the car's VmHWM), surroundings stamps far from now; 20-25 s each.
add_executable(vil_car_attacker vil_car_attacker.cpp)
target_link_libraries(vil_car_attacker PRIVATE ecovil_idl CycloneDDS::ddsc)
if(TARGET ecovil_standin)
  ecovil_add_test(vil_car_side_test SOURCES vil_car_side_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow attack TIMEOUT 60 COST 25)
  target_compile_definitions(vil_car_side_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>"
                             VIL_CAR_ATTACKER_EXE="$<TARGET_FILE:vil_car_attacker>")
  add_dependencies(vil_car_side_test ecovil ecovil_standin vil_car_attacker)
endif()

# Issue 21, per-car identities (part C): tools/vil-security.sh add-car, `ecovil serve --ego-subject
# alpha` (the ego state in partition car_alpha) and stand-in cars as processes: beta, the generic
# car, beta claiming alpha with and without an access-control library that skips its own check
# (permissive_ac.c, a test fixture), alpha; two copies of alpha (also against a VilBridge in the
# test process); 27 s and 39 s.
add_library(vil_permissive_ac MODULE permissive_ac.c)
target_link_libraries(vil_permissive_ac PRIVATE CycloneDDS::ddsc ${CMAKE_DL_LIBS})
if(TARGET ecovil_standin)
  ecovil_add_test(vil_car_identity_test SOURCES vil_car_identity_test.cpp LIBS ecovil_vil nlohmann_json::nlohmann_json
                  LABELS dds sumo slow security TIMEOUT 120 COST 40)
  target_compile_definitions(vil_car_identity_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>"
                             VIL_PERMISSIVE_AC_LIB="$<TARGET_FILE:vil_permissive_ac>")
  add_dependencies(vil_car_identity_test ecovil ecovil_standin vil_permissive_ac)
endif()
