# Thesis-match study (SPEC §2.4a, issue 4 item 5): one-factor screen of
# zmp_limit_region on a Fig. 2.8-like grid (d_S 0.3 m; z_c 0.5/0.9 m;
# f_DS 0.1-0.9; T_S 0.5/1.0/1.5 s). Everything else at the defaults.
name: s_region
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {step_size: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.1, 0.9, 9]}
  step_time: {values: [0.5, 1.0, 1.5]}
  zmp_limit_region: {values: [support, desired, stance]}
