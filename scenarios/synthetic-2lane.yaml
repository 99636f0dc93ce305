# Two-lane synthetic corridor (issue 20): scenarios/synthetic.yaml with road.lanes: 2; everything else
# identical, so a run pairs with the one-lane route by seed. The string departs in the right lane
# (lane 0); humans change lanes with SUMO's LC2013 (traffic.lane_change, drawn per driver), the
# hosted AV/CAV keep their lane (controllers.lane_policy: keep). Matrices reach the same runs
# with the lanes axis (scenarios/matrix-lanes.yaml) on the one-lane file.
# Synthetic route (SCENARIOS.md): four signals, cycle 90 s = 46 green + 5 amber + 39 red.
# Positions relative to the start signal (s = 0). The start signal is red for the first 40 s so
# the string queues; the table's green onsets are relative to the start-green instant.
name: synthetic-2lane
seed: 1
step_ms: 100
max_duration_s: 600

road:
  lanes: 2                  # lanes per direction (one-lane file: 1)
  speed_limit_mps: 17.8
  network_start_m: -200     # 200 m of queue storage before the start signal
  stop_sign_m: 1500
  after_stop_m: 30

signal_time_base_s: 40      # green onsets below are relative to t = 40 s (start signal turns green)

start_signal: {id: start, position_m: 0, cycle_s: 130, green_s: 85, amber_s: 5, red_s: 40, green_onset_s: 0}

signals:
  - {id: s1, position_m: 300, cycle_s: 90, green_s: 46, amber_s: 5, red_s: 39, green_onset_s: 57}
  - {id: s2, position_m: 600, cycle_s: 90, green_s: 46, amber_s: 5, red_s: 39, green_onset_s: 47}
  - {id: s3, position_m: 900, cycle_s: 90, green_s: 46, amber_s: 5, red_s: 39, green_onset_s: 73}
  - {id: s4, position_m: 1200, cycle_s: 90, green_s: 46, amber_s: 5, red_s: 39, green_onset_s: 59}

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
  dir: runs/synthetic-2lane
  fcd: true
  tripinfo: true
  trajectories: true
  plot: true
