# Tiny variant of ../quick/generator_comparison.yaml for zmpjax reproduce --tiny (tests,
# CI): two generators (two compiles), two short walks each at a 5 ms step. A check that
# the pipeline runs, seconds a sweep; its numbers are not the thesis's.
chunk: 6
config: ../../configs/atlas_cart.yaml
fixed: {accel_step_time: 1.5, com_height: 0.8, impulse_every: 0.1, n_steps: 1, predictive_horizon: 1.6,
  preview_T: 0.05, robustness_rel_tol: 0.01, robustness_tol: 0.01, settle_time: 1.5,
  sim_substeps: 10, step_time: 1.0, stop_step_time: 1.5, zmp_bound_margin: 0.02}
grid:
  double_support:
    values: [0.3, 0.5]
  generator:
    values: [preview, dcm]
  step_size:
    values: [0.3]
name: generator_comparison_tiny
scenario: cart_walking_robustness
