# Four-link basin of attraction (thesis §3.3.1, Fig. 3.7b) under MFC: initial
# CoM state (x0 about the ankle, v0), the cart-on-table closed loop from it as
# the reference through the counter-rotating mapping, y_c = 0.7 m, 2 s.
name: four_link_basin_mfc
scenario: four_link_basin
fixed: {controller: mfc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 31]}
  v0: {linspace: [-1.4, 1.4, 29]}
chunk: 128
