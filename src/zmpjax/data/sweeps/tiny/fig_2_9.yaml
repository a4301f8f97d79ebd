# Tiny variant of ../quick/fig_2_9.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/atlas_cart.yaml
fixed: {com_height: 0.5, double_support: 0.5, impulse_every: 0.25, n_steps: 1, settle_time: 1.5,
  step_size: 0.3}
grid:
  step_time:
    values: [1.0]
name: fig_2_9_tiny
scenario: cart_walking
zip:
- accel_step_time: [2.5, 0.0]
  stop_step_time: [2.5, 0.0]
