# Chapter-3 screen (issue 17 item 1), Fig. 3.5b: the CoM tracking error of MPC vs MFC on
# the report's Kajita reference (ZMP step 0.04 -> 0.10 m at 1 s, y_c 0.7 m, 2 s, counter-
# rotating mapping: zmpjax.analysis.report.chapter3_figures.tracking_runs) over the MPC's
# angle and torque weights (mpc_q_angle default 1e3, mpc_r default 1e-3). MFC ignores the
# mpc_ columns (its rows repeat). Read with
#   python sweeps/study/screen_track.py results/study/c3_track mpc_q_angle mpc_r
name: c3_track
scenario: four_link_tracking
fixed: {step_at: 1.0, sim_time: 2.0, mapping: counter}
grid:
  controller: {values: [mfc, mpc]}
  mpc_q_angle: {values: [1.0e+1, 1.0e+2, 1.0e+3, 1.0e+4]}
  mpc_r: {values: [1.0e-4, 1.0e-3, 1.0e-2, 1.0e-1, 1.0]}
chunk: 40
