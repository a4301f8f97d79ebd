# Thesis-matching variant of the cart-on-table model (docs/thesis_match.md).
# A copy of configs/atlas_cart.yaml (Kajita's standard tuning, our default)
# with ONE change:
#   preview_R: 1e-6 -> 3e-3   (Qe 1, Qx 0, T 5 ms, 1.6 s horizon unchanged)
# Why: the thesis does not state its preview weights. With R 1e-6 the
# reference's ZMP follows the desired ZMP within a few % of the RoT and every
# gait of the thesis's range survives the worst single-support push. With
# R 3e-3 the reference's ZMP overshoot at short double support reproduces
# the thesis's Fig. 2.8 (f_DS <= 30 % unstable at z_c 0.5 m, <= 20 % at
# 0.9 m, 40-80 % stable) -- see docs/thesis_match.md for the screening of
# R, horizon, T, LQR basin, ZMP-limit region and impulse scale.
# Only the ratio R/Qe matters (Qx 0), so Qe 1/3e-3 with R 1 is the same model.
model:                     # Table 2.1
  mass: 88.02              # kg, total robot mass
  com_height: 0.8          # m, constant CoM height z_c
  gravity: 9.81            # m/s^2
support:                   # Table 2.1
  support_polygon: 0.25    # m, foot length (support polygon [-0.125, 0.125])
  safety_margin: 0.02      # m, RoT = [-0.105, 0.105] about the foot centre
gait:                      # thesis §2.3.2, SPEC §2.2
  step_size: 0.3           # m, d_S (the thesis's "step width")
  step_time: 1.0           # s, T_S
  double_support: 0.5      # fraction f_DS of the step time
  n_steps: 4               # regular steps
  accel_step_time: 2.5     # s, acceleration step (0 leaves it out, Fig. 2.9b)
  accel_double_support: 0.5
  stop_step_time: 2.5      # s, stopping step (0 leaves it out)
  stop_double_support: 0.7
  settle_time: 3.0         # s, standing on the last foothold at the end
preview:                   # Kajita 2003 / Katayama 1985, SPEC §2.1
  preview_T: 0.005         # s, sampling time T
  preview_horizon: 1.6     # s, N_L = 320
  preview_Qe: 1.0
  preview_Qx: 0.0
  preview_R: 3.0e-3        # thesis match (atlas_cart.yaml: 1e-6)
controller:                # thesis eq. 2.5, 2.9; §2.3.2
  lqr_Q_pos: 1.0
  lqr_Q_vel: 1.0e-5
  lqr_R: 1.0e-6
  lqr_basin: region        # region | symmetric (the thesis's; zmpjax/control/combined.py)
  lqr_margin: 0.2          # RoT reduction for the LQR basin (Fig. 2.6b)
  zmp_limit_region: support  # support | desired | stance (SPEC §2.4a)
test:                      # walking push test, SPEC §2.4
  impulse_scale: 0.99      # x worst admissible single-support impulse
  impulse_every: 0.05      # s
  # sim_substeps (simulation step = preview_T / sim_substeps) is each scenario's own
  # default, chosen by the convergence study of issue 27: 1 (5 ms) for the binary
  # push test, 5 (1 ms) for the robustness scenarios; a sweep may set it
