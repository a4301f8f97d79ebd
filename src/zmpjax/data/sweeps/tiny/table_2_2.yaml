# Tiny variant of ../quick/table_2_2.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/atlas_cart.yaml
fixed: {accel_step_time: 1.5, impulse_every: 0.25, n_steps: 1, settle_time: 1.5}
grid:
  com_height:
    values: [0.5, 0.7]
  double_support:
    values: [0.3, 0.5]
  step_size:
    values: [0.2, 0.3]
  step_time:
    values: [0.4, 0.5]
name: table_2_2_tiny
scenario: cart_walking
