# Convergence study of issue 27: the robustness (first failure from below) of the
# issue's 108 gaits at the thesis-matching tuning (preview_R 3e-3, symmetric LQR basin,
# 4 regular steps), run with `--set sim_substeps=N` for N = 1 (5 ms), 5 (1 ms),
# 20 (0.25 ms); benchmarks/converge.py compares the datasets.
name: converge_robustness
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {preview_R: 0.003, lqr_basin: symmetric, n_steps: 4}
grid:
  com_height: {values: [0.5, 0.7, 0.9]}
  step_size: {values: [0.2, 0.3, 0.45]}
  step_time: {values: [0.5, 0.75, 1.0]}
  double_support: {values: [0.2, 0.3, 0.5, 0.8]}
chunk: 36
