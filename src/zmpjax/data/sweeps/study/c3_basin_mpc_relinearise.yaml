# Issue 14: the MPC basin of Fig. 3.7b (grid of c3_basin_mpc.yaml, 31 x 29, y_c 0.7 m,
# 2 s) with the linearisation held for k samples (mpc_relinearise_every; 1: every
# sample, the default). Compare the verdicts per k with
#   python sweeps/study/screen_relinearise.py results/study/c3_basin_mpc_relinearise
name: c3_basin_mpc_relinearise
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 31]}
  v0: {linspace: [-1.4, 1.4, 29]}
  mpc_relinearise_every: {values: [1, 2, 4, 6]}
chunk: 128
