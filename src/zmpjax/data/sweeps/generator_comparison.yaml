# Beyond the thesis (issue 28 point 4): which pattern generator takes the largest push.
# One sweep file for the robot of configs/atlas_cart.yaml (the ATLAS-like cart of Table
# 2.1): every registered cart generator on the same gaits, through the same robustness
# test (cart_walking_robustness: the largest push every slot and sign survives, x m ω r).
# From the one dataset: the robustness map per generator (zmpjax plot --kind ... or the
# report part generator_comparison), the Table 2.2 box at levels 0.5/0.9/0.99
# (zmpjax bounds DATASET --level 0.5,0.9,0.99 --where generator=NAME) and the fastest
# gait at a push (zmpjax design sweeps/generator_comparison.yaml --push P: its config,
# fixed values, generators and axis ranges; the design runs the default stabiliser).
# Common generator grid 50 ms for all (the QP generators' horizon, 1.6 s = 32 samples, is
# bounded by MAX_QP_HORIZON 64), simulation step 1 ms (sim_substeps 50: converged first
# failure, issue 27); QP bounds = RoT - 2 cm. The stabiliser is an axis (``controller``,
# static): the thesis's combined LQR / ZMP-limit controller (§2.2) and LQR tracking alone
# (eq. 2.5); the ZMP-limit force alone is left out, it holds the ZMP on one RoT edge from
# the first sample (Fig. 2.3) and tracks no walk (its unpushed walks fail). One stabiliser:
# zmpjax bounds DATASET --level 0.9 --where controller=lqr. The quick variant
# (quick/generator_comparison.yaml) keeps the thesis's stabiliser only (its cost).
name: generator_comparison
scenario: cart_walking_robustness
config: ../configs/atlas_cart.yaml
fixed:
  preview_T: 0.05
  sim_substeps: 50
  predictive_horizon: 1.6
  zmp_bound_margin: 0.02
grid:
  generator: {values: [preview, predictive, predictive_constrained, dcm, linear_mpc]}
  controller: {values: [combined, lqr]}
  com_height: {values: [0.6, 0.8]}
  step_time: {values: [0.6, 0.8, 1.0, 1.5]}
  step_size: {values: [0.1, 0.2, 0.3, 0.4, 0.5]}
  double_support: {values: [0.35, 0.5, 0.65, 0.8]}  # >= 4 samples of 50 ms at T_S 0.6 s
chunk: 20  # one generator, stabiliser, CoM height and step time per chunk (walks end together)
