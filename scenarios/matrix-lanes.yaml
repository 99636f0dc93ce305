# The lanes axis (issue 20): do humans who can overtake a (seemingly) slow CAV lose the benefit of
# driving behind it? Both routes on 1 and 2 lanes (road.lanes per run, `--set road.lanes=N` on the
# one-lane scenario files; scenarios/*-2lane.yaml are the same 2-lane corridors as files), HV ego,
# behind all-human traffic and behind 2 or 4 of the 13 virtual vehicles automated (penetration
# 0.15: ids 4 10; 0.3: ids 2 5 9 12; AV at range 0, CAV above). Report section "Overtaking": the
# followers' fuel saving and travel-time change against the all-human run on the same lane count
# and seed, the humans that overtook each CAV, and the verdict on two lanes.
# Run with: ecovil sweep scenarios/matrix-lanes.yaml --jobs 2
# 2 routes x 2 lane counts x (none: hv 5; each of 2 shares: 3 ranges x 5 seeds) = 140 runs.
name: matrix-lanes
routes:
  synthetic: synthetic.yaml
  peachtree: peachtree.yaml
lanes: [1, 2]
traffic:
  none: []
automated_share: [0.15, 0.3]
ego_controllers: [hv]
v2i_ranges_m: [0, 300, 1200]
seeds: [1, 2, 3, 4, 5]
plot_seeds: [1]
outputs: compact              # fcd.xml.gz, or trajectories/plans for plot_seeds (matrix.yaml)
output_dir: runs/matrix-lanes
