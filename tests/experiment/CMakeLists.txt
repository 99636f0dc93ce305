ecovil_add_test(metrics_test SOURCES metrics_test.cpp LIBS ecovil_experiment LABELS unit)
ecovil_add_test(lane_change_draw_test SOURCES lane_change_draw_test.cpp LIBS ecovil_experiment nlohmann_json::nlohmann_json LABELS unit lanes)
ecovil_add_test(controller_behaviour_test SOURCES controller_behaviour_test.cpp LIBS ecovil_experiment ecovil_testing_alloc LABELS unit)
ecovil_add_test(corridor_run_test SOURCES corridor_run_test.cpp LIBS ecovil_experiment LABELS unit)
ecovil_add_test(run_test SOURCES run_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 600)
ecovil_add_test(behaviour_sumo_test SOURCES behaviour_sumo_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 600)
ecovil_add_test(sweep_test SOURCES sweep_test.cpp LIBS ecovil_experiment LABELS unit)
target_compile_definitions(sweep_test PRIVATE ECOVIL_SWEEP_E2E=0)
ecovil_add_test(sweep_e2e_test SOURCES sweep_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 900 COST 40)
target_compile_definitions(sweep_e2e_test PRIVATE ECOVIL_SWEEP_E2E=1 ECOVIL_EXE="$<TARGET_FILE:ecovil>")
add_dependencies(sweep_e2e_test ecovil)
ecovil_add_test(regression_test SOURCES regression_test.cpp LIBS ecovil_experiment LABELS golden sumo TIMEOUT 900)
ecovil_add_test(shard_test SOURCES shard_test.cpp LIBS ecovil_experiment LABELS unit TIMEOUT 120)
ecovil_add_test(sumocfg_test SOURCES sumocfg_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 300)
# glosa (W99 + SUMO's device.glosa) and the per-kind vTypes split by SUMO's tripinfoByType.py; ~15 s.
ecovil_add_test(kinds_sumo_test SOURCES kinds_sumo_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 300)
target_compile_definitions(kinds_sumo_test PRIVATE ECOVIL_PYTHON="${ECOVIL_PYTHON}")
ecovil_add_test(cav_q_sumo_test SOURCES cav_q_sumo_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 300)
# Hosted vehicles on two lanes (issue 20): per-lane leader/follower, a scripted cut-in, lane_policy.
ecovil_add_test(lanes_hosted_sumo_test SOURCES lanes_hosted_sumo_test.cpp LIBS ecovil_experiment LABELS sumo;lanes TIMEOUT 120)
# Imported SUMO networks (issue 19): the curved corridor (netconvert at test time) and SUMO's game
# corridor from SUMO_HOME, with their demand; ~30 s.
ecovil_add_test(imported_run_test SOURCES imported_run_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 300)
# The replan log plans.csv of a CAV run (two Peachtree runs without plots, ~10 s).
ecovil_add_test(plans_log_test SOURCES plans_log_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 300)
# Lane outputs on a two-lane Peachtree (issue 20): a 70 s run with 6 humans, forced cut-ins
# (conflict or not) and a forced lane change onto a vehicle (a collision); each < 1 s.
ecovil_add_test(lanes_sumo_test SOURCES lanes_sumo_test.cpp LIBS ecovil_experiment LABELS sumo;lanes TIMEOUT 60)
# cav-fuel (issue 22): a short Peachtree run, 3 humans and the fuel-aware CAV ego; ~5 s.
ecovil_add_test(cav_fuel_sumo_test SOURCES cav_fuel_sumo_test.cpp LIBS ecovil_experiment LABELS sumo TIMEOUT 60)
