# Chapter-3 screen (issue 17 item 1), one factor at a time: the MPC's zmp_margin
# (mpc_zmp_margin; default 0.001) against the largest admissible forward impulse of
# Fig. 3.8a at the seven CoM heights; everything else at the defaults. Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_zmp_margin mpc_zmp_margin
name: c3_mpc_zmp_margin
scenario: four_link_max_impulse
fixed: {controller: mpc, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  mpc_zmp_margin: {values: [0.0, 0.001, 0.005, 0.01]}
chunk: 64
