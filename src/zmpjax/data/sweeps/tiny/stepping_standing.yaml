# Tiny variant of ../quick/stepping_standing.yaml for zmpjax reproduce --tiny (tests, CI):
# N = 1 only. A check that the pipeline runs; its numbers are not the thesis's.
chunk: 4
config: ../../configs/atlas_cart.yaml
fixed: {accel_step_time: 0.0, n_steps: 0, robustness_tol: 0.001, settle_time: 3.0, stop_step_time: 0.0}
grid:
  max_steps:
    values: [1]
name: stepping_standing_tiny
scenario: cart_walking_robustness
zip:
- com_height: [0.8, 0.5, 0.9]
  max_step_length: [0.4, 0.25, 0.6]
  min_step_time: [0.3, 0.5, 0.2]
