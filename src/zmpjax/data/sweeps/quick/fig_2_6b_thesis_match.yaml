# Thesis-matching variant of fig_2_6b.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Quick (coarser) variant of ../fig_2_6b.yaml for zmpjax reproduce --quick.
# Thesis Fig. 2.6b: LQR margin needed vs double support (z_c 0.8 m,
# d_S 0.3 m, T_S 1 s, acceleration/stopping steps included).
name: fig_2_6b_quick_thesis_match
scenario: cart_walking
config: ../../configs/thesis_match.yaml
fixed: {com_height: 0.8, step_size: 0.3, step_time: 1.0}
grid:
  double_support: {linspace: [0.1, 0.9, 9]}
  lqr_margin: {values: [0.0, 0.1, 0.2, 0.3]}
chunk: 36
