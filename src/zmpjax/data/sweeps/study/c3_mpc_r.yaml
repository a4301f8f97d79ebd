# Chapter-3 screen (issue 17 item 1), one factor at a time: the MPC's r
# (mpc_r; default 0.001) against the largest admissible forward impulse of
# Fig. 3.8a at the seven CoM heights; everything else at the defaults. Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_r mpc_r
name: c3_mpc_r
scenario: four_link_max_impulse
fixed: {controller: mpc, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  mpc_r: {values: [1.0e-5, 1.0e-4, 1.0e-3, 1.0e-2]}
chunk: 64
