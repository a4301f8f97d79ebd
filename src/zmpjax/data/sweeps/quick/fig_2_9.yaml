# Quick (coarser) variant of ../fig_2_9.yaml for zmpjax reproduce --quick.
# Thesis Fig. 2.9: with and without acceleration/stopping steps
# (z_c 0.5 m, f_DS 0.5, d_S 0.3 m), over step time.
name: fig_2_9_quick
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {com_height: 0.5, double_support: 0.5, step_size: 0.3}
grid:
  step_time: {values: [1.0]}
zip:
  - {accel_step_time: [2.5, 0.0], stop_step_time: [2.5, 0.0]}
chunk: 2
