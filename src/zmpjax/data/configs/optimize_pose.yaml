# zmpjax optimize-pose: differentiable optimisation of the four-link standing pose
# (thesis outlook §4.2; docs/pose_optimisation.md). Every key is optional (defaults shown).
controllers: [mfc, atr]          # controllers holding the pose (exact verification per controller)
com_heights: [0.6, 0.7, 0.8]     # CoM height y_c [m], 0.55-0.85; the CoM x is the RoT centre 0.07 m
surrogate:                       # smooth robustness surrogate per controller: linear | rollout | capture
  mfc: linear                    # linearised MFC ZMP response (rank correlation 0.99 with exact)
  atr: capture                   # lumped-pendulum capture bound (rank correlation 0.998 with exact)
n_starts: 4                      # starting poses per height: the energy-optimised one + random admissible
seed: 0
n_iter: 400                      # Adam iterations
learning_rate: 0.03              # Adam step [rad]
penalty_weight: 1000.0           # weight of the squared-hinge joint-limit penalty [1/rad^2]
rollout_impulse: 5.0             # reference impulse of the 'rollout' surrogate [kg m/s]
joint_limits:                    # relative angles [rad]: ankle, knee, hip, shoulder (arms hang at pi)
  lower: [-0.8, 0.0, -2.1, 2.0915926535897933]
  upper: [1.0, 2.36, 0.52, 6.283185307179586]
verify:                          # exact largest admissible impulse by bisection (both directions)
  impulse_max: {mfc: 40.0, atr: 100.0}   # upper end of the bisection [kg m/s]
  resolution: 0.02               # [kg m/s]
  sim_time: 2.0                  # simulated time after the push [s]
correlation:                     # surrogate vs exact over random admissible poses (Spearman rho)
  n_poses: 24
  com_height: 0.7
  surrogates: [linear, rollout, capture]
