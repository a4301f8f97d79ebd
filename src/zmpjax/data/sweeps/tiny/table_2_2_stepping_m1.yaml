# Tiny variant of ../quick/table_2_2_stepping_m1.yaml for zmpjax reproduce --tiny (tests,
# CI): one capture step (max_steps 1) over the grid of tiny/table_2_2_robustness.yaml,
# one-step walks at a 5 ms step. A check that the pipeline runs; its numbers are not the
# thesis's.
name: table_2_2_stepping_tiny_m1
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {max_steps: 1, impulse_every: 0.1, max_step_length: 0.4, min_step_time: 0.3, n_steps: 1,
        robustness_rel_tol: 0.01, robustness_tol: 0.01, settle_time: 1.5, sim_substeps: 1}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {values: [0.2, 0.5]}
  step_size: {values: [0.2, 0.4]}
  step_time: {values: [0.6, 1.0]}
chunk: 8
