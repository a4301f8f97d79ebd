# How much stepping buys (issue 32), the stepping half: the gaits of
# table_2_2_stepping.yaml with one capture step (max_steps 1, the foot on the capture
# point clipped to 0.4 m, landing at the earliest 0.3 s after lift-off;
# zmpjax.control.stepping) at the robustness scenarios' 1 ms step and 1 % resolution,
# robustness in units of the worst single-support push m w r. Costly: a stepping map
# runs ~6x the fixed one (benchmarks/RESULTS.md row 28). Its fixed-foothold half is
# table_2_2_stepping_m0.yaml; the quick tier is quick/table_2_2_stepping_m1.yaml.
name: table_2_2_stepping_m1
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed: {max_steps: 1, robustness_tol: 0.01, robustness_rel_tol: 0.01, max_step_length: 0.4,
        min_step_time: 0.3}
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
  double_support: {values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.8, 0.9]}
chunk: 64
