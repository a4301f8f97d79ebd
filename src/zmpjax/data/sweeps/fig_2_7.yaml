# Thesis Fig. 2.7: stability over step time x step size at f_DS 0.5,
# CoM heights 0.5 and 0.9 m.
name: fig_2_7
scenario: cart_walking
config: ../configs/atlas_cart.yaml
fixed: {double_support: 0.5}
grid:
  com_height: {values: [0.5, 0.9]}
  step_size: {linspace: [0.05, 0.5, 10]}
  step_time: {range: [0.4, 2.0, 0.1]}
chunk: 64   # ~1 MB of per-run state per core: stays in cache (benchmarks/RESULTS.md)
