# Chapter-3 screen (issue 17 item 1): ATR's ZMP-limit torque law. With saturate_pd (our
# default) the pendulum PD torque is clipped to the exact four-link ZMP-limit torques;
# without it the PD torque is used whenever the lumped pendulum's basin admits the state
# (eq. 3.10-3.11 read literally: the ZMP-limit torque only outside the PD basin).
# Largest admissible forward impulse, torso push. Read with
#   python sweeps/study/screen3.py results/study/c3_atr_saturate saturate_pd
name: c3_atr_saturate
scenario: four_link_max_impulse
fixed: {controller: atr, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  saturate_pd: {values: [true, false]}
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
chunk: 14
