# Tiny variant of ../quick/four_link_basin_mpc.yaml for zmpjax reproduce --tiny (tests, CI). A check
# that the pipeline runs, seconds a sweep; its verdicts mean nothing.
name: four_link_basin_mpc_tiny
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}
grid:
  x0:
    values: [0.07, 0.3]
  v0:
    values: [-0.9, 0.3]
chunk: 4
