# Chapter-3 screen (issue 17 item 1), combination: longer prediction windows N T_s
# (0.5-1.6 s) with the default DARE terminal weight, at the seven CoM heights. Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_long mpc_horizon   # per mpc_ts
name: c3_mpc_long
scenario: four_link_max_impulse
fixed: {controller: mpc, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  mpc_ts: {values: [0.02, 0.04]}
  mpc_horizon: {values: [25, 40]}
chunk: 64
