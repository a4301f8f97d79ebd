# Tiny variant of ../quick/frontal_map.yaml for zmpjax reproduce --tiny (tests, CI): two
# step widths and step times, two-step walks pushed every 0.1 s. A check that the pipeline
# runs, seconds a sweep; its numbers are not the thesis's.
name: frontal_map_tiny
scenario: cart_walking_3d
config: ../../configs/atlas_cart.yaml
fixed: {double_support: 0.5, n_steps: 2, settle_time: 2.0, impulse_every: 0.1}
grid:  # axes in alphabetical order (the order of the report's tiny grids before)
  com_height: {values: [0.8]}
  preview_R: {values: [1.0e-6, 3.0e-3]}
  step_time: {values: [0.4, 1.2]}
  step_width: {values: [0.14, 0.3]}
chunk: 64
