# Thesis-match study (SPEC §2.4a, issue 4 item 5): one-factor screen of
# preview_T on a Fig. 2.8-like grid (d_S 0.3 m; z_c 0.5/0.9 m;
# f_DS 0.2-0.9; T_S 0.5/1.0/1.5 s). Everything else at the defaults. f_DS 0.1 is left
# out: at T_S 0.5 s its 0.05 s double support is under the 4 samples of preview_T 0.02 s
# that the push test requires (found by tests/test_sweep_files.py).
name: s_T
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed: {step_size: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.2, 0.9, 8]}
  step_time: {values: [0.5, 1.0, 1.5]}
zip:
  - {preview_T: [0.005, 0.01, 0.02], sim_substeps: [1, 2, 4]}  # the 5 ms simulation step kept
