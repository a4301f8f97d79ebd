# Robustness (issue 15) on the grid of table_2_2.yaml: the largest push each gait takes.
# Thesis-matching tuning (configs/thesis_match.yaml: preview_R 3e-3).
# `zmpjax bounds --level 0.99`: its Table 2.2 at "every push up to 0.99 survives" (1 ms step).
# Quick (coarser) variant of ../table_2_2.yaml for zmpjax reproduce --quick.
# Thesis Table 2.2: the full grid of walking variables (z_c 0.5-0.9 m,
# step size up to 0.5 m, step time from 0.4 s, double support 10-90 %).
name: table_2_2_quick_robustness_thesis
scenario: cart_walking_robustness
config: ../../configs/thesis_match.yaml
# Coarser than the quick binary grid (24 of its 420 gaits: the corners of z_c and d_S,
# three step times, short and half double support) and at a 1 % resolution
# (robustness_tol, robustness_rel_tol 0.01; the full sweep: 0.002 and 0.5 %): the
# robustness scenarios run at a 1 ms step, where the first failure is converged
# (issue 27), five times the samples of the binary test's 5 ms, and search ~15 push
# sizes per slot (a scan from 0, then bisection): ~2.5 CPU-s per gait (81 gaits took
# 305 s of the quick report's wall clock, 2026-12-22). The full grid: ../table_2_2_robustness*.yaml.
fixed: {robustness_tol: 0.01, robustness_rel_tol: 0.01}
grid:
  com_height: {values: [0.5, 0.9]}
  step_size: {values: [0.2, 0.45]}
  step_time: {values: [0.5, 1.0, 1.5]}
  double_support: {values: [0.1, 0.5]}
chunk: 8   # one step time per chunk: the walks of a batch end together (zmpjax.sweep.grid)
