# Thesis-match study: combine preview_R 3e-3 (the Fig. 2.8 match of
# c_R_fine) with the thesis's symmetric LQR basin and impulse_scale 1.0,
# on the Fig. 2.8-like grid (d_S 0.3 m, T_S 0.5/1.0 s).
name: c_R3e-3_combo
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {step_size: 0.3, preview_R: 3.0e-3}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.1, 0.9, 9]}
  step_time: {values: [0.5, 1.0]}
  lqr_basin: {values: [region, symmetric]}
  impulse_scale: {values: [0.99, 1.0]}
