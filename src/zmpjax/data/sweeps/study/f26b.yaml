# Thesis-match study, Fig. 2.6b: LQR margin needed vs double support
# (z_c 0.8 m, d_S 0.3 m, T_S 1 s, acceleration/stopping steps included)
# for Kajita's tuning (preview_R 1e-6) and the thesis-matching 3e-3.
name: f26b
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {com_height: 0.8, step_size: 0.3, step_time: 1.0}
grid:
  preview_R: {values: [1.0e-6, 3.0e-3]}
  double_support: {linspace: [0.1, 0.9, 9]}
  lqr_margin: {values: [0.0, 0.1, 0.2, 0.3, 0.4]}
