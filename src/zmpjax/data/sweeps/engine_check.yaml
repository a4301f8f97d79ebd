# Engine check (issue 3): 2,160 cart_walking configurations that run in well
# under a minute on 2 CPU cores with one compilation. A short walk (one regular
# step, no acceleration/stopping steps, 1 s settle, a push every 0.1 s) keeps
# each configuration cheap; the grid still crosses every axis kind the engine
# handles: linspace, values, range and a zip group, plus a category axis.
name: engine_check
scenario: cart_walking
config: ../configs/atlas_cart.yaml
fixed:
  n_steps: 1
  accel_step_time: 0.0
  stop_step_time: 0.0
  settle_time: 1.0
  impulse_every: 0.1
grid:
  com_height: {linspace: [0.6, 1.0, 5]}
  step_size: {values: [0.1, 0.2, 0.3, 0.4]}
  step_time: {range: [0.6, 1.0, 0.2]}
  double_support: {linspace: [0.2, 0.7, 6]}
  zmp_limit_region: {values: [support, desired, stance]}
zip:
  - {impulse_scale: [0.5, 0.99], safety_margin: [0.0, 0.02]}
chunk: 256
