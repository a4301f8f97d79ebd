# Four-link basin of attraction (thesis §3.3.1, Fig. 3.7b) under MPC: initial
# CoM state (x0 about the ankle, v0), the cart-on-table closed loop from it as
# the reference through the counter-rotating mapping, y_c = 0.7 m, 2 s.
# 101 x 101 = 10,201 runs of 2 s (a researcher's resolution, issue 14; 15 x 15 before
# the QP solver became cheap): 2 min 48 s (session 5) and 3 min 13 s (session 6) on 2 idle
# cores via the CLI (benchmarks/RESULTS.md).
name: four_link_basin_mpc
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 101]}
  v0: {linspace: [-1.4, 1.4, 101]}
chunk: 1024
