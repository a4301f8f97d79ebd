# Thesis-matching variant of table_2_2.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Quick (coarser) variant of ../table_2_2.yaml for zmpjax reproduce --quick.
# Thesis Table 2.2: the full grid of walking variables (z_c 0.5-0.9 m,
# step size up to 0.5 m, step time from 0.4 s, double support 10-90 %).
name: table_2_2_quick_thesis_match
scenario: cart_walking
config: ../../configs/thesis_match.yaml
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.4, 0.5, 0.75, 1.0, 1.5]}
  double_support: {values: [0.1, 0.2, 0.3, 0.4, 0.5, 0.8, 0.9]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
