# Thesis-matching variant of table_2_2.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Tiny variant of ../quick/table_2_2.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/thesis_match.yaml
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
name: table_2_2_tiny_thesis_match
scenario: cart_walking
