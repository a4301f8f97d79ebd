# How much stepping buys (issue 32), the fixed-foothold half: the gaits of
# table_2_2_stepping.yaml with max_steps 0 (today's walk; the step limits are inert) at
# the robustness scenarios' 1 ms step and 1 % resolution, robustness in units of the
# worst single-support push m w r. The report's part "how much stepping buys" reads this
# file and table_2_2_stepping_m1.yaml (max_steps 1) as two datasets, so that each map's
# run time is its own dataset's (manifest.json); `zmpjax design` reads the pair as one
# file, table_2_2_stepping.yaml. The quick tier is quick/table_2_2_stepping_m0.yaml.
name: table_2_2_stepping_m0
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed: {max_steps: 0, robustness_tol: 0.01, robustness_rel_tol: 0.01, max_step_length: 0.4,
        min_step_time: 0.3}
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
  double_support: {values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.8, 0.9]}
chunk: 64
