# Thesis Fig. 2.6b: LQR margin needed vs double support (z_c 0.8 m,
# d_S 0.3 m, T_S 1 s, acceleration/stopping steps included).
name: fig_2_6b
scenario: cart_walking
config: ../configs/atlas_cart.yaml
fixed: {com_height: 0.8, step_size: 0.3, step_time: 1.0}
grid:
  double_support: {linspace: [0.1, 0.9, 17]}
  lqr_margin: {linspace: [0.0, 0.5, 11]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
