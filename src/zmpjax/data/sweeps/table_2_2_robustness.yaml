# Robustness (issue 15) on the grid of table_2_2.yaml: the largest push each gait takes.
# `zmpjax bounds --level 0.99`: its Table 2.2 at "every push up to 0.99 survives" (1 ms step).
# Thesis Table 2.2: the full grid of walking variables (z_c 0.5-0.9 m,
# step size up to 0.5 m, step time from 0.4 s, double support 10-90 %).
name: table_2_2_robustness
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
grid:
  com_height: {linspace: [0.5, 0.9, 5]}
  step_size: {range: [0.1, 0.5, 0.05]}
  step_time: {range: [0.4, 2.0, 0.1]}
  double_support: {linspace: [0.1, 0.9, 9]}
chunk: 64
