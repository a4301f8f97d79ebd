# Beyond the thesis: the second paper's predictive ZMP generator (analytic, its eq. 10;
# ZMP-limited QP, its eq. 12) against Kajita's preview control, same gait, same push test.
# All three run on a 0.05 s generator grid (the QP generator solves one 32-variable QP per
# sample: ~2 ms each here, benchmarks/RESULTS.md) with the usual 5 ms simulation step.
# Tuning axis: tight (R 1e-6, Kajita's default) and loose (R 1e-3: the plans overshoot).
name: predictive_generators
scenario: cart_walking
config: ../configs/atlas_cart.yaml
fixed:
  preview_T: 0.05
  sim_substeps: 10
  step_time: 1.0
  predictive_horizon: 1.6
  zmp_bound_margin: 0.02
grid:
  generator: {values: [preview, predictive, predictive_constrained]}
  double_support: {linspace: [0.2, 0.8, 7]}
  step_size: {values: [0.1, 0.2, 0.3, 0.4, 0.5]}
zip:
  - {preview_R: [1.0e-6, 1.0e-3], predictive_R: [1.0e-6, 1.0e-3]}
chunk: 16
