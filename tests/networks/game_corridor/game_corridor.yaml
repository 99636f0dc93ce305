# SUMO's game corridor (/usr/share/sumo/tools/game/corridor) with fixed-time study programs
# (study.add.xml: cycle 80 s, corridor green 40 s) in place of the game's 10005 s phases.
# Route gneE28 -> gneE10 -> gneE11 -> gneE26 (west to east), 800.0 m with the junction lanes, 1 lane,
# 13.89 m/s; signals gneJ10 (s = 192.8 m; plays the start signal: red until t = 30 s), gneJ11
# (s = 392.8 m), gneJ12 (s = 592.8 m). The string queues on gneE28 (192.8 m).
# The shipped demand: 48000 vehicles, 2..35998 s, 4800 veh/h (600 veh/h on each of the 8 entries,
# all straight through); under the study programs about 100 vehicles are on the network at once.
name: game_corridor
seed: 1
step_ms: 100
max_duration_s: 600

network:
  sumo_net: /usr/share/sumo/tools/game/corridor/corridor.net.xml
  additional: [study.add.xml]
  tls_program: {gneJ10: study, gneJ11: study, gneJ12: study}
  route_edges: [gneE28, gneE10, gneE11, gneE26]
  demand: [/usr/share/sumo/tools/game/corridor/corridor.rou.xml]
  begin_s: 0

traffic:
  virtual_vehicles: 13
  automated_ids: []
  ego_controller: hv
  vehicle_length_m: 4.5
  queue_spacing_m: 7.5
  human_parameters: vissim

controllers:                # every key optional; defaults shown (docs: CONTROLLERS.md, PLANNER.md)
  v2i_range_m: 300          # V2I range of every connected vehicle [m]; 0 = not connected
  stop_sign_wait_s: 0.5     # hosted vehicles stand this long at the all-way stop (SUMO's humans: ~0.5 s)
  av:                       # car-following MPC (TH is a calibration: 0 in the original cost)
    time_headway_s: 1.0
    accel_weight: 850       # QA
    gap_weight: 1           # QG
    reference_gap_m: 2      # D_ref
    min_gap_m: 2            # D_min
  cav:
    tuning: auto            # auto (by perceived traffic) | upstream | upstream_downstream | no_traffic | low_speed | custom
    traffic_perception_m: 100
    time_gap_s: 1.2         # tau_des of the car-following level
    standstill_gap_m: 2.0   # s_s
    stop_comfort_decel_mps2: 3.0   # b_des of the stop-sign final time (E2); 1.5 cost every follower ~2 s

fuel:
  sumo_emission_class: PHEMlight5/PC_EU4_G   # cross-check chosen by tools/fuel_crosscheck.py (spot error 13 %)

output:
  dir: runs/game_corridor
  fcd: true
  tripinfo: true
  trajectories: true
  plot: true
