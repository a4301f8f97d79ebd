# Issue 28's "verdicts converged in the simulation step": the five built-in generators
# on 6 gaits of the quick Table 2.2 grid (double support >= 0.2 s, the QP generators'
# 50 ms grid), robustness (first failure from below) and its stable verdict, run with
# `--set sim_substeps=N` (required: the scenario's default 5 would be a 10 ms step on
# this grid) for N = 10 (5 ms), 50 (1 ms), 64 (0.78 ms, the finest: sim_substeps <= 64,
# and the QP generators' N = 1.6 s / T <= 64 keeps T >= 25 ms, so no 0.25 ms). All on the 50 ms
# generator grid of sweeps/predictive_generators.yaml (QP horizon 1.6 s = 32 samples,
# zmp_bound_margin 2 cm), 4 regular steps.
# Measured 2026-12-25 (6d42f03's linear_mpc): stable identical for all 30 at 5, 1 and
# 0.78 ms (preview, predictive, predictive_constrained, dcm stable on all 6, linear_mpc on
# none: robustness 0.33-0.58); robustness vs 0.78 ms: 5 ms within 0.0050 (the thesis
# generators, 1.0050 vs 1.0000) and 0.0016 (linear_mpc), 1 ms within 2.1e-6, inside issue
# 27's 0.01.
# With `--set controller=lqr` (the comparison's second stabiliser), 2026-12-25: stable
# identical for all 30 at 5, 1 and 0.78 ms (none stable: robustness 0.67-0.85 for the four
# thesis/paper/DCM generators, 0-0.16 for linear_mpc); robustness vs 0.78 ms: 5 ms within
# 0.0168 (outside 0.01), 1 ms within 0.0016 (inside; the comparison's step).
name: converge_generators
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed:
  preview_T: 0.05
  predictive_horizon: 1.6
  zmp_bound_margin: 0.02
  n_steps: 4
grid:
  generator: {values: [preview, predictive, predictive_constrained, dcm, linear_mpc]}
zip:
  - com_height: [0.5, 0.7, 0.9, 0.7, 0.9, 0.5]
    step_size: [0.2, 0.3, 0.45, 0.45, 0.5, 0.3]
    step_time: [0.5, 0.75, 1.0, 1.5, 1.0, 1.0]
    double_support: [0.5, 0.3, 0.5, 0.2, 0.8, 0.2]
chunk: 6
