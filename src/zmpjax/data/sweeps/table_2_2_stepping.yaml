# How much stepping buys (issue 32): robustness with fixed footholds (max_steps 0,
# today's walk) and with one capture step (max_steps 1, the foot on the capture point
# clipped to 0.4 m, landing at the earliest 0.3 s after lift-off; zmpjax.control.stepping)
# over the 420 gaits of the quick binary Table 2.2 grid (quick/table_2_2.yaml), at the
# robustness scenarios' 1 ms step and 1 % resolution. Robustness in units of the worst
# single-support push m w r. Costly: a stepping map runs ~7x the fixed one
# (benchmarks/RESULTS.md row 28); the quick tier is quick/table_2_2_stepping.yaml.
# `zmpjax design` reads both maps from this file; the report's part "how much stepping
# buys" runs them as two datasets, table_2_2_stepping_m0.yaml and _m1.yaml (the same gaits).
name: table_2_2_stepping
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed: {robustness_tol: 0.01, robustness_rel_tol: 0.01, max_step_length: 0.4,
        min_step_time: 0.3}
grid:
  max_steps: {values: [0, 1]}   # static: one compiled program per value
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
  double_support: {values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.8, 0.9]}
chunk: 64
