# Robustness (issue 15) on the grid of table_2_2.yaml: the largest push each gait takes.
# Thesis-matching tuning (configs/thesis_match.yaml: preview_R 3e-3).
# `zmpjax bounds --level 0.99`: its Table 2.2 at "every push up to 0.99 survives" (1 ms step).
# Quick (coarser) variant of ../table_2_2.yaml for zmpjax reproduce --quick.
# Thesis Table 2.2: the full grid of walking variables (z_c 0.5-0.9 m,
# step size up to 0.5 m, step time from 0.4 s, double support 10-90 %).
name: table_2_2_quick_robustness_thesis
scenario: cart_walking_robustness
config: ../../configs/thesis_match.yaml
# Coarser than the quick binary grid (144 of its 420 gaits) and at a 1 % resolution
# (robustness_tol, robustness_rel_tol 0.01; the full sweep: 0.002 and 0.5 %): the
# robustness scenarios run at a 1 ms step, where the first failure is converged
# (issue 27), five times the samples of the binary test's 5 ms.
fixed: {robustness_tol: 0.01, robustness_rel_tol: 0.01}
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45, 0.5]}
  step_time: {values: [0.5, 1.0, 1.5]}
  double_support: {values: [0.1, 0.3, 0.5, 0.9]}
chunk: 64
