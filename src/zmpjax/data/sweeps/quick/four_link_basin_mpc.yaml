# Quick variant of ../four_link_basin_mpc.yaml (coarser grid).
name: four_link_basin_mpc_quick
scenario: four_link_basin
fixed: {controller: mpc, com_height: 0.7, sim_time: 2.0}
grid:
  x0: {linspace: [-0.22, 0.36, 7]}
  v0: {linspace: [-1.4, 1.4, 7]}
chunk: 49
