# Quick (coarser) variant of ../fig_2_8.yaml for zmpjax reproduce --quick.
# Thesis Fig. 2.8: stability over double support x step time at d_S 0.3 m,
# CoM heights 0.5 and 0.9 m.
name: fig_2_8_quick
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {step_size: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.1, 0.9, 9]}
  step_time: {values: [0.5, 1.0, 1.5]}
chunk: 54
