# Thesis-matching variant of four_link_max_impulse.yaml (Fig. 3.8a): the same grid with
# the base config ../configs/thesis_match_four_link.yaml (impulse_point: com, the push on
# the whole-body CoM instead of the torso CoM; docs/thesis_match.md, chapter 3).
name: four_link_max_impulse_thesis_match
scenario: four_link_max_impulse
config: ../configs/thesis_match_four_link.yaml
fixed: {impulse_max: 80.0, resolution: 0.1}
grid:
  controller: {values: [mfc, atr, mpc]}
  com_height: {values: [0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85]}
  direction: {values: [1, -1]}
chunk: 14
