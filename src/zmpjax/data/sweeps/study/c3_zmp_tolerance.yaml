# Chapter-3 screen (issue 17 item 1): the ZMP test of the push test. Strict (0, our
# default: the ZMP inside the RoT at every step) against tolerances of 5, 10 mm (the RoT
# lies 1 cm inside the foot's heel and toe) and 20 mm beyond it. Largest admissible
# forward impulse of Fig. 3.8a per controller, torso push. Read with
#   python sweeps/study/screen3.py results/study/c3_zmp_tolerance controller zmp_tolerance
name: c3_zmp_tolerance
scenario: four_link_max_impulse
fixed: {direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  controller: {values: [mfc, atr, mpc]}
  zmp_tolerance: {values: [0.0, 0.005, 0.01, 0.02]}
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
chunk: 28
