# Issue 14: is holding the MPC's linearisation for k samples harmless? The largest
# admissible impulse of Fig. 3.8a (both directions, seven CoM heights) with the
# linearisation, its condensed QP, factorisation and Q_N computed every k-th sample
# (mpc_relinearise_every; default 1: every sample, as the thesis's eq. 3.12-3.13).
# Read with
#   python sweeps/study/screen3.py results/study/c3_mpc_relinearise mpc_relinearise_every
name: c3_mpc_relinearise
scenario: four_link_max_impulse
fixed: {controller: mpc, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  direction: {values: [1, -1]}
  mpc_relinearise_every: {values: [1, 2, 3, 4, 6]}
chunk: 64
