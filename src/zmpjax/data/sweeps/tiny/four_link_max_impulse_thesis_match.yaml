# Thesis-matching variant of four_link_max_impulse.yaml (tiny grid, for zmpjax reproduce
# --tiny: tests, CI; its verdicts mean nothing): the same grid with the base config
# ../../configs/thesis_match_four_link.yaml (impulse_point: com, the push on the
# whole-body CoM instead of the torso CoM; docs/thesis_match.md, chapter 3).
name: four_link_max_impulse_tiny_thesis_match
scenario: four_link_max_impulse
config: ../../configs/thesis_match_four_link.yaml
fixed: {impulse_max: 64.0, resolution: 2.0, direction: 1}
grid:
  controller:
    values: [mfc, atr, mpc]
  com_height:
    values: [0.7]
chunk: 1
