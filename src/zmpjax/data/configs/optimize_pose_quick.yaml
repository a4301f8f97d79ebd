# The pose-optimisation part of `zmpjax reproduce --quick` (analysis/report/pose.py): the
# run of optimize_pose.yaml with fewer starts and iterations, a coarser exact verification
# and two surrogates in the correlation check (keys not given take their defaults,
# which are optimize_pose.yaml's values).
n_starts: 3
n_iter: 250
verify:
  resolution: 0.05               # [kg m/s]
correlation:
  n_poses: 20
  surrogates: [linear, capture]
