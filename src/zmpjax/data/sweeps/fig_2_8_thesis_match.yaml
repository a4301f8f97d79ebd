# Thesis-matching variant of fig_2_8.yaml (the chapter-2 report's): the same grid with base
# config thesis_match.yaml (atlas_cart.yaml with preview_R 3e-3, docs/thesis_match.md).
# Thesis Fig. 2.8: stability over double support x step time at d_S 0.3 m,
# CoM heights 0.5 and 0.9 m.
name: fig_2_8_thesis_match
scenario: cart_walking
config: ../configs/thesis_match.yaml
fixed: {step_size: 0.3}
grid:
  com_height: {values: [0.5, 0.9]}
  double_support: {linspace: [0.1, 0.9, 17]}
  step_time: {range: [0.4, 2.0, 0.2]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
