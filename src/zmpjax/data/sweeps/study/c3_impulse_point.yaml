# Chapter-3 screen (issue 17 item 1): where the impulse hits. Appendix C puts it on the
# centre of body (CoB), the torso CoM (J_c3, eq. C.13; our default); the variant puts it
# on the whole-body CoM, a point-mass push like the cart line's (the ankle angular
# momentum becomes -p y_CoM instead of -p y_torso, ~16 % less). Largest admissible
# forward impulse of Fig. 3.8a per controller at the seven CoM heights. Read with
#   python sweeps/study/screen3.py results/study/c3_impulse_point controller impulse_point
name: c3_impulse_point
scenario: four_link_max_impulse
fixed: {direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  impulse_point: {values: [torso, com]}
  controller: {values: [mfc, atr, mpc]}
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
chunk: 7
