# Quick (coarser) variant of ../generator_comparison.yaml for zmpjax reproduce --quick:
# every registered cart generator on 6 gaits (z_c 0.8 m, T_S 1 s; d_S x f_DS), the
# robustness search at a 1 % resolution (the full sweep: 0.002 and 0.5 %), 1 ms step.
# Cost: one compile per generator (the generator is static), ~20 CPU-s each on the
# 2-core CI machine; see the report part's text for the measured cost of this file.
name: generator_comparison_quick
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed:
  preview_T: 0.05
  sim_substeps: 50
  predictive_horizon: 1.6
  zmp_bound_margin: 0.02
  com_height: 0.8
  step_time: 1.0
  robustness_tol: 0.01
  robustness_rel_tol: 0.01
grid:
  generator: {values: [preview, predictive, predictive_constrained, dcm, linear_mpc]}
  step_size: {values: [0.2, 0.4]}
  double_support: {values: [0.2, 0.5, 0.8]}
chunk: 6  # one generator per chunk: its execution seconds are the manifest's chunk seconds
