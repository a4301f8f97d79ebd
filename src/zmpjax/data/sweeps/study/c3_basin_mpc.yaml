# Chapter-3 screen (issue 17 item 1), Fig. 3.7b: the four-link basin under MPC on the
# grid of sweeps/four_link_basin_mfc.yaml (31 x 29, y_c 0.7 m, 2 s), read against the
# cart's basin for ZMP-test tolerances 0 ... 20 mm beyond the RoT (the tolerance applies
# to the recorded zmp_margin: no re-simulation). Read with
#   python sweeps/study/screen_basin.py results/study/c3_basin_mfc results/study/c3_basin_mpc
name: c3_basin_mpc
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 31]}
  v0: {linspace: [-1.4, 1.4, 29]}
chunk: 128
