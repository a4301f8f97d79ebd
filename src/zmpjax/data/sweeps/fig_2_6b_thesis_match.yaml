# Thesis-matching variant of fig_2_6b.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Thesis Fig. 2.6b: LQR margin needed vs double support (z_c 0.8 m,
# d_S 0.3 m, T_S 1 s, acceleration/stopping steps included).
name: fig_2_6b_thesis_match
scenario: cart_walking
config: ../configs/thesis_match.yaml
fixed: {com_height: 0.8, step_size: 0.3, step_time: 1.0}
grid:
  double_support: {linspace: [0.1, 0.9, 17]}
  lqr_margin: {linspace: [0.0, 0.5, 11]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
