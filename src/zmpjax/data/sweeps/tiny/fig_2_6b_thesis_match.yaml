# Thesis-matching variant of fig_2_6b.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Tiny variant of ../quick/fig_2_6b.yaml for zmpjax reproduce --tiny (tests, CI): every axis
# cut to two values, one-step walks pushed every 0.25 s. A check that the pipeline runs,
# seconds a sweep; its verdicts mean nothing.
chunk: 8
config: ../../configs/thesis_match.yaml
fixed: {accel_step_time: 1.5, com_height: 0.8, impulse_every: 0.25, n_steps: 1, settle_time: 1.5,
  step_size: 0.3, step_time: 1.0}
grid:
  double_support:
    linspace: [0.1, 0.9, 2]
  lqr_margin:
    values: [0.0, 0.1]
name: fig_2_6b_tiny_thesis_match
scenario: cart_walking
