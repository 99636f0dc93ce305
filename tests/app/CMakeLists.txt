# The `ecovil` executable from the command line (issue 10: hardening).
ecovil_add_test(cli_hardening_test SOURCES cli_hardening_test.cpp LIBS ecovil_core LABELS sumo dds TIMEOUT 300)
target_compile_definitions(cli_hardening_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(cli_hardening_test ecovil)

# Bad command-line values and input files (issue 24): each refused before anything runs.
ecovil_add_test(cli_input_test SOURCES cli_input_test.cpp LIBS ecovil_core LABELS unit TIMEOUT 300)
target_compile_definitions(cli_input_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(cli_input_test ecovil)
if(TARGET ecovil_standin)
  target_compile_definitions(cli_input_test PRIVATE ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(cli_input_test ecovil_standin)
endif()

# A VIL session on a full disk, replay's output folder and damaged recordings (issue 24): one short
# `ecovil serve` without a car per case, on DDS domain 215.
ecovil_add_test(vil_faults_cli_test SOURCES vil_faults_cli_test.cpp LIBS ecovil_core LABELS sumo dds TIMEOUT 300)
target_compile_definitions(vil_faults_cli_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(vil_faults_cli_test ecovil)

# `ecovil reference --fuel` from the command line (issue 14): SUMO + Ipopt, about 10 s.
ecovil_add_test(fuel_reference_cli_test SOURCES fuel_reference_cli_test.cpp LIBS ecovil_core
                LABELS sumo TIMEOUT 300)
target_compile_definitions(fuel_reference_cli_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(fuel_reference_cli_test ecovil)

# `ecovil bench` (issue 24): its own temp directory per invocation, --v2i-range nan refused.
ecovil_add_test(bench_cli_test SOURCES bench_cli_test.cpp LIBS ecovil_core LABELS sumo TIMEOUT 120)
target_compile_definitions(bench_cli_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(bench_cli_test ecovil)

# `ecovil compare` and `ecovil run --baseline` (issue 23): six short synthetic runs, about 6 s.
ecovil_add_test(compare_cli_test SOURCES compare_cli_test.cpp LIBS ecovil_core nlohmann_json::nlohmann_json
                LABELS sumo TIMEOUT 300)
target_compile_definitions(compare_cli_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(compare_cli_test ecovil)

# `ecovil replay --export csv` (issue 23): a 4 s `ecovil serve` with the stand-in on DDS domain 217.
if(TARGET ecovil_standin)
  ecovil_add_test(replay_export_test SOURCES replay_export_test.cpp LIBS ecovil_vil LABELS dds sumo TIMEOUT 180)
  target_compile_definitions(replay_export_test PRIVATE ECOVIL_EXE="$<TARGET_FILE:ecovil>"
                             ECOVIL_STANDIN_EXE="$<TARGET_FILE:ecovil_standin>")
  add_dependencies(replay_export_test ecovil ecovil_standin)
endif()
