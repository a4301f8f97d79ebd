# Chapter-3 screen (issue 17 item 1): the three controllers at their defaults on the
# screen's grid (forward pushes, resolution 0.5 kg m/s), the reference rows of the
# one-factor files c3_*.yaml. Read with
#   python sweeps/study/screen3.py results/study/c3_baseline controller
name: c3_baseline
scenario: four_link_max_impulse
fixed: {direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  controller: {values: [mfc, atr, mpc]}
chunk: 64
