# The pose-optimisation part of `zmpjax reproduce --tiny` (tests, CI): one controller and
# height, two starts, a short run (keys not given take their defaults, which are
# optimize_pose.yaml's values).
controllers: [mfc]
com_heights: [0.7]
n_starts: 2
n_iter: 60
verify:
  resolution: 0.05               # [kg m/s]
correlation:
  n_poses: 6
  surrogates: [linear]
