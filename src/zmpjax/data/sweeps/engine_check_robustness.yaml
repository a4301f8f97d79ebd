# Robustness (issue 15) of the engine-check grid (sweeps/engine_check.yaml, same
# axes), at the binary test's simulation step (5 ms, not the robustness scenarios'
# 1 ms default) so the two compare run for run: every push up to impulse_scale
# surviving implies the binary verdict (tests/test_robustness.py, row by row).
name: engine_check_robustness
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed:
  n_steps: 1
  accel_step_time: 0.0
  stop_step_time: 0.0
  settle_time: 1.0
  impulse_every: 0.1
  sim_substeps: 1
grid:
  com_height: {linspace: [0.6, 1.0, 5]}
  step_size: {values: [0.1, 0.2, 0.3, 0.4]}
  step_time: {range: [0.6, 1.0, 0.2]}
  double_support: {linspace: [0.2, 0.7, 6]}
  zmp_limit_region: {values: [support, desired, stance]}
zip:
  - {impulse_scale: [0.5, 0.99], safety_margin: [0.0, 0.02]}
chunk: 64
