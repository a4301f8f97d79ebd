# Quick (coarser) variant of ../frontal_map.yaml for zmpjax reproduce --quick:
# both planes' walking push tests over step width x step time at z_c 0.8 m,
# standard (R 1e-6) and thesis-matching (R 3e-3) preview tuning, f_DS 0.5.
name: frontal_map_quick
scenario: cart_walking_3d
config: ../../configs/atlas_cart.yaml
fixed: {double_support: 0.5}
grid:
  preview_R: {values: [1.0e-6, 3.0e-3]}
  com_height: {values: [0.8]}
  step_width: {values: [0.14, 0.18, 0.22, 0.30, 0.40]}
  step_time: {values: [0.4, 0.5, 0.6, 0.8, 1.2, 2.0]}
chunk: 64
