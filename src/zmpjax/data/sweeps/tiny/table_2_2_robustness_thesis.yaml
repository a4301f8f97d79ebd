# Tiny variant of ../quick/table_2_2_robustness_thesis.yaml (thesis-matching preview R
# 3e-3) for zmpjax reproduce --tiny (tests, CI):
# two values an axis, one-step walks at the binary test's 5 ms step (sim_substeps 1; the
# 1 ms default converges the first failure, issue 27). A check that the pipeline runs,
# seconds a sweep; its numbers are not the thesis's.
name: table_2_2_robustness_thesis_tiny
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed:
  robustness_tol: 0.01
  robustness_rel_tol: 0.01
  n_steps: 1
  settle_time: 1.5
  impulse_every: 0.1
  sim_substeps: 1
  preview_R: 3.0e-3
grid:  # axes in alphabetical order (the order of the report's tiny grids before)
  com_height: {values: [0.5, 0.9]}
  double_support: {values: [0.2, 0.5]}
  step_size: {values: [0.2, 0.4]}
  step_time: {values: [0.6, 1.0]}
chunk: 8
