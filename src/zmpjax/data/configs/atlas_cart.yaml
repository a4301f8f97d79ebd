# Cart-on-table model of the ATLAS-like robot: thesis Table 2.1, the
# controller defaults of thesis §2.2 (eq. 2.9) and Kajita's preview tuning
# (SPEC §2.1). Keys in every section are cart_walking / cart_single_support
# parameter names; a sweep's `config:` points here and overrides any of them.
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
  preview_R: 1.0e-6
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
