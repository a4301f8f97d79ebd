# How much stepping buys (issue 32): the quick Table 2.2 robustness grid with fixed
# footholds (max_steps 0, today's walk) and with one capture step (max_steps 1, the foot
# on the capture point clipped to 0.4 m, landing at the earliest 0.3 s after lift-off;
# zmpjax.control.stepping), in units of the worst single-support push m w r.
# Quick (coarser) variant of ../table_2_2_stepping.yaml for zmpjax reproduce --quick:
# the 24 gaits of quick/table_2_2_robustness.yaml at the binary test's 5 ms step (the
# 1 ms default converges the first failure; 5 ms overstates it by up to 2 %, issue 27,
# on both maps alike) and a 1 % resolution, so that the pair of maps costs ~1 CPU-min.
# `zmpjax design` reads both maps from this file; the report's part "how much stepping
# buys" runs them as two datasets, quick/table_2_2_stepping_m0.yaml and _m1.yaml.
name: table_2_2_quick_stepping
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {robustness_tol: 0.01, robustness_rel_tol: 0.01, sim_substeps: 1,
        max_step_length: 0.4, min_step_time: 0.3}
grid:
  max_steps: {values: [0, 1]}   # static: one compiled program per value
  com_height: {values: [0.5, 0.9]}
  step_size: {values: [0.2, 0.45]}
  step_time: {values: [0.5, 1.0, 1.5]}
  double_support: {values: [0.1, 0.5]}
chunk: 8   # one step time per chunk: the walks of a batch end together (zmpjax.sweep.grid)
