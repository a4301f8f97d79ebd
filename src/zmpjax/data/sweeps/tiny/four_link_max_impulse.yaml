# Tiny variant of ../quick/four_link_max_impulse.yaml for zmpjax reproduce --tiny (tests, CI). A check
# that the pipeline runs, seconds a sweep; its verdicts mean nothing.
name: four_link_max_impulse_tiny
scenario: four_link_max_impulse
fixed: {impulse_max: 64.0, resolution: 2.0, direction: 1}
grid:
  controller:
    values: [mfc, atr, mpc]
  com_height:
    values: [0.7]
chunk: 1
