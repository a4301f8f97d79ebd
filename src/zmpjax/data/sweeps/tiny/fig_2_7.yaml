# Tiny variant of ../quick/fig_2_7.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/atlas_cart.yaml
fixed: {accel_step_time: 1.5, double_support: 0.5, impulse_every: 0.25, n_steps: 1, settle_time: 1.5}
grid:
  com_height:
    values: [0.5, 0.9]
  step_size:
    values: [0.1, 0.2]
  step_time:
    values: [0.4, 0.5]
name: fig_2_7_tiny
scenario: cart_walking
