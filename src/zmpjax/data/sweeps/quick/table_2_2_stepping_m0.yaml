# How much stepping buys (issue 32), the fixed-foothold half of
# quick/table_2_2_stepping.yaml: max_steps 0 (today's walk; the step limits are inert)
# over the 24 gaits of quick/table_2_2_robustness.yaml at the binary test's 5 ms step
# (the 1 ms default converges the first failure; 5 ms overstates it by up to 2 %,
# issue 27, on both maps alike) and a 1 % resolution. Not the robustness part's dataset:
# that one runs at 1 ms. The stepping half: quick/table_2_2_stepping_m1.yaml.
# Quick (coarser) variant of ../table_2_2_stepping_m0.yaml for zmpjax reproduce --quick.
name: table_2_2_quick_stepping_m0
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {max_steps: 0, robustness_tol: 0.01, robustness_rel_tol: 0.01, sim_substeps: 1,
        max_step_length: 0.4, min_step_time: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  step_size: {values: [0.2, 0.45]}
  step_time: {values: [0.5, 1.0, 1.5]}
  double_support: {values: [0.1, 0.5]}
chunk: 8   # one step time per chunk: the walks of a batch end together (zmpjax.sweep.grid)
