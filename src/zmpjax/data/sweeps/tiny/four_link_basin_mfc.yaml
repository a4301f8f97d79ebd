# Tiny variant of ../quick/four_link_basin_mfc.yaml for zmpjax reproduce --tiny (tests, CI). A check
# that the pipeline runs, seconds a sweep; its verdicts mean nothing.
name: four_link_basin_mfc_tiny
scenario: four_link_basin
fixed: {controller: mfc, com_height: 0.7, sim_time: 2.0}
grid:
  x0:
    linspace: [-0.2, 0.34, 5]
  v0:
    linspace: [-1.2, 1.2, 5]
chunk: 25
