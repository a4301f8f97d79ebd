# Quick (coarser) variant of ../fig_2_7.yaml for zmpjax reproduce --quick.
# Thesis Fig. 2.7: stability over step time x step size at f_DS 0.5,
# CoM heights 0.5 and 0.9 m.
name: fig_2_7_quick
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {double_support: 0.5}
grid:
  com_height: {values: [0.5, 0.9]}
  step_size: {values: [0.1, 0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
chunk: 50
