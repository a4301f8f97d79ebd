# Thesis-match study: the thesis's symmetric LQR basin with a smaller
# preview_R (1e-3), on the Fig. 2.8-like grid (d_S 0.3 m, T_S 0.5/1.0 s).
name: c_sym_R1e-3
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {step_size: 0.3, preview_R: 1.0e-3, lqr_basin: symmetric}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.1, 0.9, 9]}
  step_time: {values: [0.5, 1.0]}
