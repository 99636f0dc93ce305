# Two-lane peachtree corridor (issue 20): scenarios/peachtree.yaml with road.lanes: 2; everything else
# identical, so a run pairs with the one-lane route by seed. The string departs in the right lane
# (lane 0); humans change lanes with SUMO's LC2013 (traffic.lane_change, drawn per driver), the
# hosted AV/CAV keep their lane (controllers.lane_policy: keep). Matrices reach the same runs
# with the lanes axis (scenarios/matrix-lanes.yaml) on the one-lane file.
# Peachtree route (SCENARIOS.md): after the Peachtree Street corridor (NGSIM), scaled onto the test
# track. Positions along the route [m]; times on the route clock [s] (t = 0 is scenario start,
# the start signal turns green at t = 35 s).
name: peachtree-2lane
seed: 1
step_ms: 100
max_duration_s: 600

road:
  lanes: 2                  # lanes per direction (one-lane file: 1)
  speed_limit_mps: 17.8
  network_start_m: 0        # 170 m of queue storage before the start signal
  stop_sign_m: 1420
  after_stop_m: 30

signal_time_base_s: 0       # green onsets below are on the route clock

start_signal: {id: start, position_m: 170, cycle_s: 125, green_s: 81, amber_s: 5, red_s: 39, green_onset_s: 35}

signals:
  - {id: s1, position_m: 460, cycle_s: 95, green_s: 26, amber_s: 3, red_s: 66, green_onset_s: 3}
  - {id: s2, position_m: 620, cycle_s: 95, green_s: 36, amber_s: 4, red_s: 55, green_onset_s: 1}
  - {id: s3, position_m: 780, cycle_s: 95, green_s: 57, amber_s: 3, red_s: 35, green_onset_s: -20}
  - {id: s4, position_m: 1020, cycle_s: 93, green_s: 28, amber_s: 3, red_s: 62, green_onset_s: -10}

traffic:
  virtual_vehicles: 13      # ids 1..13 from the front; the ego is 14th
  automated_ids: []         # e.g. [1, 11] for the partial (C)AV case
  ego_controller: hv        # hv | av | cav
  vehicle_length_m: 4.5
  queue_spacing_m: 7.5
  human_parameters: vissim  # Vissim's W99 defaults (CONTROLLERS.md); or sumo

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
  dir: runs/peachtree-2lane
  fcd: true
  tripinfo: true
  trajectories: true
  plot: true
