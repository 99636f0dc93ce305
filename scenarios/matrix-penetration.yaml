# The penetration axis: fuel saving by V2I range x penetration (report section "The study's table").
# automated_share: the share of the 13 virtual vehicles that are automated (AV at range 0, CAV above),
# as traffic levels pen<share>; the ids are evenly spaced over the string and the same for every
# seed (0.1: 7; 0.3: 2 5 9 12; 0.5: 1 3 5 7 9 11 13; experiment::PenetrationIds), recorded per route
# in sweep.json and in each run's config.json.
# Run with: ecovil sweep scenarios/matrix-penetration.yaml --jobs 2
# 2 routes x (none: hv 5 + av 5 + cav 15; each of 3 shares: 3 egos x 3 ranges x 5 seeds) = 320 runs.
name: matrix-penetration
routes:
  synthetic: synthetic.yaml
  peachtree: peachtree.yaml
traffic:
  none: []
automated_share: [0.1, 0.3, 0.5]
ego_controllers: [hv, av, cav]
v2i_ranges_m: [0, 300, 1200]
seeds: [1, 2, 3, 4, 5]
plot_seeds: [1]
outputs: compact              # fcd.xml.gz, or trajectories/plans for plot_seeds (matrix.yaml)
output_dir: runs/matrix-penetration
