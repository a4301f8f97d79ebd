# How much stepping buys (issue 32), the stepping half of quick/table_2_2_stepping.yaml:
# one capture step (max_steps 1, the foot on the capture point clipped to 0.4 m, landing
# at the earliest 0.3 s after lift-off; zmpjax.control.stepping) over the 24 gaits of
# quick/table_2_2_robustness.yaml at the binary test's 5 ms step and a 1 % resolution.
# The fixed-foothold half: quick/table_2_2_stepping_m0.yaml.
# Quick (coarser) variant of ../table_2_2_stepping_m1.yaml for zmpjax reproduce --quick.
name: table_2_2_quick_stepping_m1
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {max_steps: 1, robustness_tol: 0.01, robustness_rel_tol: 0.01, sim_substeps: 1,
        max_step_length: 0.4, min_step_time: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  step_size: {values: [0.2, 0.45]}
  step_time: {values: [0.5, 1.0, 1.5]}
  double_support: {values: [0.1, 0.5]}
chunk: 8   # one step time per chunk: the walks of a batch end together (zmpjax.sweep.grid)
