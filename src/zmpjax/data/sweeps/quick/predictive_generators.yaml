# Quick (coarser) variant of ../predictive_generators.yaml for zmpjax reproduce --quick:
# the loose tuning only (R 1e-3, where the generators differ), 4 x 2 gaits per generator.
name: predictive_generators_quick
scenario: cart_walking
config: ../../configs/atlas_cart.yaml
fixed:
  preview_T: 0.05
  sim_substeps: 10
  step_time: 1.0
  predictive_horizon: 1.6
  zmp_bound_margin: 0.02
  preview_R: 1.0e-3
  predictive_R: 1.0e-3
grid:
  generator: {values: [preview, predictive, predictive_constrained]}
  double_support: {values: [0.2, 0.4, 0.6, 0.8]}
  step_size: {values: [0.2, 0.4]}
chunk: 8
