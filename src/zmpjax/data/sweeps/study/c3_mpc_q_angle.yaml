# Chapter-3 screen (issue 17 item 1), one factor at a time: the MPC's q_angle
# (mpc_q_angle; default 1000.0) against the largest admissible forward impulse of
# Fig. 3.8a at the seven CoM heights; everything else at the defaults. Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_q_angle mpc_q_angle
name: c3_mpc_q_angle
scenario: four_link_max_impulse
fixed: {controller: mpc, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  mpc_q_angle: {values: [100.0, 300.0, 1000.0, 3000.0, 10000.0]}
chunk: 64
