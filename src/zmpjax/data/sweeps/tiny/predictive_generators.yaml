# Tiny variant of ../quick/predictive_generators.yaml for zmpjax reproduce --tiny (tests,
# CI): two configurations (x its tunings), short patterns. A check that the pipeline
# runs, seconds a sweep; its numbers are not the paper's.
chunk: 8
config: ../../configs/atlas_cart.yaml
fixed: {accel_step_time: 1.5, impulse_every: 0.1, n_steps: 2, predictive_R: 0.001, predictive_horizon: 1.6,
  preview_R: 0.001, preview_T: 0.05, settle_time: 2.0, sim_substeps: 10, step_time: 1.0, stop_step_time: 1.5,
  zmp_bound_margin: 0.02}
grid:
  double_support:
    values: [0.2, 0.6]
  generator:
    values: [preview, predictive, predictive_constrained]
  step_size:
    values: [0.4]
name: predictive_generators_tiny
scenario: cart_walking
