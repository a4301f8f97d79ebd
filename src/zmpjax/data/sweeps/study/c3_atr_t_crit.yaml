# Chapter-3 screen (issue 17 item 1), one factor: ATR's critical time t_crit (thesis
# 0.03 s, our default) against the largest admissible forward impulse at the seven CoM
# heights; everything else at the defaults. Read with
#   python sweeps/study/screen3.py results/study/c3_atr_t_crit t_crit
name: c3_atr_t_crit
scenario: four_link_max_impulse
fixed: {controller: atr, direction: 1, impulse_max: 80.0, resolution: 0.5}
grid:
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  t_crit: {values: [0.01, 0.02, 0.03, 0.05, 0.1]}
chunk: 64
