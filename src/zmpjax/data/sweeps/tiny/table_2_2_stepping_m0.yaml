# Tiny variant of ../quick/table_2_2_stepping_m0.yaml for zmpjax reproduce --tiny (tests,
# CI): max_steps 0 over the grid of tiny/table_2_2_robustness.yaml, one-step walks at a
# 5 ms step. The same sweep as tiny/table_2_2_robustness.yaml (scenario, resolved
# constants, grid: zmpjax.analysis.report.pipeline.sweep_key; its preview_R is the
# default, the step limits here are the defaults), so a report with both parts runs it
# once. A check that the pipeline runs; its numbers are not the thesis's.
name: table_2_2_stepping_tiny_m0
scenario: cart_walking_robustness
config: ../../configs/atlas_cart.yaml
fixed: {max_steps: 0, impulse_every: 0.1, max_step_length: 0.4, min_step_time: 0.3, n_steps: 1,
        robustness_rel_tol: 0.01, robustness_tol: 0.01, settle_time: 1.5, sim_substeps: 1}
grid:  # the axes in the order of tiny/table_2_2_robustness.yaml
  com_height: {values: [0.5, 0.9]}
  double_support: {values: [0.2, 0.5]}
  step_size: {values: [0.2, 0.4]}
  step_time: {values: [0.6, 1.0]}
chunk: 8
