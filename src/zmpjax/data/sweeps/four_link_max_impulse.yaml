# Four-link robot (thesis §3.3.2, Fig. 3.8a): largest admissible impulse on the
# centre of body per controller vs CoM height, both directions; bisection to
# 0.1 kg m/s on [0, 80] (issue 6). The cart-on-table line comes with each row.
name: four_link_max_impulse
scenario: four_link_max_impulse
fixed: {impulse_max: 80.0, resolution: 0.1}
grid:
  controller: {values: [mfc, atr, mpc]}
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  direction: {values: [1, -1]}
chunk: 14
