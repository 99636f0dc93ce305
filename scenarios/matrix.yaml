# The paper's experiment matrix (SCENARIOS.md): route x downstream traffic x ego controller x V2I
# range x seed. Combinations where the range changes nothing (HV or AV ego behind all-human traffic)
# run once. Run with: ecovil sweep scenarios/matrix.yaml --jobs 2
name: matrix
routes:                       # name -> scenario file (relative to this file)
  synthetic: synthetic.yaml
  peachtree: peachtree.yaml
traffic:                      # name -> virtual vehicles that are automated (AV at range 0, CAV above)
  none: []
  partial: [1, 11]
ego_controllers: [hv, av, cav, glosa]  # glosa: W99 + SUMO device.glosa, range = V2I range
v2i_ranges_m: [0, 150, 300, 600, 1200]
seeds: [1, 2, 3, 4, 5]
plot_seeds: [1]               # these runs also draw their time-space diagram
output_dir: runs/matrix
