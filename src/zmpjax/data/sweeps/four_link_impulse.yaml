# Four-link robot (thesis ch. 3): MFC response to an impulse on the centre of
# body in the energy-optimised pose, over impulse and CoM height (issue 5).
name: four_link_impulse
scenario: four_link_impulse
grid:
  com_height: {values: [0.55, 0.7, 0.85]}
  impulse: {values: [-10.0, -7.5, -5.0, 5.0, 7.5, 10.0]}
chunk: 18
