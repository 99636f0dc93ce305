# Curved corridor (tests/networks/curved): a SUMO network of its own instead of the generated road.
# Build the network first: sh tests/networks/curved/build.sh (writes curved.net.xml next to this file).
# Route W_J1 -> J1_J2 -> J2_J3 -> J3_E, 1592.7 m with the junction lanes, 2 lanes, 16.67 m/s;
# signals J1 (s = 275.7 m, static 80 s; plays the start signal: red until t = 20 s), J2 (s = 731.9 m,
# static 90 s), J3 (s = 1197.8 m, actuated 60..100 s). The string queues on W_J1 (275.7 m).
name: curved
seed: 1
step_ms: 100
max_duration_s: 600

network:
  sumo_net: curved.net.xml                # relative to this file
  route: {from_edge: W_J1, to_edge: J3_E}
  demand: [curved_cross.rou.xml]          # 520 veh/h on the cross streets and the main road, 0..600 s
  begin_s: 0
  demand_automated: {share: 0.1, controller: cav}   # 10 % of that demand hosted as CAVs (seeded)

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
  dir: runs/curved
  fcd: true
  tripinfo: true
  trajectories: true
  plot: true
