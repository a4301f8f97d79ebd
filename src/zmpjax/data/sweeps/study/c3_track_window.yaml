# Chapter-3 screen (issue 17 item 1), Fig. 3.5b: MPC vs MFC CoM tracking error (the
# reference of c3_track.yaml) over the prediction window: horizon N (default 15) and the
# rate weight mpc_q_rate (default 1e2). Read with
#   python sweeps/study/screen_track.py results/study/c3_track_window mpc_horizon mpc_q_rate
name: c3_track_window
scenario: four_link_tracking
fixed: {step_at: 1.0, sim_time: 2.0, mapping: counter}
grid:
  controller: {values: [mfc, mpc]}
  mpc_horizon: {values: [15, 25, 40]}
  mpc_q_rate: {values: [0.0, 1.0, 1.0e+2, 1.0e+3]}
chunk: 8
