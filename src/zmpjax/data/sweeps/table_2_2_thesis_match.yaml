# Thesis-matching variant of table_2_2.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Thesis Table 2.2: the full grid of walking variables (z_c 0.5-0.9 m,
# step size up to 0.5 m, step time from 0.4 s, double support 10-90 %).
name: table_2_2_thesis_match
scenario: cart_walking
config: ../configs/thesis_match.yaml
grid:
  com_height: {linspace: [0.5, 0.9, 5]}
  step_size: {range: [0.1, 0.5, 0.05]}
  step_time: {range: [0.4, 2.0, 0.1]}
  double_support: {linspace: [0.1, 0.9, 9]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
