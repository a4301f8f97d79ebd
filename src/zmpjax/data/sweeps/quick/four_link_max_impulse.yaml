# Quick variant of ../four_link_max_impulse.yaml: three heights, forward
# pushes, bisection to 0.5 kg m/s on [0, 64].
name: four_link_max_impulse_quick
scenario: four_link_max_impulse
fixed: {impulse_max: 64.0, resolution: 0.5, direction: 1}
grid:
  controller: {values: [mfc, atr, mpc]}
  com_height: {values: [0.55, 0.7, 0.85]}
chunk: 3
