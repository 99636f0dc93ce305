# The paper's experiment matrix (SCENARIOS.md): route x downstream traffic x ego controller x V2I
# range x seed. Combinations where the range changes nothing (HV or AV ego behind all-human traffic)
# run once. Run with: ecovil sweep scenarios/matrix.yaml --jobs 2
# 1120 runs (2 routes x 5 seeds x 112; 670 before cav-fuel and partial-fuel, 220 before cav-q,
# partial-q and glosa).
name: matrix
routes:                       # name -> scenario file (relative to this file)
  synthetic: synthetic.yaml
  peachtree: peachtree.yaml
traffic:                      # name -> virtual vehicles that are automated (AV at range 0, CAV above)
  none: []
  partial: [1, 11]
  partial-q: {vehicles: [1, 11], controller: cav-q}   # the same vehicles as queue-aware CAVs
  partial-fuel: {vehicles: [1, 11], controller: cav-fuel}  # ... as fuel-aware CAVs (issue 22)
ego_controllers: [hv, av, cav, cav-q, cav-fuel, glosa]  # glosa: W99 + SUMO device.glosa, range = V2I range
v2i_ranges_m: [0, 150, 300, 600, 1200]
seeds: [1, 2, 3, 4, 5]
plot_seeds: [1]               # these runs also draw their time-space diagram
# compact (the default): fcd.xml.gz in the runs outside plot_seeds, trajectories.csv / plans.csv (which
# the figures read) instead in the runs of plot_seeds (summary.json, config.json, tripinfo.xml stay:
# the tables, the report, --list and resume need nothing else); full: the route scenarios. Measured:
# see docs/experiment-matrix.md "Outputs and their size".
outputs: compact
output_dir: runs/matrix
